# Simple pendulum: a 1 m, 1 kg uniform rod hinged at the ground origin about z.
# Schema: docs/model_yaml.md. SI units (m, kg, s, rad); gravity along -y as in OpenSim.
name: pendulum
gravity: [0.0, -9.80665, 0.0]
bodies:
  rod:
    mass: 1.0
    com: [0.0, -0.5, 0.0]
    inertia: [0.0833333333333333, 1.0e-6, 0.0833333333333333]   # uniform thin rod about its centre
joints:
  hinge:
    type: revolute
    parent: ground
    child: rod
    axis: [0, 0, 1]
    coordinates:
      - {name: theta, range: [-3.14159, 3.14159], default: 0.0}
points:
  tip: {body: rod, location: [0.0, -1.0, 0.0]}
