"""Squat and countermovement jumps (problems/jump/*.yaml): wall time, iterations, NLP size and
jump metrics as `sinew solve` runs them (the squat jump from its own guess and its
guess.starts); with --robustness also the squat jump from each of three other guesses alone
and at a finer mesh (issue: heights within 1 cm or the local optima reported).

With --refine: only the squat jump by mesh continuation: 30 intervals as shipped (with its
guess.starts), then 45 and 60, each solved from the previous mesh's solution at Ipopt's barrier
parameter 1e-4, as mesh.refine_from does (issue: heights at two mesh sizes within 1 cm).

Usage: python bench/jump.py [--out bench/jump.json] [--robustness] [--only squat_jump_2d] [--refine]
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

PROBLEMS = ("squat_jump_2d", "countermovement_jump_2d")
#: the squat jump from other guesses (--set overrides) and at a finer mesh
_STRAIGHT = {"/q/pelvis_tilt": 0.0, "/q/hip_flexion_.*": 0.0, "/q/knee_angle_.*": 0.0, "/q/ankle_angle_.*": -0.3,
             "/q/lumbar": 0.0}  # an upright, plantar-flexed take-off pose (the own guess keeps the knees at -20 deg)
VARIANTS = {
    "own guess alone": {},  # the issue's measure: the default guess at the shipped mesh, one start
    "take-off guess 0.4 s, knees straight": {"guess.final_time": 0.4, "guess.final": _STRAIGHT},
    "activations 0.3": {"guess.final_time": 0.4, "guess.final": _STRAIGHT,
                        "guess.values": {"/muscle/.*/activation": 0.3, "/control/.*/excitation": 0.3}},
    "take-off guess 0.3 s, knees straight": {"guess.final_time": 0.3, "guess.final": _STRAIGHT},
    "45 mesh intervals": {"mesh.intervals": 45},
}


#: mesh continuation (--refine): intervals, the first as shipped, then each from the previous mesh's solution
REFINE = (30, 45, 60)


def solve(problem: str, overrides: dict, guess=None):
    """Solve as `sinew solve` does: from the problem's guess, through its mesh.refine_from
    meshes if it has any; or from `guess` (a coarser mesh's solution, resampled onto the mesh and
    started at the continuation's barrier parameter), skipping them. Returns (the report row,
    the Solution); wall time and total iterations include the coarse meshes."""
    from dataclasses import replace

    from ocp.problem.spec import load_problem_spec
    from ocp.run import REFINE_MU_INIT, Run, solve_continued, summary

    t0 = time.perf_counter()
    spec = load_problem_spec(ROOT / "problems/jump" / f"{problem}.yaml", overrides)
    if guess is None:
        run, sol, report = solve_continued(spec, print_level=0)
    else:
        run = Run.build(replace(spec, mesh=replace(spec.mesh, refine_from=())), print_level=0)
        sol, report = run.solve(guess=guess, mu_init=REFINE_MU_INIT), {}
    stages, starts = report.get("continuation", []), report.get("starts", [])
    info = summary(run, sol, time.perf_counter() - t0)
    m = info["metrics"]
    return {"problem": problem, "overrides": overrides, "status": info["status"], "iterations": info["iterations"],
            "total_iterations": info["iterations"] + sum(st["iterations"] for st in stages)
                                + sum(st["iterations"] for st in starts if not st["chosen"]),
            "continuation": [(st["n_intervals"], st["iterations"], st["metrics"].get("jump_height_m")) for st in stages],
            "starts": [(st["start"], st["iterations"], st["metrics"].get("jump_height_m"), st["chosen"]) for st in starts],
            "wall_time_s": info["wall_time_s"], "solve_time_s": info["solve_time_s"],
            "n_variables": info["n_variables"], "n_constraints": info["n_constraints"],
            "n_intervals": info["n_intervals"], "objective": info["objective"],
            **{k: m.get(k) for k in ("jump_height_m", "takeoff_time_s", "takeoff_vertical_velocity_mps",
                                     "peak_vertical_grf_bw", "peak_hip_joint_reaction_bw",
                                     "peak_knee_joint_reaction_bw")}}, sol


def _row(label: str, r: dict) -> str:
    def f(key, fmt):
        return format(r[key], fmt) if r.get(key) is not None else "-"
    its = str(r["iterations"]) if not r["continuation"] else \
        " + ".join([f"{it} ({n})" for n, it, _ in r["continuation"]] + [f"{r['iterations']} ({r['n_intervals']})"])
    if r["starts"]:  # every start's iterations and height, the chosen one in bold
        its = "; ".join((f"**{it}: {h:.3f} m**" if chosen else f"{it}: {h:.3f} m") if h is not None else f"{it}: failed"
                        for _, it, h, chosen in r["starts"]) + (f"; then {its}" if r["continuation"] else "")
    return (f"| {label} | {r['status']} | {its} | {r['wall_time_s']:.1f} | {r['solve_time_s']:.1f} | "
            f"{r['n_variables']} | {f('jump_height_m', '.3f')} | {f('takeoff_vertical_velocity_mps', '.2f')} | "
            f"{f('takeoff_time_s', '.3f')} | {f('peak_vertical_grf_bw', '.2f')} | "
            f"{f('peak_hip_joint_reaction_bw', '.1f')} | {f('peak_knee_joint_reaction_bw', '.1f')} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(ROOT / "bench/jump.json"))
    ap.add_argument("--robustness", action="store_true")
    ap.add_argument("--only", choices=PROBLEMS)
    ap.add_argument("--refine", action="store_true",
                    help=f"only the squat jump by mesh continuation: {' -> '.join(map(str, REFINE))} intervals, "
                         "each from the previous solution")
    args = ap.parse_args()
    if args.refine:
        return refine(args)
    runs = [(p, "as shipped", {}) for p in PROBLEMS if args.only in (None, p)]
    if args.robustness:
        runs += [("squat_jump_2d", label, {**o, "guess.starts": {}}) for label, o in VARIANTS.items()]  # one start each
    results = []
    print("| problem / variant | status | iterations | wall (s) | solve (s) | variables | jump height (m) | "
          "take-off v (m/s) | take-off t (s) | peak GRF (BW) | peak hip JRF (BW) | peak knee JRF (BW) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for problem, label, overrides in runs:
        r, _ = solve(problem, overrides)
        r["variant"] = label
        results.append(r)
        print(_row(f"{problem}: {label}", r), flush=True)
    Path(args.out).write_text(json.dumps({"machine": platform.processor() or platform.machine(),
                                          "python": platform.python_version(), "results": results}, indent=2))
    print(f"wrote {args.out}")


def refine(args) -> None:
    """Mesh continuation of the squat jump: does the height converge when each finer mesh starts
    from the coarser mesh's optimum (the same local optimum, refined)?"""
    results, guess = [], None
    print("| intervals | guess | status | iterations | wall (s) | solve (s) | variables | jump height (m) | "
          "take-off v (m/s) | take-off t (s) | peak GRF (BW) | peak hip JRF (BW) | peak knee JRF (BW) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in REFINE:
        over = {"mesh.intervals": n, "mesh.refine_from": [], **({} if guess is None else {"guess.starts": {}})}
        r, sol = solve("squat_jump_2d", over, guess)
        r["variant"] = "shipped starts" if guess is None else f"{results[-1]['n_intervals']}-interval solution"
        results.append(r)
        print(_row(f"{n} | {r['variant']}", r), flush=True)
        if not sol.success:
            break
        guess = sol
    Path(args.out).write_text(json.dumps({"machine": platform.processor() or platform.machine(),
                                          "python": platform.python_version(), "refine": results}, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
