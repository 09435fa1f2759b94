"""OpenSim Moco 4.6 vs sinew on Moco's exampleSquatToStand part 1, in one run on one machine.

Problem (both tools): `squatToStand_3dof9musc.osim` with its muscles removed; coordinate
actuators hip 150 N m, knee 300 N m, ankle 150 N m, controls in [-1, 1]; minimise ∫ Σ u² dt;
t ∈ [0, 1] s; squat (hip -2, knee -2, ankle -0.5 rad) to stand (0, 0, 0) with zero speeds at
both ends; Hermite–Simpson, 25 mesh intervals; tolerances 1e-4. The patella coordinate is
coupled to the knee (CoordinateCouplerConstraint): Moco enforces it as a kinematic
constraint with multipliers, sinew eliminates it exactly (docs/coupled_joints.md).

OpenSim and CasADi cannot share a process (both wheels ship libcasadi), so Moco runs in a
subprocess. sinew's wall time is spec load + model load + NLP + solver construction + the best
of 5 solves, after one untimed warm-up build in the process (lazy imports; with the shipped
`compile: true` it also fills the cache), as shipped, interpreted with whole-NLP derivatives
(`compile: false`, with either `expand`), with per-point derivatives (interpreted and compiled),
and as shipped with an empty cache (the build includes generating and compiling the C
code, as on a machine's first run); Moco's is
study.solve() (its NLP construction and solve; model loading not included). Usage:
python bench/squat_vs_moco.py [--out bench/squat_vs_moco.json] [--skip-moco]
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
MODEL = ROOT / "models/opensim/squatToStand_3dof9musc.osim"
PROBLEM = ROOT / "problems/squat/squat_to_stand_torque.yaml"

MOCO_SCRIPT = r"""
import json, sys, time
import opensim as osim
osim.Logger.setLevelString("error")
model = osim.Model(sys.argv[1])
model.updForceSet().clearAndDestroy()
model.initSystem()
for name, force in (("hip_flexion_r", 150.0), ("knee_angle_r", 300.0), ("ankle_angle_r", 150.0)):
    act = osim.CoordinateActuator()
    act.setName("tau_" + name)
    act.setCoordinate(model.updCoordinateSet().get(name))
    act.setOptimalForce(force)
    act.setMinControl(-1.0)
    act.setMaxControl(1.0)
    model.addComponent(act)
study = osim.MocoStudy()
problem = study.updProblem()
problem.setModel(model)
problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(1.0))
problem.setStateInfo("/jointset/hip_r/hip_flexion_r/value", osim.MocoBounds(-2, 0.5), osim.MocoInitialBounds(-2), osim.MocoFinalBounds(0))
problem.setStateInfo("/jointset/knee_r/knee_angle_r/value", osim.MocoBounds(-2, 0), osim.MocoInitialBounds(-2), osim.MocoFinalBounds(0))
problem.setStateInfo("/jointset/ankle_r/ankle_angle_r/value", osim.MocoBounds(-0.5, 0.7), osim.MocoInitialBounds(-0.5), osim.MocoFinalBounds(0))
problem.setStateInfoPattern("/jointset/.*/speed", osim.MocoBounds(), osim.MocoInitialBounds(0), osim.MocoFinalBounds(0))
problem.addGoal(osim.MocoControlGoal("myeffort"))
solver = study.initCasADiSolver()
solver.set_num_mesh_intervals(25)
solver.set_transcription_scheme("hermite-simpson")
solver.set_optim_convergence_tolerance(1e-4)
solver.set_optim_constraint_tolerance(1e-4)
t = time.perf_counter()
sol = study.solve()
wall = time.perf_counter() - t
sol.unseal()
out = {"wall_s": wall, "iterations": sol.getNumIterations(), "objective": sol.getObjective(),
       "success": sol.success(), "status": sol.getStatus(), "time": list(sol.getTimeMat())}
for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r"):
    joint = {"hip_flexion_r": "hip_r", "knee_angle_r": "knee_r", "ankle_angle_r": "ankle_r"}[c]
    out[c] = list(sol.getStateMat("/jointset/%s/%s/value" % (joint, c)))
