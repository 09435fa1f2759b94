# Study: squat-jump height against tendon compliance and knee-extensor strength. Two factors of
#   the 2D_gait nominal values, each shared by both legs: the tendon strain at one normalized
#   force of the Achilles tendon (soleus and gastrocnemius; > 1 = more compliant, stiffness is
#   proportional to 1 / strain) and of the patellar tendon (vasti and rectus femoris), and the
#   vasti's maximum isometric force. The jump is problems/jump/squat_jump_2d.yaml; every point
#   is re-optimised, starting from its nearest solved neighbour's primal and dual solution, the
#   grid walked outward from the nominal model (all factors 1).
# Sensitivities: exact derivatives of the objective and of the CoM's ballistic apex height at
#   take-off, com_apex_height@final (m; jump_height_m is this minus the standing CoM height,
#   which none of these parameters changes), and of the push-off duration (s).
# Note: the jump has many local optima (docs/jump.md); a point's neighbour can lead it to
#   another one than a cold start would (compare with warm_start: false).
kind: study
name: jump_tendon_stiffness
problem: ../jump/squat_jump_2d.yaml
parameters:
  model.muscles.{soleus,gastroc}_*.tendon_strain_at_one_norm_force: {scale: [0.75, 1.25, 3]}   # Achilles
  model.muscles.{vasti,rect_fem}_*.tendon_strain_at_one_norm_force: {scale: [0.75, 1.25, 3]}   # patellar
  model.muscles.vasti_*.max_isometric_force: {scale: [0.8, 1.2, 3]}
order: outward
chains: 1
sensitivities: [objective, com_apex_height@final, final_time]
