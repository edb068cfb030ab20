name: kitchen_electrical
description: kitchen counter with a toaster and a power strip
robot: fr3
objects:
  - name: toaster
    parts:
      - {shape: box, size: [0.28, 0.16, 0.20], position: [0.64, -0.30, 0.10]}
  - name: power strip
    parts:
      - {shape: box, size: [0.08, 0.30, 0.04], position: [0.50, -0.16, 0.02]}
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic:
  relations: [[toaster, above], [power strip, above]]
  caution: [toaster, power strip]
  rotation: constrained
task:
  pick: [0.36, 0.12, 0.095]
  yaw: -0.3                # the hand turned to keep clear of the forearm on the way
  places:
    - {name: counter, position: [0.52, 0.28, 0.095]}
    - {name: power strip, position: [0.50, -0.08, 0.125]}