print("JSON" + json.dumps(out))
"""


def run_moco() -> dict:
    r = subprocess.run([sys.executable, "-c", MOCO_SCRIPT, str(MODEL)], check=False, capture_output=True, text=True)
    line = next((x for x in r.stdout.splitlines() if x.startswith("JSON")), None)
    if line is None:
        raise RuntimeError(f"Moco failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return json.loads(line[4:])


def run_sinew(repeats: int = 5, overrides: dict | None = None) -> dict:
    """Build (spec, model, NLP, solver) once and solve `repeats` times; best solve time.
    `overrides`: --set style changes of the problem file (None: as shipped)."""
    from ocp.problem.spec import load_problem_spec
    from ocp.run import Run

    t = time.perf_counter()
    run = Run.build(load_problem_spec(PROBLEM, overrides or {}), print_level=0)
    run.solver._solver(False)
    build = time.perf_counter() - t
    best, sol = np.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        sol = run.solve()
        best = min(best, time.perf_counter() - t)
    return {"build_s": build, "solve_s": best, "wall_s": build + best, "iterations": sol.iterations,
            "objective": sol.objective, "success": sol.success, "status": sol.status, "time": sol.time.tolist(),
            **{c: sol.get(f"/q/{c}").tolist() for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")},
            "n_variables": run.nlp.n_variables, "n_constraints": run.nlp.n_constraints,
            "expand": run.solver.settings.expand, "compile": run.solver.settings.compile,
            "derivatives": run.solver.settings.derivatives}


def first_compiled_run() -> dict:
    """`solver.compile: true` with an empty cache: the build includes generating and compiling
    the C code, as on the first run of this NLP on a machine."""
    import os
    import tempfile

    before = os.environ.get("SINEW_CACHE_DIR")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["SINEW_CACHE_DIR"] = cache
        try:
            return run_sinew(repeats=1, overrides={"solver.compile": True})
        finally:
            os.environ.pop("SINEW_CACHE_DIR") if before is None else os.environ.update(SINEW_CACHE_DIR=before)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "bench" / "squat_vs_moco.json"))
    ap.add_argument("--skip-moco", action="store_true")
    args = ap.parse_args()
    run_sinew(repeats=1)  # warm-up: one-time imports and file reads of this process, not timed
    s = run_sinew()
    variants = {"as shipped": s}
    for expand in (False, True):
        variants[f"whole, compile: false, expand: {str(expand).lower()}"] = run_sinew(
            overrides={"solver.compile": False, "solver.expand": expand, "solver.derivatives": "whole"})
    for compiled in (False, True):
        variants[f"per_point, compile: {str(compiled).lower()}"] = run_sinew(
            overrides={"solver.compile": compiled, "solver.derivatives": "per_point"})
    variants["compile: true, first run (compiles)"] = first_compiled_run()
    m = None if args.skip_moco else run_moco()
    print("| tool | wall s | iterations | objective | status |")
    print("|---|---|---|---|---|")
    if m:
        print(f"| Moco 4.6 | {m['wall_s']:.2f} | {m['iterations']} | {m['objective']:.6f} | {m['status']} |")
    for label, r in variants.items():
        print(f"| sinew ({label}) | {r['wall_s']:.3f} (build {r['build_s']:.3f} + solve {r['solve_s']:.3f}) | "
              f"{r['iterations']} | {r['objective']:.6f} | {r['status']} |")
    out = {"machine": {"platform": platform.platform(), "cpus": __import__("os").cpu_count()}, "sinew": s,
           "variants": variants, "moco": m}
    if m:
        rms = {c: float(np.degrees(np.sqrt(np.mean((np.interp(s["time"], m["time"], m[c]) - np.array(s[c])) ** 2))))
               for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")}
        out["rms_difference_deg"] = rms
        out["speedup"] = {label: m["wall_s"] / r["wall_s"] for label, r in variants.items()}
        out["speedup_solve_only"] = m["wall_s"] / s["solve_s"]
        out["objective_relative_difference"] = (s["objective"] - m["objective"]) / m["objective"]
        print("speed-up (Moco's study.solve() wall time over sinew build + solve): "
              + ", ".join(f"{label} {x:.0f}x" for label, x in out["speedup"].items())
              + f"; objective difference {100 * out['objective_relative_difference']:+.3f}%;"
              " coordinate RMS difference (deg): " + ", ".join(f"{k} {v:.3f}" for k, v in rms.items()))
    Path(args.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
