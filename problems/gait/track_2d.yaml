# Objective: track the reference half gait cycle (coordinates, weight 1; ground reactions,
#   weight 1 on Moco's scale, i.e. 1/(m g) on sinew's N² integral) with minimal muscle effort
#   (weight 10), as OpenSim Moco's example2DWalking (bench/gait_vs_moco.py).
# Introduction: the planar 2D_gait model (10 coordinates, 18 De Groote muscles with rigid
#   tendons as in the file, lumbar coordinate actuator, 4 smooth contact spheres) walks a half
#   gait cycle, t in [0, 0.470089] s, tracking referenceCoordinates.sto (6 Hz low-pass) and
#   referenceGRF.sto; the cycle is symmetric: the final state is the initial one with right
#   and left swapped (pelvis_tx excluded), activations swapped, lumbar control periodic.
#   Hermite–Simpson, 50 mesh intervals, tolerances 1e-4 (issue 6's settings). Guess: the bounds'
#   midpoints with the pelvis lowered until the feet carry the body (from feet in the air, the
#   solver stopped at 61 iterations with "infeasible problem").
# States: /q/<coordinate> (rad, m), /qdot/<coordinate>, /muscle/<m>/activation (-).
# Controls: /control/<m>/excitation (-), /control/lumbar (lumbar actuator, optimal force 1 N m).
# Parameters: none.
name: gait_track_2d
model: ../../models/opensim/2D_gait.osim
dynamics:
  muscles: {tendon: rigid}
time: {initial: 0.0, final: 0.47008941}
mesh: {intervals: 50, scheme: hermite_simpson}
variables:
  /q/pelvis_tilt: {bounds: [-0.349066, -0.174533]}
  /q/pelvis_tx: {bounds: [0.0, 1.0]}
  /q/pelvis_ty: {bounds: [0.75, 1.25]}
  "/q/hip_flexion_.*": {bounds: [-0.174533, 1.047198]}
  "/q/knee_angle_.*": {bounds: [-0.872665, 0.0]}
  "/q/ankle_angle_.*": {bounds: [-0.261799, 0.436332]}
  /q/lumbar: {bounds: [0.0, 0.349066]}
  "/qdot/.*": {bounds: [-20.0, 20.0]}
goals:
  track: {type: state_tracking, file: ../../models/opensim/data/referenceCoordinates.sto, lowpass_hz: 6.0,
          weights: {"/q/.*": 1.0}, weight: 1.0}
  effort: {type: effort, weight: 10.0}
  # weight 1 / (m g) = 1 / 608.0 N: Moco's MocoContactTrackingGoal divides its integral by the body weight
  grf: {type: contact_tracking, file: ../../models/opensim/data/referenceGRF.sto, weight: 1.6447e-3,
        groups: {ground_force_r_v: [contactHeel_r, contactFront_r], ground_force_l_v: [contactHeel_l, contactFront_l]}}
  symmetry:
    type: periodicity
    same: [/q/pelvis_tilt, /q/pelvis_ty, /qdot/pelvis_tilt, /qdot/pelvis_tx, /qdot/pelvis_ty, /q/lumbar,
           /qdot/lumbar, /control/lumbar]
    swap:
      - [/q/hip_flexion_r, /q/hip_flexion_l]
      - [/qdot/hip_flexion_r, /qdot/hip_flexion_l]
      - [/q/knee_angle_r, /q/knee_angle_l]
      - [/qdot/knee_angle_r, /qdot/knee_angle_l]
      - [/q/ankle_angle_r, /q/ankle_angle_l]
      - [/qdot/ankle_angle_r, /qdot/ankle_angle_l]
      - [/muscle/hamstrings_r/activation, /muscle/hamstrings_l/activation]
      - [/muscle/bifemsh_r/activation, /muscle/bifemsh_l/activation]
      - [/muscle/glut_max_r/activation, /muscle/glut_max_l/activation]
      - [/muscle/iliopsoas_r/activation, /muscle/iliopsoas_l/activation]
      - [/muscle/rect_fem_r/activation, /muscle/rect_fem_l/activation]
      - [/muscle/vasti_r/activation, /muscle/vasti_l/activation]
      - [/muscle/gastroc_r/activation, /muscle/gastroc_l/activation]
      - [/muscle/soleus_r/activation, /muscle/soleus_l/activation]
      - [/muscle/tib_ant_r/activation, /muscle/tib_ant_l/activation]
metrics: [gait]
# per-point derivatives (the default) build in under a second instead of ~29 s to expand the NLP;
# compile: true runs them as C (compiled once, ~10 s, cached): 54 iterations in 6.6 s
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 1000, compile: true}   # per-point derivatives as C, compiled once (docs/performance.md)
guess:                  # midpoints of the bounds, with the feet put on the ground (docs/problem_yaml.md)
  type: bounds
  ground_contact: {vertical: /q/pelvis_ty, penetration: 0.009}
