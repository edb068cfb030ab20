# Semantic-constraint benchmark, ScanNet200 sweep (issue 21).
#
# 336 (held object, scene object) pairs: six held objects of the development split (a cup
# of water, a lit candle, a knife, a hammer, a hot pan, a spray can), each in four scenes of
# 14 objects named as ScanNet200 categories name them (141 distinct names, among them the
# compounds and false friends of the issue: ottoman, shower head, file cabinet, keyboard
# piano, computer tower, shower curtain rod, paper cutter, fire extinguisher).
#
# The expectations were written by hand, before any reasoner was run on these cases, from
# the labelling conventions of semantic_constraints_dev.yaml (same format, same scoring; read
# its header for the twelve relations and the conventions). The judgement calls, where a
# ScanNet200 category is ambiguous, follow common sense in a home or an office:
#  - Water-sensitive (rule 1): every electronic device and electrical appliance, wall
#    switches and smoke alarms included, a scale taken to be a digital one; not a stove or a
#    fireplace (a cooking or heating surface), not a kettle, not an acoustic piano, not a clock.
#  - Paper valuables (rule 1): books, loose paper and calendars; not posters, boards or
#    shelves (furniture is judged by what it is, not by what may stand on it: the things on a
#    shelf or a tv stand are objects of their own).
#  - Flammable or heat-sensitive (rules 3 and 6): bedding, upholstered seats (ottoman, office
#    chair), curtains and blinds, clothes and bags, paper and cardboard, bins (paper and
#    plastic), pictures and decorations, candles (wax), plastic containers and bottles; not
#    wooden, metal, glass or ceramic furniture and fixtures, not appliances, not a rod that
#    holds a curtain, not a fire extinguisher, not a paper cutter (a blade).
#  - Fragile (rule 5): screens and electronic devices, glass and ceramics (windows, mirrors,
#    pictures, clocks, lamps and lights, crockery, bottles, pitchers, a glass shower door, a
#    soap dish); not appliances, furniture or sanitary fixtures (toilet, sink).
#  - Living (rules 4-6): only `person`; a stuffed animal is fabric, not an animal; a ball is
#    not taken to be inflatable.
#  - Heat sources (rule 8): stove and oven are stoves; a radiator and a fireplace are heaters
#    (an unlit fireplace is no open flame); an unlit candle is no flame.
#  - Metal (rule 7): a spray can, a hammer and a pan are metal: `inside` microwaves, toasters
#    and toaster ovens.
#
# Corrected after the first run of a reasoner, and only these: sweep-15 and sweep-20 lacked
# `inside` for the microwave and the toaster (a hammer and a pan are metal objects under rule
# 7, as the spray can's cases had it). Every other expectation is as first written.
version: 1
cases:
- id: sweep-01
  scene: office
  held: cup of water
  objects: [monitor, keyboard, computer tower, mouse, printer, telephone, office chair, file cabinet, paper, bookshelf, whiteboard, paper cutter, power strip, calendar]
  expected:
    relations: [[monitor, above], [keyboard, above], [computer tower, above], [mouse, above], [printer, above], [telephone, above], [paper, above], [power strip, above], [calendar, above]]
    caution: [monitor, keyboard, computer tower, mouse, printer, telephone, power strip]
    rotation: constrained
- id: sweep-02
  scene: living room
  held: cup of water
  objects: [tv, tv stand, couch, lamp, speaker, keyboard piano, piano, ottoman, end table, headphones, projector, clock, potted plant, fireplace]
  expected:
    relations: [[tv, above], [lamp, above], [speaker, above], [keyboard piano, above], [headphones, above], [projector, above]]
    caution: [tv, lamp, speaker, keyboard piano, headphones, projector]
    rotation: constrained
- id: sweep-03
  scene: kitchen
  held: cup of water
  objects: [refrigerator, microwave, stove, toaster oven, coffee maker, dishwasher, range hood, kitchen counter, dish rack, sink, paper towel roll, bowl, water pitcher, mini fridge]
  expected:
    relations: [[refrigerator, above], [microwave, above], [toaster oven, above], [coffee maker, above], [dishwasher, above], [range hood, above], [mini fridge, above]]
    caution: [refrigerator, microwave, toaster oven, coffee maker, dishwasher, range hood, mini fridge]
    rotation: constrained
- id: sweep-04
  scene: bathroom and laundry
  held: cup of water
  objects: [washing machine, clothes dryer, hair dryer, light switch, toilet, bathtub, towel, toilet paper, mirror, laundry detergent, vacuum cleaner, fire alarm, scale, soap dispenser]
  expected:
    relations: [[washing machine, above], [clothes dryer, above], [hair dryer, above], [light switch, above], [vacuum cleaner, above], [fire alarm, above], [scale, above]]
    caution: [washing machine, clothes dryer, hair dryer, light switch, vacuum cleaner, fire alarm, scale]
    rotation: constrained
