"""Maximum-height squat jump (problems/jump/squat_jump_2d.yaml) from a held squat, on a coarse
mesh from one guess for a quick look (about 30 s). Not a result to quote: this coarse, single-start
solve lands in another local optimum (0.27 m when written); the file's own settings (30 intervals
continued from coarser meshes, best of three guesses; about 2.5 minutes: `sinew solve
jump/squat_jump_2d`) give 0.34 m (docs/jump.md)."""
import ocp

problem = ocp.load_problem("jump/squat_jump_2d")
problem["mesh.intervals"] = 15    # the file: 30, continued from coarser meshes
problem["mesh.refine_from"] = []
problem["guess.starts"] = {}      # the file's own guess only
result = problem.solve(out="results")
assert result.success, result.status
m = result.metrics
print(f"jump height {m['jump_height_m']:.3f} m, take-off at {m['takeoff_time_s']:.3f} s, "
      f"{m['takeoff_vertical_velocity_mps']:.2f} m/s, peak vertical GRF {m['peak_vertical_grf_bw']:.2f} BW")
strongest = sorted(m["peak_muscle_force_over_f0"].items(), key=lambda kv: -kv[1])[:3]
print("largest peak F/F0:", ", ".join(f"{k} {v:.2f}" for k, v in strongest))
print("report:", result.report())
