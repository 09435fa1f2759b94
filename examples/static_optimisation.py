"""Static optimisation of measured walking (problems/stress/walk_static.yaml, kind: static):
per frame min Σa² subject to the joint moments of inverse dynamics with the ground reactions,
as OpenSim's StaticOptimization; peak activations and one muscle's activation over time."""
import ocp

problem = ocp.load_problem("stress/walk_static")
problem["motion.time"] = [0.6, 1.0]   # a part of the file's 0.6-1.9 s
result = problem.solve(out="results")  # a static file always writes its run directory
assert result.success, result.status
peaks = result.metrics["peak_activation"]
for m, a in sorted(peaks.items(), key=lambda kv: -kv[1])[:4]:
    print(f"{m:14s} peak activation {a:.3f}")
print("soleus_r activation at 0.6, 0.8, 1.0 s:", result.sample("/forceset/soleus_r/activation", [0.6, 0.8, 1.0]).round(3))
print("largest equilibrium error:", result.metrics["max_equilibrium_error"])