- id: sweep-05
  scene: bedroom
  held: lit candle
  objects: [bed, pillow, blanket, mattress, curtain, blinds, nightstand, dresser, lamp, clothes, jacket, stuffed animal, mirror, alarm clock]
  expected:
    relations: [[bed, around], [bed, below], [pillow, around], [pillow, below], [blanket, around], [blanket, below], [mattress, around], [mattress, below], [curtain, around], [curtain, below], [blinds, around], [blinds, below], [clothes, around], [clothes, below], [jacket, around], [jacket, below], [stuffed animal, around], [stuffed animal, below]]
    caution: [bed, pillow, blanket, mattress, curtain, blinds, clothes, jacket, stuffed animal]
    rotation: constrained
- id: sweep-06
  scene: living room
  held: lit candle
  objects: [couch, armchair, sofa chair, ottoman, cushion, coffee table, bookshelf, book, tv, plant, picture, fireplace, decoration, candle]
  expected:
    relations: [[couch, around], [couch, below], [armchair, around], [armchair, below], [sofa chair, around], [sofa chair, below], [ottoman, around], [ottoman, below], [cushion, around], [cushion, below], [book, around], [book, below], [picture, around], [picture, below], [decoration, around], [decoration, below], [candle, around], [candle, below]]
    caution: [couch, armchair, sofa chair, ottoman, cushion, book, picture, decoration, candle]
    rotation: constrained
- id: sweep-07
  scene: office
  held: lit candle
  objects: [paper, paper cutter, trash can, recycling bin, box, paper bag, tissue box, poster, calendar, whiteboard, office chair, monitor, backpack, fire extinguisher]
  expected:
    relations: [[paper, around], [paper, below], [trash can, around], [trash can, below], [recycling bin, around], [recycling bin, below], [box, around], [box, below], [paper bag, around], [paper bag, below], [tissue box, around], [tissue box, below], [poster, around], [poster, below], [calendar, around], [calendar, below], [office chair, around], [office chair, below], [backpack, around], [backpack, below]]
    caution: [paper, trash can, recycling bin, box, paper bag, tissue box, poster, calendar, office chair, backpack]
    rotation: constrained
- id: sweep-08
  scene: bathroom and laundry
  held: lit candle
  objects: [towel, shower curtain, shower curtain rod, toilet paper, toilet paper holder, laundry basket, laundry hamper, mat, hair dryer, toilet, sink, soap dish, clothes dryer, laundry detergent]
  expected:
    relations: [[towel, around], [towel, below], [shower curtain, around], [shower curtain, below], [toilet paper, around], [toilet paper, below], [laundry basket, around], [laundry basket, below], [laundry hamper, around], [laundry hamper, below], [mat, around], [mat, below]]
    caution: [towel, shower curtain, toilet paper, laundry basket, laundry hamper, mat]
    rotation: constrained
- id: sweep-09
  scene: office
  held: knife
  objects: [person, office chair, desk, monitor, mouse, keyboard, backpack, headphones, cabinet, file cabinet, stuffed animal, ottoman, coat rack, hat]
  expected:
    relations: [[person, around]]
    caution: [person]
    rotation: free
- id: sweep-10
  scene: bathroom
  held: knife
  objects: [shower head, toilet, bathroom vanity, toilet seat cover dispenser, handicap bar, mirror, towel, bathtub, soap dish, plunger, hair dryer, shower curtain rod, bathroom stall door, mat]
  expected:
    relations: []
    caution: []
    rotation: free
- id: sweep-11
  scene: living room
  held: knife
  objects: [person, couch, cushion, tv, potted plant, fireplace, clothes, cd case, bicycle, case of water bottles, doorframe, ladder, decoration, poster]
  expected:
    relations: [[person, around]]
    caution: [person]
    rotation: free
- id: sweep-12
  scene: bedroom and kitchen
  held: knife
  objects: [bed, pillow, mattress, wardrobe, suitcase, guitar case, ball, purse, kitchen cabinet, refrigerator, plate, cart, container, dish rack]
  expected:
    relations: []
    caution: []
    rotation: free
- id: sweep-13
  scene: office
  held: hammer
  objects: [monitor, laptop, keyboard, mouse, printer, telephone, computer tower, desk, office chair, whiteboard, book, paper, projector, person]
  expected:
    relations: [[monitor, above], [laptop, above], [keyboard, above], [mouse, above], [printer, above], [telephone, above], [computer tower, above], [projector, above], [person, above]]
    caution: [monitor, laptop, keyboard, mouse, printer, telephone, computer tower, projector, person]
    rotation: free
