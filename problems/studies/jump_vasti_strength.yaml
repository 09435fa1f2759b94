# Study: squat-jump height against the strength of the knee extensors. The vasti's maximum
#   isometric force (both legs, one shared factor of the 2D_gait nominal) goes from 80 % to
#   120 %; the jump (problems/jump/squat_jump_2d.yaml) is re-optimised at each value, from the
#   nominal outward, each point warm-started from its nearest solved neighbour's primal and dual
#   solution.
# Sensitivities: the exact derivatives of the objective and of the apex height of the CoM at
#   take-off, com_apex_height@final (m; jump_height_m is this minus the standing CoM height,
#   which the vasti do not change), at every point. Checked against central differences of
#   1e-10 re-solves in tests/integration/test_study.py (slow).
kind: study
name: jump_vasti_strength
problem: ../jump/squat_jump_2d.yaml
parameters:
  model.muscles.vasti_*.max_isometric_force: {scale: [0.8, 1.2, 5]}   # factor of the nominal F0
order: outward
chains: 1
sensitivities: [objective, com_apex_height@final, final_time]
