# Test model exercising every joint type: a free-floating base, ball, universal, prismatic,
# weld and a custom joint with spline, polynomial, multiplier and constant functions.
# Values are arbitrary but physical (SI units).
name: zoo
gravity: [0.0, -9.80665, 0.0]
bodies:
  base: {mass: 5.0, com: [0.01, 0.02, -0.01], inertia: [0.05, 0.06, 0.07, 0.001, -0.002, 0.003]}
  arm: {mass: 2.0, com: [0.0, -0.15, 0.02], inertia: [0.02, 0.003, 0.02]}
  forearm: {mass: 1.2, com: [0.0, -0.12, 0.0], inertia: [0.01, 0.002, 0.011]}
  slider: {mass: 0.8, com: [0.05, 0.0, 0.0], inertia: [0.001, 0.002, 0.002]}
  cap: {mass: 0.3, com: [0.0, 0.01, 0.0], inertia: [0.0002, 0.0002, 0.0003]}
  shank: {mass: 3.0, com: [0.0, -0.2, 0.0], inertia: [0.04, 0.005, 0.04]}
  foot: {mass: 1.0, com: [0.05, -0.02, 0.0], inertia: [0.001, 0.004, 0.004]}
  flap: {mass: 0.4, com: [0.03, 0.0, 0.0], inertia: [0.0003, 0.0004, 0.0005]}
joints:
  ground_base:
    type: free
    parent: ground
    child: base
    coordinates: [base_rx, base_ry, base_rz, base_tx, {name: base_ty, default: 1.0}, base_tz]
  shoulder:
    type: ball
    parent: base
    child: arm
    parent_frame: {translation: [0.1, 0.2, 0.0], rotation: [0.1, -0.2, 0.3]}
    child_frame: {translation: [0.0, 0.02, 0.0], rotation: [0.0, 0.1, 0.0]}
    coordinates: [sh_x, sh_y, sh_z]
  elbow:
    type: universal
    parent: arm
    child: forearm
    parent_frame: {translation: [0.0, -0.3, 0.0]}
    coordinates: [el_x, el_y]
  rail:
    type: prismatic
    parent: forearm
    child: slider
    axis: [0.6, 0.8, 0.0]
    parent_frame: {translation: [0.0, -0.25, 0.0]}
    coordinates: [{name: rail_s, range: [-0.1, 0.1]}]
  glue:
    type: weld
    parent: slider
    child: cap
    parent_frame: {translation: [0.02, 0.0, 0.01], rotation: [0.3, 0.0, 0.0]}
  knee:
    type: custom
    parent: base
    child: shank
    parent_frame: {translation: [-0.05, -0.1, 0.08]}
    coordinates: [{name: knee, range: [-2.0, 0.1]}]
    transforms:
      - {type: translation, axis: [1, 0, 0], coordinate: knee,
         function: {type: simm_spline, x: [-2.0, -1.5, -1.0, -0.5, 0.0, 0.1], y: [-0.003, 0.002, 0.004, 0.002, -0.001, -0.002]}}
      - {type: translation, axis: [0, 1, 0], coordinate: knee,
         function: {type: polynomial, coefficients: [0.002, -0.004, 0.01, -0.4]}}
      - {type: rotation, axis: [0, 0, 1], coordinate: knee}
      - {type: rotation, axis: [1, 0, 0], coordinate: knee,
         function: {type: multiplier, scale: 0.1, function: {type: linear, slope: 1.0, intercept: 0.05}}}
      - {type: rotation, axis: [0, 1, 0], function: {type: constant, value: 0.2}}
  ankle:
    type: revolute
    parent: shank
    child: foot
    axis: [0.0, 0.0, 1.0]
    parent_frame: {translation: [0.0, -0.4, 0.0]}
    coordinates: [ankle]
  flap_hinge:
    type: revolute
    parent: foot
    child: flap
    axis: [0.0, 1.0, 0.0]
    parent_frame: {translation: [0.1, 0.0, 0.02]}
    coordinates: [flap]
points:
  toe: {body: foot, location: [0.15, -0.05, 0.0]}
  cap_tip: {body: cap, location: [0.0, 0.03, 0.0]}
couplers:
  flap_follows_ankle:             # flap = 0.5 * (0.3 ankle^2 + 0.8 ankle + 0.05), not a generalized coordinate
    dependent: flap
    independent: ankle
    function: {type: polynomial, coefficients: [0.3, 0.8, 0.05]}
    scale: 0.5
