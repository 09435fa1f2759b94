# A 1 kg point mass on a frictionless rail along x, no gravity: the double integrator
# x'' = F / m used by analytic optimal-control tests (Kirk 1998, minimum effort).
name: slider
gravity: [0.0, 0.0, 0.0]
bodies:
  mass: {mass: 1.0, com: [0, 0, 0], inertia: [0.001, 0.001, 0.001]}
joints:
  rail:
    type: prismatic
    parent: ground
    child: mass
    axis: [1, 0, 0]
    coordinates: [{name: x, range: [-10.0, 10.0]}]
contact: {half_spaces: 3}
