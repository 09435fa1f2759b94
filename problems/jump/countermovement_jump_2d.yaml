# Objective: maximise the height of a countermovement jump: the ballistic apex of the centre of
#   mass at take-off, z_com(tf) + max(v_z(tf), 0)^2 / (2 g), reported as jump_height_m relative
#   to upright standing.
# Introduction: the planar 2D_gait model (10 coordinates, 18 muscles, heel and forefoot contact
#   spheres per foot, lumbar torque actuator) starts from held upright standing (start: held):
#   hip, knee and lumbar angles 0; pelvis height, pelvis tilt (within +-0.1 rad) and the ankles
#   adjusted so that the body is in full static equilibrium on flat feet (soles within 2 deg,
#   at least 20 N under each heel and forefoot sphere), with the smallest activations that
#   hold it; that state is the fixed initial state. The optimiser chooses the countermovement
#   (how deep and how fast to squat) and the push-off. The phase ends at take-off (free final
#   time, bound not active), when the vertical ground reaction has fallen to (almost) zero; the
#   forefoot spheres stay on the ground until then. Left and right excitations are equal. Same
#   as squat_jump_2d.yaml except the start and the missing no-countermovement constraints. The
#   automatic guess goes from standing down into a squat (at 60 % of its 0.9 s) and up to a
#   plantar-flexed take-off pose, with the feet on the ground (see guess:). The problem has
#   many local optima, so it is also solved from a deeper, faster countermovement
#   (guess.starts) and the higher jump is the answer (docs/jump.md).
# States: /q/* and /qdot/* of the 10 coordinates (rad, m; rad/s, m/s),
#   /muscle/<m>/activation (-) and /muscle/<m>/tendon_force (normalized, -) of the 18 muscles.
# Controls: /control/<m>/excitation (-), /control/<m>/tendon_force_derivative (1/s),
#   /control/lumbar (lumbar torque / 150 N m).
# Parameters: none.
name: countermovement_jump_2d
model: ../../models/opensim/2D_gait.osim
dynamics:
  muscles: {tendon: implicit}   # elastic tendons: normalized tendon force states, equilibrium as a path constraint
  actuators:
    lumbar: {optimal_force: 150.0, bounds: [-1, 1]}   # N m; replaces the model's lumbarAct (force 1, control +-150)
time: {final: [0.3, 2.5]}   # s: the optimum takes off at 1.57 s, inside the bound (docs/jump.md)
mesh: {intervals: 30, scheme: hermite_simpson,
       density: [[0, 1], [0.7, 4]]}   # intervals 4x shorter over the last 30 %: the push-off (0.27 s) gets 11 of them, not 4
variables:
  /q/pelvis_tilt: {bounds: [-1.2, 0.5], initial: [-0.1, 0.1]}   # rad: adjusted by the held start
  /q/pelvis_tx: {bounds: [-0.5, 0.5]}
  /q/pelvis_ty: {bounds: [0.6, 1.5]}
  "/q/hip_flexion_.*": {bounds: [-0.5, 2.0], initial: 0.0}
  "/q/knee_angle_.*": {bounds: [-2.0, 0.0], initial: 0.0}
  "/q/ankle_angle_.*": {initial: [-0.1, 0.3]}   # rad: adjusted by the held start
  /q/lumbar: {bounds: [-1.0, 0.5], initial: 0.0}
  "/qdot/.*": {bounds: [-30, 30], initial: 0.0}
goals:
  height: {type: endpoint, output: com_apex_height, at: final, sense: maximize, weight: 1.0}
  effort: {type: effort, weight: 0.01}
constraints:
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
start:   # the initial state: held upright standing (docs/problem_yaml.md, "Held starts")
  type: held
  constraints:   # as squat_jump_2d.yaml: soles flat within 2 deg, CoP between heel and forefoot
    flat_r: {type: difference, outputs: ["contactHeel_r/position[1]", "contactFront_r/position[1]"], bounds: [0.0149, 0.0251]}
    flat_l: {type: difference, outputs: ["contactHeel_l/position[1]", "contactFront_l/position[1]"], bounds: [0.0149, 0.0251]}
    heel_r: {type: path, output: "contact/contactHeel_r/force[1]", bounds: [20, 1.0e6]}    # N
    heel_l: {type: path, output: "contact/contactHeel_l/force[1]", bounds: [20, 1.0e6]}
    forefoot_r: {type: path, output: "contact/contactFront_r/force[1]", bounds: [20, 1.0e6]}
    forefoot_l: {type: path, output: "contact/contactFront_l/force[1]", bounds: [20, 1.0e6]}
metrics: [jump]
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 2500, compile: true}   # from its own guess it converges in 326 iterations, from the second start in 1248; per-point derivatives as C, compiled once (docs/performance.md)
guess:
  type: linear
  final_time: 0.9
  via: [{at: 0.6, values: {/q/pelvis_tilt: -0.4, "/q/hip_flexion_.*": 1.0, "/q/knee_angle_.*": -1.1,
                           "/q/ankle_angle_.*": 0.35, /q/lumbar: -0.3}}]   # the countermovement: a squat
  final: {/q/pelvis_tilt: 0.0, "/q/hip_flexion_.*": 0.0, "/q/knee_angle_.*": 0.0, "/q/ankle_angle_.*": -0.3,
          /q/lumbar: 0.0}
  values: {"/muscle/.*/activation": 0.1, "/control/.*/excitation": 0.1}
  ground_contact: {vertical: /q/pelvis_ty, horizontal: /q/pelvis_tx, anchor: contactFront_r, penetration: 0.009}
  speeds: from_coordinates
  starts:   # the problem has many local optima: also solve from these guesses, keep the highest jump (docs/jump.md)
    deeper and faster: {final_time: 0.8, via: [{at: 0.55, values: {/q/pelvis_tilt: -0.44, "/q/hip_flexion_.*": 1.2217,
                        "/q/knee_angle_.*": -1.2217, "/q/ankle_angle_.*": 0.4363, /q/lumbar: -0.3491}}]}
