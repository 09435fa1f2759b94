"""Muscle benchmark: build time of the shipped OpenSim models with their muscle paths, and the
evaluation cost of all muscle paths and tendon equilibrium residuals.

Usage: python bench/muscles.py [--out bench/muscles.json]

For each shipped ``.osim`` model: the time to read it (spec), build the Skeleton, build
``MusclePaths`` (including the choice of wrap segments) and its ``lengths`` /
``moment_arms`` / ``speeds`` Functions; then one SX Function of ``(q, v, a, F~T, dF~T/dt)``
returning all muscle–tendon lengths, moment arms, lengthening speeds and the implicit
fibre–tendon equilibrium residuals (``MuscleSet.implicit_residual``), with its SX instruction
count and evaluation time (µs per evaluation, CasADi's SX virtual machine, measured over a
mapped batch so that Python call overhead is excluded, as bench/skeleton.py does).
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.append(str(Path(__file__).resolve().parent))  # after ROOT: bench/ocp.py must not shadow ocp

from _timing import mapped_eval_us  # noqa: E402


def bench_model(path: Path) -> dict:
    import casadi as ca

    from ocp.model import load_model
    from ocp.model.muscles import MuscleSet
    from ocp.model.paths import MusclePaths, muscle_parameters
    from ocp.model.skeleton import Skeleton

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec = load_model(path)
    t1 = time.perf_counter()
    sk = Skeleton(spec)
    t2 = time.perf_counter()
    paths = MusclePaths(sk)
    fns = [paths.lengths, paths.moment_arms, paths.speeds]
    t3 = time.perf_counter()
    n, m = paths.n_q, paths.n_muscles
    muscles = MuscleSet(muscle_parameters(spec))
    q, v = ca.SX.sym("q", n), ca.SX.sym("v", n)
    a, ft, dft = (ca.SX.sym(k, m) for k in ("a", "ft", "dft"))
    l = paths.lengths(q)
    vmt = paths.speeds(q, v)
    res = muscles.implicit_residual(a, l, vmt, ft, dft)
    f = ca.Function("muscle_paths_and_equilibrium", [q, v, a, ft, dft], [l, paths.moment_arms(q), vmt, res])
    t4 = time.perf_counter()
    rng = np.random.default_rng(0)
    qn = sk.default_q + 0.1 * rng.normal(size=n)
    args = (qn, rng.normal(size=n), np.full(m, 0.3), np.full(m, 0.4), np.zeros(m))
    row = {"model": str(path.relative_to(ROOT)), "coordinates": n, "muscles": m,
           "wraps": sum(len(mu.wraps) for mu in spec.muscles),
           "conditional_points": sum(p.kind == "conditional" for mu in spec.muscles for p in mu.path_points),
           "moving_points": sum(p.kind == "moving" for mu in spec.muscles for p in mu.path_points),
           "read_s": t1 - t0, "skeleton_s": t2 - t1, "paths_s": t3 - t2, "build_total_s": t3 - t0,
           "combined_function_build_s": t4 - t3, "n_functions": len(fns),
           "lengths_instructions": int(paths.lengths.n_instructions()),
           "moment_arms_instructions": int(paths.moment_arms.n_instructions()),
           "all_instructions": int(f.n_instructions()),
           "lengths_us": mapped_eval_us(paths.lengths, (qn,)),
           "lengths_moment_arms_us": mapped_eval_us(paths.lengths_and_moment_arms, (qn,)),
           "all_us": mapped_eval_us(f, args)}
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "bench" / "muscles.json"))
    args = ap.parse_args()
    rows = [bench_model(p) for p in sorted((ROOT / "models").glob("opensim/*.osim"))]
    cols = ["model", "coordinates", "muscles", "wraps", "build_total_s", "lengths_instructions",
            "all_instructions", "lengths_us", "lengths_moment_arms_us", "all_us"]
    heads = ["model", "n_q", "muscles", "wraps", "build s", "l instr", "all instr", "l µs", "l+r µs",
             "l+r+v+residual µs"]
    print("| " + " | ".join(heads) + " |")
    print("|" + "---|" * len(heads))
    for r in rows:
        cells = [f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]) for c in cols]
        print("| " + " | ".join(cells) + " |")
    out = {"machine": {"platform": platform.platform(), "processor": platform.processor(),
                       "cpus": __import__("os").cpu_count(), "python": platform.python_version()},
           "models": rows}
    Path(args.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
