# Objective: static optimisation of walking, OpenSim's StaticOptimization set-up: per frame,
#   min Σ a² + Σ e² (muscle activations a, reserve controls e) subject to the joint moments.
# Introduction: gait10dof18musc (planar, 10 coordinates, 18 muscles) on subject01's walk
#   (inverse kinematics low-passed at 6 Hz, ground reactions from the ExternalLoads file),
#   frames 0.6–1.9 s (the table's rows, 0.01 s apart). One reserve of optimal force 1 on each
#   coordinate (OpenSim's tool fails without them). Muscle physiology off: F = a F0, as
#   OpenSim's use_muscle_physiology = false; docs/static_vs_dynamic.md. Run with `sinew static`.
# States: none (each frame on its own).
# Controls: per frame, 18 muscle activations in [0.01, 1] and 10 reserve controls.
# Parameters: none.
kind: static
name: walk_static
model: ../../models/opensim/gait10dof18musc.osim
motion:
  coordinates: ../../models/opensim/data/subject01_walk_IK.mot
  lowpass_hz: 6
  time: [0.6, 1.9]
  external_loads: ../../models/opensim/data/subject01_walk_grf.xml
reserves: {".*": 1.0}
static:
  criterion: polynomial
  quantity: activation
  exponent: 2
  physiology: false
  activation_bounds: [0.01, 1.0]
solver: {tolerance: 1.0e-10, max_iterations: 1000, print_level: 0}
