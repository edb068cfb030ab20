name: kitchen_stove
description: kitchen counter with a stove
robot: fr3
objects:
  - name: stove
    parts:
      - {shape: box, size: [0.40, 0.45, 0.06], position: [0.58, -0.28, 0.03]}
      - {shape: cylinder, size: [0.08, 0.01], position: [0.50, -0.18, 0.065]}
      - {shape: cylinder, size: [0.08, 0.01], position: [0.66, -0.38, 0.065]}
  - name: spice rack
    parts:
      - {shape: box, size: [0.12, 0.30, 0.16], position: [0.70, 0.30, 0.08]}
held: {name: spray can, shape: cylinder, size: [0.033, 0.12]}
semantic:
  relations: [[stove, on], [stove, around]]
  caution: [stove]
  rotation: free
task:
  pick: [0.36, 0.16, 0.09]
  yaw: -0.3                # the hand turned to keep clear of the forearm on the way
  places:
    - {name: counter, position: [0.50, 0.32, 0.09]}
    - {name: stove, position: [0.50, -0.18, 0.175]}
