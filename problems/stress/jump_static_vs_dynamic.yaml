# Objective: compare static optimisation with the maximum-height squat jump: solve the jump
#   (muscles with elastic tendons and activation dynamics), then per frame min Σ a² on its own
#   motion and contact forces, and compare the muscle forces with the jump's.
# Introduction: `sinew compare problems/stress/jump_static_vs_dynamic.yaml` solves
#   ../jump/squat_jump_2d.yaml (a few minutes; or pass --dynamic-run RUN_DIR) and runs static
#   optimisation at its grid points with rigid tendons (the static model has no tendon states).
#   Expect differences: a fast, ballistic motion in which tendons store and return energy and
#   activations cannot follow the moments instantly (docs/static_vs_dynamic.md).
# States: the dynamic problem's; static: none.
# Controls: static: per frame 18 activations in [0.01, 1], reserves on the pelvis (residuals,
#   optimal force 100), lumbar (the jump's actuator, 150 N m) and weak ones on the leg joints
#   (1 N m: used only where the rigid-tendon muscles cannot make the moments).
# Parameters: none.
kind: compare
name: jump_static_vs_dynamic
dynamic: ../jump/squat_jump_2d.yaml
static:
  reserves: {"pelvis_.*": 100.0, lumbar: 150.0, ".*_[rl]": 1.0}   # weak leg reserves: only where rigid-tendon muscles fall short
  static: {physiology: true, quantity: activation, exponent: 2}
