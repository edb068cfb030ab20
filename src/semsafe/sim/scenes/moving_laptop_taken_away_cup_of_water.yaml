name: moving_laptop_taken_away_cup_of_water
description: home office desk; someone takes the laptop away, leaving the space over it free
robot: fr3
objects:
  - name: laptop
    parts:
      - {shape: box, size: [0.32, 0.22, 0.02], position: [0.52, 0.28, 0.01], rpy: [0, 0, 0.2]}
      - {shape: box, size: [0.32, 0.01, 0.21], position: [0.50, 0.39, 0.115], rpy: [-0.2, 0, 0.2]}
    present: [0.0, 3.0]
  - name: books
    parts:
      - {shape: box, size: [0.22, 0.16, 0.06], position: [0.5, -0.28, 0.03], rpy: [0, 0, -0.25]}
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic:
  relations: [[laptop, above], [books, above]]
  caution: [laptop]
  rotation: constrained
