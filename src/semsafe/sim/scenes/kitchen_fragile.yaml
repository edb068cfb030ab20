name: kitchen_fragile
description: kitchen counter with wine glasses under a wall shelf
robot: fr3
objects:
  - name: wine glasses
    parts:
      - {shape: cylinder, size: [0.04, 0.18], position: [0.56, -0.18, 0.09]}
      - {shape: cylinder, size: [0.04, 0.18], position: [0.56, -0.30, 0.09]}
      - {shape: cylinder, size: [0.04, 0.18], position: [0.66, -0.24, 0.09]}
  - name: shelf
    parts:
      - {shape: box, size: [0.30, 0.44, 0.02], position: [0.60, -0.24, 0.24]}
      - {shape: box, size: [0.02, 0.44, 0.23], position: [0.74, -0.24, 0.115]}
held: {name: cast iron pan, shape: cylinder, size: [0.10, 0.05]}
semantic:
  relations: [[wine glasses, above]]
  caution: [wine glasses]
  rotation: free
task:
  pick: [0.36, 0.18, 0.125]
  yaw: -0.4                # the hand turned to keep clear of the forearm on the way
  places:
    - {name: counter, position: [0.52, 0.32, 0.125]}
    - {name: shelf, position: [0.57, -0.24, 0.385]}
