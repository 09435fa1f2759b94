# A 10 kg block on a vertical rail with one contact sphere (2D_gait.osim's heel parameters)
# against the floor: the smallest model for contact tests. SI units.
name: bouncer
bodies:
  block: {mass: 10.0, com: [0, 0, 0], inertia: [0.05, 0.05, 0.05]}
joints:
  rail:
    type: prismatic
    parent: ground
    child: block
    axis: [0, 1, 0]
    coordinates: [{name: height, range: [-0.5, 1.0], default: 0.05}]
contact:
  half_spaces:
    floor: {body: ground, rotation: [0.0, 0.0, -1.5707963267948966]}
  spheres:
    pad: {body: block, location: [0, 0, 0], radius: 0.05, half_space: floor, stiffness: 3067776.0,
          dissipation: 2.0, static_friction: 0.8, dynamic_friction: 0.8, viscous_friction: 0.5,
          transition_velocity: 0.2}
