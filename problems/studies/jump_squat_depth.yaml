# Study: squat-jump height against the depth of the held squat. The squat of
#   problems/jump/squat_jump_2d.yaml (hip 70 deg, knee -70 deg) is held at four depths, hip
#   flexion = -knee angle = 50, 60, 70 and 80 deg, both legs; at each depth the held start
#   (start: held) adjusts pelvis height and tilt and the ankles so the body is in static
#   equilibrium on flat feet with the smallest holding activations, and hips and knees may not
#   flex more than 1 deg beyond the start (no countermovement). The depth is a rebuilt key (the
#   pose is the NLP's fixed first point, not an NLP parameter). Every depth is solved cold, as
#   `sinew solve` solves the squat jump (its own guess and guess.starts, the best kept): a warm
#   start from the neighbouring depth's solution (same NLP layout) puts the fixed first point
#   10 deg outside its new bounds, and from there the 80-deg point was still at primal
#   infeasibility 1e3 after 8 minutes (2026-12-22).
# Sensitivities: none (the depth is not an NLP parameter).
# Note: the jump has many local optima (docs/jump.md); each depth reports the best of its
#   starts.
kind: study
name: jump_squat_depth
problem: ../jump/squat_jump_2d.yaml
parameters:   # rad: the hip and knee start angles and the bounds 1 deg beyond them, per side
  variables./q/hip_flexion_r.initial: [0.8727, 1.0472, 1.2217, 1.3963]
  variables./q/hip_flexion_l.initial: [0.8727, 1.0472, 1.2217, 1.3963]
  variables./q/knee_angle_r.initial: [-0.8727, -1.0472, -1.2217, -1.3963]
  variables./q/knee_angle_l.initial: [-0.8727, -1.0472, -1.2217, -1.3963]
  variables./q/hip_flexion_r.bounds: [[-0.5, 0.8901], [-0.5, 1.0647], [-0.5, 1.2392], [-0.5, 1.4137]]
  variables./q/hip_flexion_l.bounds: [[-0.5, 0.8901], [-0.5, 1.0647], [-0.5, 1.2392], [-0.5, 1.4137]]
  variables./q/knee_angle_r.bounds: [[-0.8901, 0.0], [-1.0647, 0.0], [-1.2392, 0.0], [-1.4137, 0.0]]
  variables./q/knee_angle_l.bounds: [[-0.8901, 0.0], [-1.0647, 0.0], [-1.2392, 0.0], [-1.4137, 0.0]]
combine: zip
order: outward
chains: 1
warm_start: false   # every point cold, see above
sensitivities: []
