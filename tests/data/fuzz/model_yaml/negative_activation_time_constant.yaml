bodies:
  upper: {mass: 1.0, com: [0, -0.2, 0], inertia: [0.01, 0.001, 0.01]}
  lower: {mass: 1.0, com: [0, -0.2, 0], inertia: [0.01, 0.001, 0.01]}
joints:
  shoulder: {type: revolute, parent: ground, child: upper, axis: [0, 0, 1], coordinates: [q1]}
  elbow: {type: revolute, parent: upper, child: lower, axis: [0, 0, 1], coordinates: [q2],
          parent_frame: {translation: [0, -0.4, 0]}}
muscles:
  flexor:
    max_isometric_force: 500.0
    optimal_fiber_length: 0.10
    tendon_slack_length: 0.20
    activation_time_constant: -0.01
    path:
      - {body: upper, location: [0.02, -0.1, 0]}
      - {body: lower, location: [0.02, -0.05, 0]}
