# Objective: compare static optimisation with the dynamic optimisation it is meant to stand in
#   for (Anderson & Pandy 2001): solve the predictive 2D walk (min ∫ Σ u³ dt per distance, with
#   activation dynamics), then per frame min Σ a³ on that optimum's own motion and contact forces.
# Introduction: `sinew compare problems/stress/predict_walk_static_vs_dynamic.yaml` solves
#   ../gait/predict_2d.yaml (about a minute; or pass --dynamic-run RUN_DIR), runs static
#   optimisation at its 101 grid points with rigid-tendon force–length–velocity, and writes
#   report.md with per-muscle RMS and peak differences of F/F0 (docs/static_vs_dynamic.md).
#   Expect close agreement: slow motion, rigid tendons.
# States: the dynamic problem's; static: none.
# Controls: static: per frame 18 activations in [0.01, 1], reserves on the pelvis (residuals of
#   the dynamic solution's equilibrium, optimal force 100) and lumbar (its actuator, 1 N m).
# Parameters: none.
kind: compare
name: predict_walk_static_vs_dynamic
dynamic: ../gait/predict_2d.yaml
static:
  reserves: {"pelvis_.*": 100.0, lumbar: 1.0}
  static: {physiology: true, quantity: activation, exponent: 3}
