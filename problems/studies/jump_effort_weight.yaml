# Study: how much the squat jump's small effort term changes the jump. The effort goal of
#   problems/jump/squat_jump_2d.yaml (integral of the squared excitations and lumbar control,
#   weight 0.01 per s) regularises the maximum-height problem; a biomechanist wants it small
#   enough that it does not change the answer (< 1 mm of height) while it still removes
#   co-contraction that the height does not need. Its weight is an NLP parameter: every point
#   is re-optimised from its neighbour's primal and dual solution, walked from the shipped 0.01
#   down to 1e-4.
# Sensitivities: exact derivatives of the objective, of the CoM's ballistic apex height at
#   take-off (com_apex_height@final, m; jump_height_m is this minus the standing CoM height,
#   which the weight does not change) and of the push-off duration (s) with respect to the
#   weight.
kind: study
name: jump_effort_weight
problem: ../jump/squat_jump_2d.yaml
parameters:
  goals.effort.weight: [0.01, 0.003, 0.001, 0.0003, 0.0001]   # per s (the objective is in m)
order: snake   # in the listed order (one parameter): each point from the previous one
chains: 1
sensitivities: [objective, com_apex_height@final, final_time]
