# Study: predictive walking (problems/gait/predict_2d.yaml: a half gait cycle of the planar
#   2D_gait model, minimal muscle effort per distance, ∫Σu³dt / displacement) at average speeds
#   from 0.8 to 1.8 m/s. The speed is the average_speed goal's target, an NLP parameter, so the
#   six points share one NLP; the chain starts next to the problem's own 1.2 m/s and goes
#   outward (1.2, 1.4, 1.0, 1.6, 0.8, 1.8 m/s), each point warm-started from its nearest solved
#   neighbour's primal and dual solution. Reported per point: stride length (m), duration of the
#   half cycle (s), effort per distance, stance fraction and peak loads (summary metrics).
# Sensitivities: d(objective)/d(speed) (envelope theorem) and d(final_time)/d(speed), exact.
# Not yet: metabolic cost of transport (J/(kg m)); the U-shaped human curve needs a metabolic
#   energy model (Umberger 2010 / Bhargava 2004), which sinew does not have yet.
kind: study
name: gait_speed
problem: ../gait/predict_2d.yaml
set: {time.final: [0.3, 0.8]}   # s: the half cycle's duration free beyond predict_2d's [0.4, 0.6], which
                                # the fastest and slowest speeds would reach
parameters:
  goals.speed.target: {range: [0.8, 1.8, 6]}   # m/s
order: outward
chains: 1
sensitivities: [objective, final_time, goals.effort]
