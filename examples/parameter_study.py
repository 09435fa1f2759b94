"""A warm-started parameter study (problems/studies/pendulum_mass.yaml, kind: study): the
pendulum swing-up over rod mass and effort weight, with exact sensitivities of the optimum."""
import ocp

study = ocp.load_problem("studies/pendulum_mass")
result = study.solve(out="results")  # as `sinew sweep --workers 0`: in this process
assert result.success, result.summary
for row in result.table:
    print(f"mass ×{row['scale(model.bodies.rod.mass)']:.1f}, effort weight {row['goals.effort.weight']:.2f}: "
          f"final time {row['final_time']:.4f} s, d(final time)/d(mass scale) "
          f"{row['d(final_time)/d(scale(model.bodies.rod.mass))']:.4f} ({row['iterations']} iterations, "
          f"warm start from {row['warm_start']})")
