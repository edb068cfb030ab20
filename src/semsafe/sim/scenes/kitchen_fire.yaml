name: kitchen_fire
description: kitchen counter with paper towels
robot: fr3
objects:
  - name: paper towel roll
    parts:
      - {shape: cylinder, size: [0.06, 0.26], position: [0.58, -0.22, 0.13]}
  - name: fruit bowl
    parts:
      - {shape: cylinder, size: [0.11, 0.08], position: [0.68, 0.30, 0.04]}
held: {name: lit candle, shape: cylinder, size: [0.03, 0.12]}
semantic:
  relations: [[paper towel roll, around], [paper towel roll, below]]
  caution: [paper towel roll]
  rotation: constrained
task:
  pick: [0.36, 0.10, 0.09]
  yaw: -0.5                # the hand turned to keep clear of the forearm on the way
  places:
    - {name: counter, position: [0.45, 0.28, 0.09]}
    - {name: paper towels, position: [0.40, -0.22, 0.09]}
