"""Warm-started studies: iterations and wall time warm vs cold, and 1 vs 2 Dask workers.

    python bench/sweep.py [--study problems/studies/gait_speed.yaml] [--intervals 25]
                          [--json bench/sweep.json]

Runs ``sinew sweep`` four times on the study (each in its own process, one after the other):

1. warm: one chain, in-process (``--workers 0``), every point after the first warm-started;
2. cold: the same points each solved as ``sinew solve`` would (``warm_start: false``);
3. and 4. two independent chains (``chains: 2``, warm) on a Dask LocalCluster of one worker,
   then of two workers.

Prints a table (total Ipopt iterations, summed Ipopt times, wall time of the command) and
writes it as JSON. With ``solver.compile`` the first run compiles the per-point derivatives if
they are not cached yet (run the bench twice for clean wall times).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def sweep(study: Path, out: Path, sets: list[str], workers: int) -> dict:
    cmd = [sys.executable, "-m", "ocp", "sweep", str(study), "--out", str(out), "--workers", str(workers), "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t
    if r.returncode not in (0, 1):
        raise SystemExit(f"sinew sweep failed ({r.returncode}):\n{r.stderr[-3000:]}")
    run_dir = Path(next(line.split("study run: ", 1)[1] for line in r.stdout.splitlines()
                        if line.startswith("study run: ")))
    info = json.loads((run_dir / "study.json").read_text())
    rows = [json.loads((run_dir / "points" / f"{k:04d}" / "summary.json").read_text())
            for k in range(info["points"])]
    return {"wall_s": wall, "iterations": info["total_iterations"], "converged": info["converged"],
            "points": info["points"], "point_wall_s": info["total_point_wall_time_s"],
            "solve_s": sum(r["solve_time_s"] for r in rows), "objectives": [r["objective"] for r in rows],
            "iterations_per_point": [r["iterations"] for r in rows],
            "warm_start": [r["study"]["warm_start"] for r in rows], "run_dir": str(run_dir)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default=str(ROOT / "problems/studies/gait_speed.yaml"))
    ap.add_argument("--intervals", type=int, help="mesh intervals of the base problem (default: its own)")
    ap.add_argument("--json", default=str(ROOT / "bench/sweep.json"))
    args = ap.parse_args()
    study = Path(args.study)
    import yaml

    own = dict(yaml.safe_load(study.read_text()).get("set") or {})  # --set set=... replaces the study's own
    base = [f"set={json.dumps({**own, 'mesh.intervals': args.intervals})}"] if args.intervals else []
    out = Path(tempfile.mkdtemp(prefix="sinew-bench-sweep-"))
    t = time.perf_counter()
    results = {"warm, 1 chain, in-process": sweep(study, out, base, 0)}
    results["cold (every point as sinew solve), in-process"] = sweep(study, out, [*base, "warm_start=false"], 0)
    results["warm, 2 chains, 1 Dask worker"] = sweep(study, out, [*base, "chains=2"], 1)
    results["warm, 2 chains, 2 Dask workers"] = sweep(study, out, [*base, "chains=2"], 2)
    total = time.perf_counter() - t
    mesh = args.intervals or "the base problem's"
    print(f"\n{study.name}, {mesh} mesh intervals; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores")
    print(f"{'run':<48} {'points ok':>9} {'iterations':>10} {'solve s':>8} {'wall s':>8}")
    for name, r in results.items():
        print(f"{name:<48} {r['converged']:>4}/{r['points']:<4} {r['iterations']:>10} {r['solve_s']:>8.1f} "
              f"{r['wall_s']:>8.1f}")
    warm, cold = results["warm, 1 chain, in-process"], results["cold (every point as sinew solve), in-process"]
    one, two = results["warm, 2 chains, 1 Dask worker"], results["warm, 2 chains, 2 Dask workers"]
    ratios = {"cold/warm iterations": cold["iterations"] / max(warm["iterations"], 1),
              "cold/warm solve time": cold["solve_s"] / max(warm["solve_s"], 1e-9),
              "1/2 workers wall time": one["wall_s"] / max(two["wall_s"], 1e-9)}
    for k, v in ratios.items():
        print(f"{k}: {v:.2f}x")
    print("iterations per point (warm):", warm["iterations_per_point"], "from", warm["warm_start"])
    print("iterations per point (cold):", cold["iterations_per_point"])
    Path(args.json).write_text(json.dumps({"study": str(study), "intervals": args.intervals, "results": results,
                                           "ratios": ratios, "bench_wall_s": total, "machine": {"processor": platform.processor(),
                                                                              "cores": os.cpu_count()}}, indent=2))
    print(f"written: {args.json}")


if __name__ == "__main__":
    main()
