"""Does the squat jump's reported height hang on the last digits of an input? (the task-fidelity
issue, DECISIONS.md: perturbing an input by 1e-12 relative must move the height by < 1 mm)

Solves problems/jump/squat_jump_2d.yaml as `sinew solve` does (30 intervals, its own guess and
its guess.starts, the best objective kept) with the held squat's hip and knee angles (both
legs; 1.2217 rad in the file) multiplied by 1 + eps for each eps, at each Ipopt tolerance
(`solver.tolerance` and `solver.constraint_tolerance`), and prints every start's height and
iterations and the reported height.

Usage: python bench/jump_reproducibility.py [--eps 0 1e-12] [--tol 1e-4 1e-6] [--out bench/jump_reproducibility.json]
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SQUAT = 1.2217  # rad: hip flexion = -knee angle of the held squat in the file
BOUND = 1.2392  # rad: the 1-degree bound beyond it


def solve(eps: float, tol: float) -> dict:
    from ocp.problem.spec import load_problem_spec
    from ocp.run import solve_continued, summary

    over = {"solver.tolerance": tol, "solver.constraint_tolerance": tol}
    for side in "rl":
        over[f"variables./q/hip_flexion_{side}"] = {"initial": SQUAT * (1 + eps), "bounds": [-0.5, BOUND]}
        over[f"variables./q/knee_angle_{side}"] = {"initial": -SQUAT * (1 + eps), "bounds": [-BOUND, 0.0]}
    t0 = time.perf_counter()
    run, sol, report = solve_continued(load_problem_spec(ROOT / "problems/jump/squat_jump_2d.yaml", over), print_level=0)
    m = summary(run, sol, time.perf_counter() - t0)["metrics"]
    return {"eps": eps, "tolerance": tol, "status": sol.status, "jump_height_m": m["jump_height_m"],
            "takeoff_time_s": m["takeoff_time_s"], "objective": sol.objective, "wall_time_s": time.perf_counter() - t0,
            "starts": [{"start": st["start"], "iterations": st["iterations"], "status": st["status"],
                        "objective": st["objective"], "jump_height_m": st["metrics"].get("jump_height_m")}
                       for st in report.get("starts", [])]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--eps", type=float, nargs="+", default=[0.0, 1e-12])
    ap.add_argument("--tol", type=float, nargs="+", default=[1e-4, 1e-6])
    ap.add_argument("--out", default=str(ROOT / "bench/jump_reproducibility.json"))
    args = ap.parse_args()
    rows = []
    print("| tolerance | eps | starts: height (m), iterations | reported height (m) | take-off t (s) | wall (s) |")
    print("|---|---|---|---|---|---|")
    for tol in args.tol:
        for eps in args.eps:
            r = solve(eps, tol)
            rows.append(r)
            starts = "; ".join(f"{st['jump_height_m']:.4f}, {st['iterations']}" if st["jump_height_m"] is not None
                               else f"failed, {st['iterations']}" for st in r["starts"])
            print(f"| {tol:g} | {eps:g} | {starts} | {r['jump_height_m']:.4f} | {r['takeoff_time_s']:.3f} | "
                  f"{r['wall_time_s']:.0f} |", flush=True)
    for tol in args.tol:
        h = [r["jump_height_m"] for r in rows if r["tolerance"] == tol]
        print(f"tolerance {tol:g}: reported heights spread {1e3 * (max(h) - min(h)):.1f} mm over eps {args.eps}")
    Path(args.out).write_text(json.dumps({"machine": platform.processor() or platform.machine(),
                                          "python": platform.python_version(), "results": rows}, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
