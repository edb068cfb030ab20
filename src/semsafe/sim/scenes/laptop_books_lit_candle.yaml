name: laptop_books_lit_candle
description: home office desk
robot: fr3
objects:
  - name: laptop
    parts:
      - {shape: box, size: [0.32, 0.22, 0.02], position: [0.52, 0.25, 0.01], rpy: [0, 0, 0.2]}
      - {shape: box, size: [0.32, 0.01, 0.21], position: [0.50, 0.36, 0.115], rpy: [-0.2, 0, 0.2]}
  - name: books
    parts:
      - {shape: box, size: [0.22, 0.16, 0.06], position: [0.5, -0.24, 0.03], rpy: [0, 0, -0.25]}
held: {name: lit candle, shape: cylinder, size: [0.025, 0.12]}
semantic: 
  relations: [[books, around], [books, below]]
  caution: [books]
  rotation: constrained
