# Objective: dynamic stress minimisation of subject01's walk: min ∫ Σ (F/F0)² dt with full
#   skeletal dynamics, activation dynamics and rigid tendons, while tracking the inverse
#   kinematics (weight 1000 per coordinate, rad² or m²) under the measured ground reactions;
#   the reserves and pelvis residuals cost ∫ Σ r² dt.
# Introduction: gait10dof18musc (planar, 10 coordinates, 18 muscles), t = 0.6–1.9 s, the
#   ExternalLoads of subject01_walk_grf.xml at the clock's time. Pelvis residuals (optimal force
#   100 N or N m) absorb what the measured loads and kinematics do not balance; leg reserves have
#   optimal force 1 N m; the lumbar joint has no muscles (optimal force 100 N m). Trapezoidal,
#   65 intervals (0.02 s). Guess: the IK table (speeds its derivatives). The dynamic side of
#   the walk's static vs dynamic comparison (docs/static_vs_dynamic.md).
# States: /q/<coordinate>, /qdot/<coordinate>, /muscle/<m>/activation, /time (s, the clock).
# Controls: /control/<m>/excitation, /control/<coordinate> (reserves and residuals).
# Parameters: none.
name: walk_stress_dynamic
model: ../../models/opensim/gait10dof18musc.osim
dynamics:
  external_loads: ../../models/opensim/data/subject01_walk_grf.xml
  muscles: {tendon: rigid}
  actuators:
    "pelvis_.*": {optimal_force: 100.0, bounds: [-50, 50]}
    "(hip_flexion|knee_angle|ankle_angle)_[rl]": {optimal_force: 1.0, bounds: [-500, 500]}
    lumbar_extension: {optimal_force: 100.0, bounds: [-50, 50]}
time: {initial: 0.6, final: 1.9}
mesh: {intervals: 65, scheme: trapezoidal}
variables:
  "/qdot/.*": {bounds: [-20.0, 20.0]}
goals:
  track: {type: state_tracking, file: ../../models/opensim/data/subject01_walk_IK.mot, lowpass_hz: 6,
          weight: 1000.0, weights: {"/q/.*": 1.0}}
  stress: {type: integral, output: muscle_norm_forces, exponent: 2}
  reserves: {type: effort, controls: "/control/[^/]+"}
guess: {type: table, file: ../../models/opensim/data/subject01_walk_IK.mot}
solver: {tolerance: 1.0e-4, constraint_tolerance: 1.0e-4, max_iterations: 2000}
