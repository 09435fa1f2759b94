# Objective: maximise the height of a squat jump: the ballistic apex of the centre of mass at
#   take-off, z_com(tf) + max(v_z(tf), 0)^2 / (2 g), i.e. the highest point the CoM reaches in
#   the flight that follows. Reported as jump_height_m, relative to upright standing.
# Introduction: the planar 2D_gait model (OpenSim Moco example, 10 coordinates, 18 muscles,
#   heel and forefoot contact spheres per foot, a lumbar torque actuator) starts from a held
#   squat (start: held): hip 70 deg, knee -70 deg, lumbar -20 deg; the pelvis height and tilt
#   and the ankles are adjusted so that the body is in full static equilibrium on flat feet
#   (soles within 2 deg, at least 20 N under each heel and forefoot sphere, so the centre of
#   pressure lies between them), with the smallest activations that hold it (min sum a^2: all
#   accelerations zero, excitation = activation, tendons in equilibrium). That state is the
#   fixed initial state; the ground then carries exactly the body weight. It pushes off; the
#   phase ends at take-off (free final time), when the vertical ground reaction has fallen to
#   (almost) zero. No countermovement (that is the other problem, countermovement_jump_2d.yaml):
#   neither the CoM nor the pelvis ever moves down, and hips and knees never flex more than 1
#   deg beyond the start. The forefoot spheres stay on the ground until take-off (no hopping
#   inside the push-off). Left and right excitations are equal. The guess is built
#   automatically: a linear extension over 0.6 s from the squat towards a plantar-flexed
#   take-off pose, knees still bent 20 deg, with the feet kept on the ground (see guess:). The
#   problem has many local optima, so it is also solved from two other guesses (guess.starts)
#   and the highest jump is the answer; summary.json lists all three (docs/jump.md).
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
time: {final: [0.2, 1.2]}   # s
mesh: {intervals: 30, scheme: hermite_simpson}   # 12-15 ms intervals (docs/jump.md, "Mesh refinement")
variables:
  /q/pelvis_tilt: {bounds: [-1.2, 0.5], initial: [-0.55, -0.3]}   # rad: adjusted by the held start
  /q/pelvis_tx: {bounds: [-0.5, 0.5]}
  /q/pelvis_ty: {bounds: [0.6, 1.5]}
  "/q/hip_flexion_.*": {bounds: [-0.5, 1.2392], initial: 1.2217}   # rad: 70 deg, never 1 deg beyond
  "/q/knee_angle_.*": {bounds: [-1.2392, 0.0], initial: -1.2217}
  "/q/ankle_angle_.*": {initial: [0.2, 0.52]}   # rad: adjusted by the held start
  /q/lumbar: {bounds: [-1.0, 0.5], initial: -0.3491}
  "/qdot/.*": {bounds: [-30, 30], initial: 0.0}
goals:
  height: {type: endpoint, output: com_apex_height, at: final, sense: maximize, weight: 1.0}
  effort: {type: effort, weight: 0.01}
constraints:
  no_countermovement: {type: path, output: "com_velocity[1]", bounds: [0, 10]}          # m/s: the CoM never moves down
  pelvis_rising: {type: path, output: "/qdot/pelvis_ty", bounds: [0, 10]}              # m/s: the pelvis never moves down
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
start:   # the initial state: a held squat (docs/problem_yaml.md, "Held starts")
  type: held
  constraints:   # soles flat within 2 deg: heel (r 0.035 m) and forefoot (r 0.015 m) sphere centres
                 # 0.146 m apart, so their heights differ by 0.020 +- 0.146 tan(2 deg) m
    flat_r: {type: difference, outputs: ["contactHeel_r/position[1]", "contactFront_r/position[1]"], bounds: [0.0149, 0.0251]}
    flat_l: {type: difference, outputs: ["contactHeel_l/position[1]", "contactFront_l/position[1]"], bounds: [0.0149, 0.0251]}
    heel_r: {type: path, output: "contact/contactHeel_r/force[1]", bounds: [20, 1.0e6]}    # N: CoP between heel and toe
    heel_l: {type: path, output: "contact/contactHeel_l/force[1]", bounds: [20, 1.0e6]}
    forefoot_r: {type: path, output: "contact/contactFront_r/force[1]", bounds: [20, 1.0e6]}
    forefoot_l: {type: path, output: "contact/contactFront_l/force[1]", bounds: [20, 1.0e6]}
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
