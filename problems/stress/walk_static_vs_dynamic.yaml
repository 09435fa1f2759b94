# Objective: compare static optimisation (per frame min Σ (F/F0)²) with dynamic stress
#   minimisation (min ∫ Σ (F/F0)² dt with full dynamics and activation dynamics) on subject01's
#   walk: the same model, motion, ground reactions, reserves and criterion.
# Introduction: `sinew compare problems/stress/walk_static_vs_dynamic.yaml` solves
#   walk_stress_dynamic.yaml (tracking the 6 Hz IK under the measured ground reactions, about
#   10 s), then static optimisation at its 66 grid points on its motion with the same
#   ExternalLoads (rigid-tendon force–length–velocity, physiology on) and writes report.md with
#   per-muscle RMS and peak differences of F/F0 (docs/static_vs_dynamic.md). Expect close
#   agreement: walking is slow and the tendons are rigid.
# States: the dynamic problem's; static: none.
# Controls: static: per frame 18 activations in [0.01, 1], and the dynamic problem's reserves
#   (pelvis residuals 100, leg reserves 1, lumbar 100).
# Parameters: none.
kind: compare
name: walk_static_vs_dynamic
dynamic: walk_stress_dynamic.yaml
static:
  reserves: {"pelvis_.*": 100.0, "(hip_flexion|knee_angle|ankle_angle)_[rl]": 1.0, lumbar_extension: 100.0}
  static: {physiology: true, quantity: stress, exponent: 2}
