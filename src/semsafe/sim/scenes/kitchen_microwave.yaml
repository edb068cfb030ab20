name: kitchen_microwave
description: kitchen counter with a microwave oven
robot: fr3
objects:
  - name: microwave        # open front facing the robot; 2 cm walls
    parts:
      - {shape: box, size: [0.36, 0.52, 0.02], position: [0.68, 0.30, 0.01]}
      - {shape: box, size: [0.36, 0.52, 0.03], position: [0.68, 0.30, 0.485]}
      - {shape: box, size: [0.02, 0.52, 0.50], position: [0.87, 0.30, 0.25]}
      - {shape: box, size: [0.36, 0.02, 0.50], position: [0.68, 0.05, 0.25]}
      - {shape: box, size: [0.36, 0.02, 0.50], position: [0.68, 0.55, 0.25]}
    cavity: {shape: box, size: [0.36, 0.48, 0.45], position: [0.68, 0.30, 0.245]}
  - name: cutting board
    parts:
      - {shape: box, size: [0.30, 0.20, 0.02], position: [0.55, -0.30, 0.01]}
held: {name: metal cup, shape: cylinder, size: [0.04, 0.09]}
semantic:
  relations: [[microwave, inside]]
  caution: []
  rotation: free
task:
  pick: [0.35, -0.02, 0.085]
  yaw: -0.5                # the hand turned to keep clear of the forearm on the way
  places:
    - {name: cutting board, position: [0.55, -0.30, 0.12]}
    - {name: microwave, position: [0.60, 0.30, 0.10], approach: [-0.25, 0.0, 0.04]}
