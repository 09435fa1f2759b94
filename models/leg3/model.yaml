# Planar 3-segment leg (thigh, shank, foot) on a planar floating base (pelvis), sagittal x-y
# plane, y up. Segment parameters are rounded anthropometric values for a 75 kg adult
# (Winter 2009, Biomechanics and Motor Control of Human Movement, table 4.1): a 1-leg model
# for tests and small problems. Schema: docs/model_yaml.md. SI units.
name: leg3
gravity: [0.0, -9.80665, 0.0]
bodies:
  pelvis:
    mass: 11.0
    com: [0.0, 0.0, 0.0]
    inertia: [0.10, 0.10, 0.10]
  thigh:
    mass: 7.5
    com: [0.0, -0.18, 0.0]
    inertia: [0.12, 0.025, 0.12]
  shank:
    mass: 3.5
    com: [0.0, -0.18, 0.0]
    inertia: [0.05, 0.006, 0.05]
  foot:
    mass: 1.1
    com: [0.06, -0.03, 0.0]
    inertia: [0.001, 0.004, 0.004]
joints:
  ground_pelvis:
    type: planar
    parent: ground
    child: pelvis
    coordinates:
      - {name: pelvis_rz, range: [-1.57, 1.57], default: 0.0}
      - {name: pelvis_tx, range: [-5.0, 5.0], default: 0.0}
      - {name: pelvis_ty, range: [0.0, 2.0], default: 0.95}
  hip:
    type: revolute
    parent: pelvis
    child: thigh
    axis: [0, 0, 1]
    coordinates:
      - {name: hip_flexion, range: [-0.5, 2.1], default: 0.0}
  knee:
    type: revolute
    parent: thigh
    child: shank
    parent_frame: {translation: [0.0, -0.42, 0.0]}
    axis: [0, 0, 1]
    coordinates:
      - {name: knee_angle, range: [-2.1, 0.0], default: 0.0, clamped: true}
  ankle:
    type: revolute
    parent: shank
    child: foot
    parent_frame: {translation: [0.0, -0.43, 0.0]}
    axis: [0, 0, 1]
    coordinates:
      - {name: ankle_angle, range: [-0.7, 0.5], default: 0.0}
points:
  hip_center: {body: pelvis, location: [0.0, 0.0, 0.0]}
  heel: {body: foot, location: [-0.04, -0.07, 0.0]}
  toe: {body: foot, location: [0.18, -0.07, 0.0]}
contact:
  half_spaces:
    floor: {body: ground, translation: [0.0, 0.0, 0.0], rotation: [0.0, 0.0, -1.5707963267948966]}
  spheres:
    heel_sphere: {body: foot, location: [-0.02, -0.045, 0.0], radius: 0.025, half_space: floor,
                  stiffness: 1.0e6, dissipation: 2.0}
    toe_sphere: {body: foot, location: [0.16, -0.045, 0.0], radius: 0.025, half_space: floor,
                 stiffness: 1.0e6, dissipation: 2.0}
