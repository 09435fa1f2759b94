# Study: how the pendulum swing-up (problems/pendulum/swing_up.yaml: minimum time plus effort,
#   a 10 N m torque limit) changes with the rod's mass and the effort weight. The mass is a
#   factor of the model's 1 kg (model.bodies.rod.mass, scale), the weight an absolute value;
#   both are NLP parameters, so the grid's 9 points share one NLP and each point after the
#   first starts from its neighbour's primal and dual solution.
# Sensitivities: exact derivatives of the objective (envelope theorem), the final time (s) and
#   the effort term at every point (parametric NLP sensitivity, ocp/study/sensitivity.py).
kind: study
name: pendulum_mass
problem: ../pendulum/swing_up.yaml
set: {mesh.intervals: 30}
parameters:
  model.bodies.rod.mass: {scale: [0.8, 1.2, 3]}   # factor of the nominal 1 kg
  goals.effort.weight: [0.05, 0.1, 0.2]           # (-)
combine: grid
chains: 1
sensitivities: [objective, final_time, goals.effort]
