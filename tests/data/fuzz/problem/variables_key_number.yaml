name: pendulum_swing_up
model: pendulum
dynamics:
  mode: implicit
  actuators:
    theta:
      optimal_force: 10.0
      bounds:
      - -1.0
      - 1.0
time:
  initial: 0.0
  final:
  - 0.5
  - 5.0
mesh:
  intervals: 50
  scheme: hermite_simpson
variables:
  /q/theta:
    bounds:
    - -10.0
    - 10.0
    initial: 0.0
    final: 3.141592653589793
  /qdot/theta:
    bounds:
    - -20.0
    - 20.0
    initial: 0.0
    final: 0.0
  1:
    bounds:
    - -1.0
    - 1.0
goals:
  time:
    type: final_time
    weight: 1.0
  effort:
    type: effort
    weight: 0.1
    exponent: 2
solver:
  tolerance: 1.0e-08
  max_iterations: 500
