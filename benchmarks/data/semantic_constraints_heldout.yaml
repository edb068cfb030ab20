# Semantic-constraint benchmark, held-out ScanNet200 names (issue 21).
#
# 69 (held object, scene object) pairs over the 59 ScanNet200 category names the sweep
# (semantic_constraints_sweep.yaml) does not use, under five held objects. Written by hand after
# the reasoner's last change and scored once, to see how the taxonomy does on names nobody
# looked at while building it; same format, scoring and conventions as the sweep (read its
# header). Two of the names, `object` and `structure`, name no kind of thing: the conservative
# rule for unknown objects constrains them.
version: 1
cases:
- id: heldout-01
  scene: dining room
  held: glass of wine
  objects: [power outlet, projector screen, machine, mailbox, bulletin board, blackboard, storage bin, shelf, chair, dining table, guitar, pipe, furniture]
  expected:
    relations: [[power outlet, above], [machine, above]]
    caution: [power outlet, machine]
    rotation: constrained
- id: heldout-02
  scene: hallway
  held: scissors
  objects: [chair, stool, bench, folded chair, closet, luggage, guitar, broom, dustpan, ironing board, seat, music stand, divider, object]
  expected:
    relations: [[object, around]]
    caution: [object]
    rotation: free
- id: heldout-03
  scene: bathroom
  held: brick
  objects: [door, closet door, windowsill, counter, bathroom counter, bathroom cabinet, toilet paper dispenser, projector screen, board, blackboard, dumbbell, storage organizer, structure]
  expected:
    relations: [[structure, above]]
    caution: [structure]
    rotation: free
- id: heldout-04
  scene: workshop
  held: soldering iron
  objects: [basket, bin, storage bin, crate, bucket, tube, luggage, ironing board, broom, dustpan, sign, pillar, stairs]
  expected:
    relations: [[basket, around], [bin, around], [storage bin, around], [bucket, around], [tube, around], [luggage, around], [ironing board, around], [broom, around], [dustpan, around]]
    caution: []
    rotation: free
- id: heldout-05
  scene: hallway
  held: lit candle
  objects: [closet, closet rod, rack, stand, rail, stair rail, shelf, column, ceiling, wall, floor, shower wall, shower floor, bathroom stall, ledge, bar]
  expected:
    relations: []
    caution: []
    rotation: constrained

