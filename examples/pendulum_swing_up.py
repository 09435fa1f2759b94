"""Pendulum swing-up (problems/pendulum/swing_up.yaml): minimum time plus effort, solved in
memory, sampled and plotted; then the effort weight varied, each solve warm-started (primal and
dual) from the previous optimum."""
import ocp

problem = ocp.load_problem("pendulum/swing_up")  # a shipped problem; a path to your own file works too
problem["mesh.intervals"] = 30                    # any key of the YAML file, as `sinew solve --set`
result = problem.solve()                          # in memory: nothing is written
assert result.success, result.status
print(result)
print(f"final time {result.summary['final_time']:.4f} s")
times = [0.0, 0.2, 0.4, 0.6]
print("angle (rad) at", times, "s:", result.sample("/q/theta", times).round(4))

previous = result
for weight in (0.05, 0.2, 0.4):
    problem["goals.effort.weight"] = weight
    previous = problem.solve(guess=previous)  # warm start from the neighbouring optimum
    assert previous.success, previous.status
    print(f"effort weight {weight}: final time {previous.summary['final_time']:.4f} s after "
          f"{previous.summary['iterations']} iterations")

result.plot(["/q/theta", "/qdot/theta"], path="pendulum_swing_up.png")
