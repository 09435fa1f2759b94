# Objective: minimise the integral of squared muscle excitations.
# Introduction: arm26 (OpenSim's 2-dof arm, 6 muscles with wrapping; models/opensim/arm26.osim)
#   lifts the hand: from the arm hanging at rest (shoulder 0, elbow 0 rad) to the shoulder at
#   0.5 rad and the elbow flexed to 1.5 rad, at rest, in 1 s. Muscle-driven with activation
#   dynamics and rigid tendons; Hermite–Simpson. Muscle paths: a degree-4 polynomial fitted to
#   the exact wrapped paths over the coordinate bounds below (errors in summary.json metrics);
#   `--set dynamics.muscles.paths=exact` uses the exact paths (minutes: arm26's ellipsoid wraps
#   are large expressions).
# States: /q/r_shoulder_elev, /q/r_elbow_flex (rad), their speeds (rad/s), and
#   /muscle/<m>/activation (-) for the 6 muscles.
# Controls: /control/<m>/excitation (-, in [0.01, 1]).
# Parameters: none.
name: arm_reach
model: ../../models/opensim/arm26.osim
dynamics:
  muscles: {tendon: rigid, paths: polynomial, polynomial_degree: 4}
time: {final: 1.0}
mesh: {intervals: 25, scheme: hermite_simpson}
variables:
  /q/r_shoulder_elev: {bounds: [-0.3, 1.0], initial: 0.0, final: 0.5}
  /q/r_elbow_flex: {bounds: [0.0, 2.0], initial: 0.0, final: 1.5}
  "/qdot/.*": {bounds: [-20, 20], initial: 0.0, final: 0.0}
goals:
  effort: {type: effort, weight: 1.0}
solver: {tolerance: 1.0e-6, max_iterations: 1000}
