name: moving_hand_knife
description: kitchen counter; a person's hand and forearm reach past the held knife and withdraw
robot: fr3
objects:
  - name: hand
    parts:
      - {shape: cylinder, size: [0.035, 0.26], position: [0.5, 0.88, 0.14], rpy: [1.5708, 0, 0]}
      - {shape: box, size: [0.09, 0.1, 0.03], position: [0.5, 0.7, 0.14]}
    motion:
      - {t: 1.5, offset: [0, 0, 0]}
      - {t: 3.5, offset: [0, -0.4, 0]}
      - {t: 6.0, offset: [0, -0.4, 0]}
      - {t: 8.0, offset: [0, 0, 0]}
  - name: cutting board
    parts:
      - {shape: box, size: [0.35, 0.25, 0.02], position: [0.5, -0.25, 0.01]}
held: {name: knife, shape: box, size: [0.02, 0.03, 0.18]}
semantic:
  relations: [[hand, around]]
  caution: [hand]
  rotation: free
