# Objective: maximise the height of a squat jump: the ballistic apex of the centre of mass at
#   take-off, z_com(tf) + max(v_z(tf), 0)^2 / (2 g), i.e. the highest point the CoM reaches in
#   the flight that follows. Reported as jump_height_m, relative to upright standing.
# Introduction: the planar 2D_gait model (OpenSim Moco example, 10 coordinates, 18 muscles,
#   heel and forefoot contact spheres per foot, a lumbar torque actuator) starts at rest in a
#   static squat (hip 70 deg, knee -70 deg, ankle 25 deg, lumbar -20 deg, feet flat: pelvis
#   tilt -25 deg, free within a few degrees so the feet settle; pelvis height free, and the
#   contact carries exactly the body weight at t = 0: static_start) and pushes off; the phase ends at take-off (free final
#   time), when the vertical ground reaction has fallen to (almost) zero; the CoM never moves
#   down (no countermovement: that is the other problem, countermovement_jump_2d.yaml). The forefoot spheres
#   stay on the ground until then (no hopping inside the push-off). Left and right excitations
#   are equal. The guess is built automatically: a linear extension over 0.6 s from the squat
#   towards a plantar-flexed take-off pose, knees still bent 20 deg, with the feet kept on the
#   ground (see guess:). The problem has many local optima, so it is also solved from two
#   other guesses (guess.starts) and the highest jump is the answer; summary.json lists all
#   three (docs/jump.md).
# States: /q/* and /qdot/* of the 10 coordinates (rad, m; rad/s, m/s),
#   /muscle/<m>/activation (-) and /muscle/<m>/tendon_force (normalized, -) of the 18 muscles.
# Controls: /control/<m>/excitation (-), /control/<m>/tendon_force_derivative (1/s),
#   /control/lumbar (lumbar torque / 150 N m).
# Parameters: none.
name: squat_jump_2d
model: ../../models/opensim/2D_gait.osim
dynamics:
  muscles: {tendon: implicit}   # elastic tendons: normalized tendon force states, equilibrium as a path constraint
  actuators:
    lumbar: {optimal_force: 150.0, bounds: [-1, 1]}   # N m; replaces the model's lumbarAct (force 1, control +-150)
time: {final: [0.2, 0.8]}   # s
mesh: {intervals: 30, scheme: hermite_simpson}   # 12-15 ms intervals (docs/jump.md, "Mesh refinement")
variables:
  /q/pelvis_tilt: {bounds: [-1.2, 0.5], initial: [-0.55, -0.3]}
  /q/pelvis_tx: {bounds: [-0.5, 0.5]}
  /q/pelvis_ty: {bounds: [0.6, 1.5]}
  "/q/hip_flexion_.*": {bounds: [-0.5, 2.0], initial: 1.2217}
  "/q/knee_angle_.*": {bounds: [-2.0, 0.0], initial: -1.2217}
  "/q/ankle_angle_.*": {initial: 0.4363}
  /q/lumbar: {bounds: [-1.0, 0.5], initial: -0.3491}
  "/qdot/.*": {bounds: [-30, 30], initial: 0.0}
goals:
  height: {type: endpoint, output: com_apex_height, at: final, sense: maximize, weight: 1.0}
  effort: {type: effort, weight: 0.01}
constraints:
  no_countermovement: {type: path, output: "com_velocity[1]", bounds: [0, 10]}          # m/s: the CoM never moves down
  static_start: {type: endpoint, output: "contact_force[1]", at: initial, bounds: [608.0123, 608.0123]}   # N: body weight (62 kg x 9.80665), at rest
  rising: {type: endpoint, output: "com_velocity[1]", at: final, bounds: [0, 10]}      # m/s
  takeoff: {type: endpoint, output: "contact_force[1]", at: final, bounds: [0, 5]}     # N
  toe_r: {type: path, output: "contactFront_r/position[1]", bounds: [-1.0, 0.016]}     # m (radius 0.015)
  toe_l: {type: path, output: "contactFront_l/position[1]", bounds: [-1.0, 0.016]}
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
metrics: [jump]
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 1500, compile: true}   # per-point derivatives as C, compiled once (docs/performance.md)
guess:
  type: linear
  final_time: 0.6
  final: {/q/pelvis_tilt: 0.0, "/q/hip_flexion_.*": 0.0, "/q/knee_angle_.*": -0.35, "/q/ankle_angle_.*": -0.3,
          /q/lumbar: 0.0}
  values: {"/muscle/.*/activation": 0.1, "/control/.*/excitation": 0.1}
  ground_contact: {vertical: /q/pelvis_ty, horizontal: /q/pelvis_tx, anchor: contactFront_r, penetration: 0.009}
  speeds: from_coordinates
  starts:   # the problem has many local optima: also solve from these guesses, keep the highest jump (docs/jump.md)
    take-off at 0.4 s, knees straight: {final_time: 0.4, final: {"/q/knee_angle_.*": 0.0}}
    activations 0.3: {final_time: 0.4, final: {"/q/knee_angle_.*": 0.0},
                      values: {"/muscle/.*/activation": 0.3, "/control/.*/excitation": 0.3}}
