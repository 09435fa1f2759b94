# The pendulum's rod (1 kg, 1 m, models/pendulum) on a planar joint instead of a hinge: with
# its `top` point held at the ground's `anchor` by a loop constraint it is the pendulum again.
# For the kinematic-loop tests. SI units.
name: free_rod
gravity: [0.0, -9.80665, 0.0]
bodies:
  rod: {mass: 1.0, com: [0.0, -0.5, 0.0], inertia: [0.0833333333333333, 1.0e-6, 0.0833333333333333]}
joints:
  float:
    type: planar
    parent: ground
    child: rod
    coordinates:
      - {name: theta, range: [-10.0, 10.0]}
      - {name: tx, range: [-1.0, 1.0]}
      - {name: ty, range: [-1.0, 1.0]}
points:
  top: {body: rod, location: [0.0, 0.0, 0.0]}
  anchor: {body: ground, location: [0.0, 0.0, 0.0]}
