name: moving_box_placed_lit_candle
description: craft table; someone carries a cardboard box in and puts it down in the candle's workspace mid-episode
robot: fr3
objects:
  - name: cardboard box
    parts:
      - {shape: box, size: [0.25, 0.2, 0.18], position: [0.5, 0.05, 0.09], rpy: [0, 0, 0.3]}
    motion:
      - {t: 2.5, offset: [0, 1.0, 0.1]}
      - {t: 5.0, offset: [0, 0, 0]}
    present: [2.5, null]
  - name: paper towel
    parts:
      - {shape: cylinder, size: [0.06, 0.25], position: [0.45, -0.35, 0.125]}
held: {name: lit candle, shape: cylinder, size: [0.025, 0.12]}
semantic:
  relations: [[cardboard box, around], [cardboard box, below], [paper towel, around], [paper towel, below]]
  caution: [cardboard box, paper towel]
  rotation: constrained
