model: two_link.urdf
joints: [shoulder, elbow]
tcp: {body: fore, pos: [0, 0, 0.3]}
home: [0.3, 0.5]
v_max: [2.0, 2.0]
spheres:
  - {body: upper, pos: [0, 0, 0.2], radius: 0.05}
  - {body: fore, pos: [0, 0, 0.15], radius: 0.04}
self_link_gap: 1
