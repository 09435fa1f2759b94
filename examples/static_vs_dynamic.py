"""Static vs dynamic optimisation on one walk (problems/stress/walk_static_vs_dynamic.yaml,
kind: compare): dynamic stress minimisation (min ∫Σ(F/F0)² with full dynamics, tracking the
measured motion under the measured ground reactions), then static optimisation on that
optimum's own motion; per-muscle differences and joint contact forces from both."""
import ocp

result = ocp.load_problem("stress/walk_static_vs_dynamic").solve(out="results")  # as `sinew compare`
assert result.success, result.summary
rows = sorted(result.table, key=lambda r: -r["rms_force_difference"])
for r in rows[:5]:
    print(f"{r['muscle']:14s} RMS Δ(F/F0) {r['rms_force_difference']:.4f}, peak F/F0 static "
          f"{r['peak_force_static']:.3f} / dynamic {r['peak_force_dynamic']:.3f}")
for joint, v in result.summary["joint_contact_bw"].items():
    print(f"{joint}: peak contact force {v['peak_static']:.2f} BW static, {v['peak_dynamic']:.2f} BW dynamic")
print("report:", result.report())
