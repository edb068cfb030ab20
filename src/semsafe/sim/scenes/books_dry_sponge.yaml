name: books_dry_sponge
description: home office desk
robot: fr3
objects:
  - name: books
    parts:
      - {shape: box, size: [0.24, 0.17, 0.07], position: [0.52, 0.24, 0.035], rpy: [0, 0, 0.3]}
      - {shape: box, size: [0.21, 0.15, 0.04], position: [0.5, -0.25, 0.02], rpy: [0, 0, -0.2]}
held: {name: dry sponge, shape: box, size: [0.09, 0.06, 0.04]}
semantic: {relations: [], caution: [], rotation: free}
