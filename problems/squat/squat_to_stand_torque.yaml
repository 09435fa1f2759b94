# Objective: minimise the integral of the squared controls of three coordinate actuators.
# Introduction: OpenSim Moco's exampleSquatToStand, part 1, reproduced: the one-legged
#   squatToStand_3dof9musc model (foot welded to ground, patella coupled to the knee by a
#   CoordinateCouplerConstraint) with its muscles removed rises from a squat (hip -2, knee -2,
#   ankle -0.5 rad) to standing (0, 0, 0) in 1 s, starting and ending at rest. Ideal
#   actuators: hip 150 N m, knee 300 N m, ankle 150 N m, controls in [-1, 1]. Hermite–Simpson,
#   25 mesh intervals, tolerances 1e-4 as in Moco's example (bench/squat_vs_moco.py compares).
# States: /q/hip_flexion_r, /q/knee_angle_r, /q/ankle_angle_r (rad) and their speeds (rad/s);
#   knee_angle_r_beta is a function of knee_angle_r, not a state.
# Controls: /control/hip_flexion_r, /control/knee_angle_r, /control/ankle_angle_r (-).
# Parameters: none.
name: squat_to_stand_torque
model: ../../models/opensim/squatToStand_3dof9musc.osim
dynamics:
  mode: implicit
  actuators:
    hip_flexion_r: {optimal_force: 150.0, bounds: [-1, 1]}
    knee_angle_r: {optimal_force: 300.0, bounds: [-1, 1]}
    ankle_angle_r: {optimal_force: 150.0, bounds: [-1, 1]}
time: {initial: 0.0, final: 1.0}
mesh: {intervals: 25, scheme: hermite_simpson}
variables:
  /q/hip_flexion_r: {bounds: [-2.0, 0.5], initial: -2.0, final: 0.0}
  /q/knee_angle_r: {bounds: [-2.0, 0.0], initial: -2.0, final: 0.0}
  /q/ankle_angle_r: {bounds: [-0.5, 0.7], initial: -0.5, final: 0.0}
  "/qdot/.*": {bounds: [-50.0, 50.0], initial: 0.0, final: 0.0}
goals:
  effort: {type: effort, weight: 1.0}
# compile: true: the NLP is compiled to C once (about 8 s, cached in ~/.cache/sinew), after which
# a solve takes 0.035 s instead of 0.19 s unexpanded or 1.2 s with the SX expansion
# (docs/performance.md); expand: false is what runs without a C compiler (compile: false)
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 1000, expand: false, compile: true,
         derivatives: whole}   # the whole NLP compiled: 19 iterations, where per-point assembly costs more (docs/performance.md)
