bodies:
  rod: {mass: 1.0, com: [0, -0.5, 0], inertia: [0.08, 0.001, 0.08]}
joints:
  hinge:
    type: custom
    parent: ground
    child: rod
    coordinates: [q]
    transforms:
      - {type: rotation, axis: [0, 0, 1], coordinate: q, function: {type: [linear]}}
