name: balloons_paper_towel_cup_of_water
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
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic: {relations: [], caution: [], rotation: constrained}