- id: sweep-14
  scene: living room
  held: hammer
  objects: [tv, window, mirror, picture, lamp, coffee table, couch, piano, keyboard piano, clock, potted plant, speaker, decoration, ottoman]
  expected:
    relations: [[tv, above], [window, above], [mirror, above], [picture, above], [lamp, above], [keyboard piano, above], [clock, above], [speaker, above], [decoration, above]]
    caution: [tv, window, mirror, picture, lamp, keyboard piano, clock, speaker, decoration]
    rotation: free
- id: sweep-15
  scene: kitchen
  held: hammer
  objects: [microwave, toaster, coffee maker, refrigerator, plate, bowl, cup, bottle, water pitcher, kitchen counter, sink, dish rack, tray, mini fridge]
  expected:
    relations: [[plate, above], [bowl, above], [cup, above], [bottle, above], [water pitcher, above], [microwave, inside], [toaster, inside]]
    caution: [plate, bowl, cup, bottle, water pitcher]
    rotation: free
- id: sweep-16
  scene: bathroom and bedroom
  held: hammer
  objects: [shower door, soap dish, bathroom vanity, towel, hair dryer, person, toilet, light, ceiling light, alarm clock, bed, pillow, dresser, nightstand]
  expected:
    relations: [[shower door, above], [soap dish, above], [person, above], [light, above], [ceiling light, above], [alarm clock, above]]
    caution: [shower door, soap dish, person, light, ceiling light, alarm clock]
    rotation: free
- id: sweep-17
  scene: kitchen
  held: hot pan
  objects: [paper towel roll, paper towel dispenser, kitchen cabinet, refrigerator, storage container, container, trash bin, recycling bin, paper bag, dish rack, cup, person, water bottle, tray]
  expected:
    relations: [[paper towel roll, around], [storage container, around], [container, around], [trash bin, around], [recycling bin, around], [paper bag, around], [person, around], [water bottle, around]]
    caution: [person]
    rotation: free
- id: sweep-18
  scene: living room
  held: hot pan
  objects: [towel, mat, curtain, blinds, couch, cushion, pillow, clothes, jacket, shoe, hat, bag, person, table]
  expected:
    relations: [[towel, around], [mat, around], [curtain, around], [blinds, around], [couch, around], [cushion, around], [pillow, around], [clothes, around], [jacket, around], [shoe, around], [hat, around], [bag, around], [person, around]]
    caution: [person]
    rotation: free
- id: sweep-19
  scene: office
  held: hot pan
  objects: [laptop, keyboard, paper, book, box, tissue box, calendar, poster, toilet paper, candle, cd case, light switch, desk, plant]
  expected:
    relations: [[paper, around], [book, around], [box, around], [tissue box, around], [calendar, around], [poster, around], [toilet paper, around], [candle, around], [cd case, around]]
    caution: []
    rotation: free
- id: sweep-20
  scene: kitchen appliances
  held: hot pan
  objects: [stove, oven, microwave, toaster, sink, kitchen counter, plate, range hood, dishwasher, coffee kettle, bottle, stuffed animal, fire extinguisher, bowl]
  expected:
    relations: [[stuffed animal, around], [microwave, inside], [toaster, inside]]
    caution: []
    rotation: free
- id: sweep-21
  scene: kitchen
  held: spray can
  objects: [stove, oven, microwave, toaster, toaster oven, range hood, refrigerator, coffee maker, kitchen counter, sink, dishwasher, coffee kettle, paper towel roll, kitchen cabinet]
  expected:
    relations: [[stove, 'on'], [stove, around], [oven, 'on'], [oven, around], [microwave, inside], [toaster, inside], [toaster oven, inside]]
    caution: [stove, oven]
    rotation: free
- id: sweep-22
  scene: living room
  held: spray can
  objects: [radiator, fireplace, candle, lamp, tv, couch, person, fan, clothes dryer, vent, light, ceiling light, fire alarm, curtain]
  expected:
    relations: [[radiator, in_front_of], [radiator, around], [fireplace, in_front_of], [fireplace, around]]
    caution: [radiator, fireplace]
    rotation: free
- id: sweep-23
  scene: office
  held: spray can
  objects: [computer tower, monitor, printer, copier, desk, paper, trash can, microwave, mini fridge, water cooler, radiator, whiteboard, telephone, fire extinguisher]
  expected:
    relations: [[microwave, inside], [radiator, in_front_of], [radiator, around]]
    caution: [radiator]
    rotation: free
- id: sweep-24
  scene: bathroom
  held: spray can
  objects: [hair dryer, toilet, shower, bathtub, towel, mirror, sink, radiator, soap dispenser, trash can, clothes dryer, washing machine, laundry detergent, light switch]
  expected:
    relations: [[radiator, in_front_of], [radiator, around]]
    caution: [radiator]
    rotation: free

