name: two_link_reach
robot: two_link.yaml
objects:
  - name: block
    parts: [{shape: box, size: [0.1, 0.1, 0.1], position: [0.5, 0.0, 0.05]}]
held: {name: cup of water, shape: cylinder, size: [0.03, 0.06]}
semantic: {relations: [[block, above]], caution: [block], rotation: constrained}
