# Objective: maximise the height the centre of mass reaches in a squat jump, now as the CoM
#   height at the end of an explicit flight phase (the apex: vertical CoM velocity 0 there)
#   instead of the ballistic formula of squat_jump_2d.yaml; reported as jump_height_m of the
#   push-off phase (the ballistic apex at take-off) and the flight phase's final CoM height.
# Introduction: two phases of the planar 2D_gait model (10 coordinates, 18 muscles with elastic
#   tendons, heel and forefoot contact spheres, lumbar torque actuator), linked by continuity of
#   every state (docs/problem_yaml.md, "Phases"). push_off: as squat_jump_2d.yaml, from rest in a
#   static squat (hip 70 deg, knee -70 deg, ankle 25 deg, lumbar -20 deg, feet flat) to take-off
#   (vertical ground reaction down to 5 N, free duration), the CoM never moving down, the
#   forefoot on the ground. flight: no contact model (the feet are in the air; a clearance
#   constraint keeps the forefoot spheres above the ground), free duration, ends at the apex.
#   Left and right excitations are equal in both phases. Muscles stay active in flight; they can
#   move the segments but not the CoM, whose flight is ballistic.
# States: /q/* and /qdot/* of the 10 coordinates (rad, m; rad/s, m/s),
#   /muscle/<m>/activation (-) and /muscle/<m>/tendon_force (normalized, -) of the 18 muscles.
# Controls: /control/<m>/excitation (-), /control/<m>/tendon_force_derivative (1/s),
#   /control/lumbar (lumbar torque / 150 N m).
# Parameters: none.
name: squat_jump_flight_2d
model: ../../models/opensim/2D_gait.osim
dynamics:
  muscles: {tendon: implicit}
  actuators:
    lumbar: {optimal_force: 150.0, bounds: [-1, 1]}   # N m
time: {initial: 0.0}   # s
mesh: {scheme: hermite_simpson}
variables:
  /q/pelvis_tilt: {bounds: [-1.2, 0.5]}
  /q/pelvis_tx: {bounds: [-0.5, 0.5]}
  /q/pelvis_ty: {bounds: [0.6, 1.8]}
  "/q/hip_flexion_.*": {bounds: [-0.5, 2.0]}
  "/q/knee_angle_.*": {bounds: [-2.0, 0.0]}
  "/qdot/.*": {bounds: [-30, 30]}
goals:
  effort: {type: effort, weight: 0.01}
constraints:
  symmetric: {type: equal, pairs: [
    ["/control/hamstrings_l/excitation", "/control/hamstrings_r/excitation"],
    ["/control/bifemsh_l/excitation", "/control/bifemsh_r/excitation"],
    ["/control/glut_max_l/excitation", "/control/glut_max_r/excitation"],
    ["/control/iliopsoas_l/excitation", "/control/iliopsoas_r/excitation"],
    ["/control/rect_fem_l/excitation", "/control/rect_fem_r/excitation"],
    ["/control/vasti_l/excitation", "/control/vasti_r/excitation"],
    ["/control/gastroc_l/excitation", "/control/gastroc_r/excitation"],
    ["/control/soleus_l/excitation", "/control/soleus_r/excitation"],
    ["/control/tib_ant_l/excitation", "/control/tib_ant_r/excitation"]]}
# derivatives: whole (CasADi's, expanded), as this problem was shipped with: per-point derivatives are the
# same to rounding, but from this guess Ipopt then takes another path that had not converged after
# 10 minutes (whole: 299 iterations, about 2 min; docs/performance.md)
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 1500, derivatives: whole}
phases:
  push_off:
    duration: [0.2, 0.8]   # s
    mesh: {intervals: 30}
    variables:
      /q/pelvis_tilt: {initial: [-0.55, -0.3]}
      "/q/hip_flexion_.*": {initial: 1.2217}
      "/q/knee_angle_.*": {initial: -1.2217}
      "/q/ankle_angle_.*": {initial: 0.4363}
      /q/lumbar: {initial: -0.3491}
      "/qdot/.*": {initial: 0.0}
    constraints:
      no_countermovement: {type: path, output: "com_velocity[1]", bounds: [0, 10]}        # m/s
      takeoff: {type: endpoint, output: "contact_force[1]", at: final, bounds: [0, 5]}   # N
      toe_r: {type: path, output: "contactFront_r/position[1]", bounds: [-1.0, 0.016]}   # m (radius 0.015)
      toe_l: {type: path, output: "contactFront_l/position[1]", bounds: [-1.0, 0.016]}
      # Vertical balance at t = 0 instead of a held start (start: held), the one jump file that still types the
      # body weight: from the held squat the optimiser found a flight that breaks the ballistic law between
      # grid points (CoM rising 1 m, pelvis at its 1.8 m bound; docs/jump.md, "Two phases")
      static_start: {type: endpoint, output: "contact_force[1]", at: initial, bounds: [608.0123, 608.0123]}   # N: body weight, at rest
    metrics: [jump]
    guess:
      type: linear
      final_time: 0.4
      final: {/q/pelvis_tilt: 0.0, "/q/hip_flexion_.*": 0.0, "/q/knee_angle_.*": 0.0, "/q/ankle_angle_.*": -0.3,
              /q/lumbar: 0.0}
      values: {"/muscle/.*/activation": 0.1, "/control/.*/excitation": 0.1}
      ground_contact: {vertical: /q/pelvis_ty, horizontal: /q/pelvis_tx, anchor: contactFront_r, penetration: 0.009}
      speeds: from_coordinates
  flight:
    duration: [0.05, 0.6]  # s
    mesh: {intervals: 10}
    dynamics: {contact: false}
    goals:
      height: {type: endpoint, output: "com_position[1]", at: final, sense: maximize, weight: 1.0}   # m
    constraints:
      apex: {type: endpoint, output: "com_velocity[1]", at: final, bounds: [-0.01, 0.01]}   # m/s
      clear_r: {type: path, output: "contactFront_r/position[1]", bounds: [0.015, 2.0]}      # m
      clear_l: {type: path, output: "contactFront_l/position[1]", bounds: [0.015, 2.0]}
    guess:
      type: bounds
      final_time: 0.25
      values: {/q/pelvis_tilt: 0.0, /q/pelvis_tx: 0.0, /q/pelvis_ty: 1.15, "/q/hip_flexion_.*": 0.0,
               "/q/knee_angle_.*": 0.0, "/q/ankle_angle_.*": -0.3, /q/lumbar: 0.0, "/qdot/.*": 0.0,
               "/muscle/.*/activation": 0.1, "/control/.*/excitation": 0.1}
