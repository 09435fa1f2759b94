# Objective: muscle redundancy on prescribed kinematics (OpenSim MocoInverse's problem): the
#   muscle excitations and reserves that reproduce subject01's walk with the least
#   ∫ (Σ e² + Σ r²) dt, with activation dynamics.
# Introduction: gait10dof18musc (planar, 10 coordinates, 18 muscles, rigid tendons). The
#   skeleton moves as the IK table prescribes (low-passed at 6 Hz, splined as OpenSim does),
#   with the measured ground reactions (ExternalLoads); its only state is the clock /time.
#   At every grid point the muscles and reserves (optimal force 1 on each coordinate, as in
#   walk_static.yaml) must make the inverse-dynamics moments. t = 0.6–1.9 s, 0.02 s mesh
#   intervals as MocoInverse; docs/static_vs_dynamic.md.
# States: /time (s), /muscle/<m>/activation (-).
# Controls: /control/<m>/excitation (-), /control/<coordinate> (reserve, N m or N per unit).
# Parameters: none.
name: walk_inverse
model: ../../models/opensim/gait10dof18musc.osim
dynamics:
  motion: {coordinates: ../../models/opensim/data/subject01_walk_IK.mot, lowpass_hz: 6}
  external_loads: ../../models/opensim/data/subject01_walk_grf.xml
  muscles: {tendon: rigid}
  actuators: {".*": {optimal_force: 1.0, bounds: [-1000, 1000]}}   # reserves
time: {initial: 0.6, final: 1.9}
mesh: {intervals: 65, scheme: trapezoidal}
goals:
  effort: {type: effort}
solver: {tolerance: 1.0e-6, constraint_tolerance: 1.0e-6, max_iterations: 1000, compile: true}   # per-point derivatives as C, compiled once
