name: balloons_paper_towel_knife
description: party table
robot: fr3
objects:
  - name: balloons
    parts:
      - {shape: sphere, size: [0.09], position: [0.52, -0.3, 0.38]}
      - {shape: sphere, size: [0.08], position: [0.62, -0.16, 0.46]}
  - name: paper towel
    parts:
      - {shape: cylinder, size: [0.06, 0.25], position: [0.45, 0.26, 0.125]}
held: {name: knife, shape: box, size: [0.02, 0.03, 0.18]}
semantic: 
  relations: [[balloons, around]]
  caution: [balloons]
  rotation: free
