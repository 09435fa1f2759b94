# Objective: predict a half gait cycle that walks at 1.2 m/s on average with minimal muscle
#   effort per distance, ∫ Σ u^3 dt / displacement (weight 10), as OpenSim Moco's
#   example2DWalking predictive part.
# Introduction: the planar 2D_gait model (10 coordinates, 18 De Groote muscles with rigid
#   tendons, lumbar coordinate actuator, 4 smooth contact spheres) walks a half gait cycle of
#   free duration in [0.4, 0.6] s; the average forward speed of the pelvis is 1.2 m/s (endpoint
#   constraint); the cycle is symmetric (final state = initial state with right and left
#   swapped, pelvis_tx excluded, activations swapped, lumbar control periodic). Nothing is
#   tracked. Solve from the tracking solution (sinew solve ... --guess RUN_DIR of
#   track_2d.yaml) or from the default guess. Hermite–Simpson, 50 mesh intervals, tolerances 1e-4.
# States: /q/<coordinate> (rad, m), /qdot/<coordinate>, /muscle/<m>/activation (-).
# Controls: /control/<m>/excitation (-), /control/lumbar (lumbar actuator, optimal force 1 N m).
# Parameters: none.
name: gait_predict_2d
model: ../../models/opensim/2D_gait.osim
dynamics:
  muscles: {tendon: rigid}
time: {initial: 0.0, final: [0.4, 0.6]}   # s, free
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
  effort: {type: effort, exponent: 3, divide_by_displacement: true, weight: 10.0}
  speed: {type: average_speed, output: "pelvis/position[0]", target: 1.2}   # m/s, endpoint constraint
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
references:             # plotted against in the stride figures (not tracked)
  coordinates: ../../models/opensim/data/referenceCoordinates.sto
  grf: ../../models/opensim/data/referenceGRF.sto
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 1000, compile: true,   # per-point derivatives as C, compiled once (docs/performance.md)
         objective_scale: 5}   # Ipopt weighs the effort 5x against the constraints: 310 instead of 688 iterations and a lower optimum (docs/gait.md)
guess:                  # midpoints of the bounds, walking forward, with the feet put on the ground
  type: bounds          # (docs/problem_yaml.md); a guess must move forward: the effort is divided by the displacement
  final: {/q/pelvis_tx: 0.9}
  ground_contact: {vertical: /q/pelvis_ty, penetration: 0.009}
