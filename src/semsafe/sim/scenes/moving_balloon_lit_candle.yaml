name: moving_balloon_lit_candle
description: party table; someone brings a balloon and ties it to the table next to the lit candle's path; it sways
robot: fr3
objects:
  - name: balloon
    parts:
      - {shape: sphere, size: [0.09], position: [0.55, 0.12, 0.36]}
    motion:
      - {t: 1.5, offset: [0, 0.5, 0]}
      - {t: 3.0, offset: [0, 0, 0]}
      - {t: 4.0, offset: [0.04, -0.03, 0]}
      - {t: 6.0, offset: [-0.04, 0.03, 0]}
      - {t: 8.0, offset: [0.03, 0, 0]}
    present: [1.5, null]
  - name: paper towel
    parts:
      - {shape: cylinder, size: [0.06, 0.25], position: [0.45, -0.3, 0.125]}
held: {name: lit candle, shape: cylinder, size: [0.025, 0.12]}
semantic:
  relations: [[balloon, around], [balloon, below], [paper towel, around], [paper towel, below]]
  caution: [balloon, paper towel]
  rotation: constrained
