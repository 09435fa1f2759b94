# Objective: swing a pendulum from hanging down to upright in minimum time plus effort.
# Introduction: a 1 kg, 1 m uniform rod hinged at the top (models/pendulum), driven by an
#   ideal torque actuator of at most 10 N m (gravity alone needs 4.9 N m at horizontal, so
#   it must pump). Torque-driven, implicit skeleton dynamics, Hermite–Simpson.
# States: /q/theta (rad, 0 = hanging), /qdot/theta (rad/s).
# Controls: /control/theta (-, torque / 10 N m, in [-1, 1]).
# Parameters: none.
name: pendulum_swing_up
model: pendulum
dynamics:
  mode: implicit
  actuators:
    theta: {optimal_force: 10.0, bounds: [-1.0, 1.0]}
time: {initial: 0.0, final: [0.5, 5.0]}      # s, free final time
mesh: {intervals: 50, scheme: hermite_simpson}
variables:
  /q/theta: {bounds: [-10.0, 10.0], initial: 0.0, final: 3.141592653589793}
  /qdot/theta: {bounds: [-20.0, 20.0], initial: 0.0, final: 0.0}
goals:
  time: {type: final_time, weight: 1.0}
  effort: {type: effort, weight: 0.1, exponent: 2}
solver: {tolerance: 1.0e-8, max_iterations: 500}
