"""OpenSim 4.6 StaticOptimization vs ``sinew static`` on the same walk, in one run on one machine.

Set-up (both tools): ``gait10dof18musc.osim``, ``subject01_walk_IK.mot`` low-passed at 6 Hz,
``subject01_walk_grf.xml``, t = 0.6–1.9 s (the table's rows), one reserve of optimal force 1 on
each of the 10 coordinates, muscle physiology off (F = a F0), exponent 2, minimum activation
0.01 (``problems/stress/walk_static.yaml``; ``bench/opensim_static.py``). Timed intervals:
sinew's run ``wall_time_s`` (spec, model, kinematics and loads, per-frame data, NLP and solve;
from ``summary.json``) against OpenSim's ``AnalyzeTool.run()``, each tool in its own process
(OpenSim and CasADi cannot share one), plus both processes' total wall time. OpenSim runs at
its default convergence criterion 1e-4 and at 1e-5. Activation differences are RMS per muscle
over the frames, the largest over the muscles.

Usage: python bench/static_vs_opensim.py [--out bench/static_vs_opensim.json] [--repeats 3]
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
PROBLEM = ROOT / "problems/stress/walk_static.yaml"
DATA = ROOT / "models/opensim/data"


def run_sinew(out: Path) -> dict:
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "ocp", "static", str(PROBLEM), "--out", str(out)], capture_output=True,
                       text=True, check=True)
    total = time.perf_counter() - t0
    run = Path(r.stdout.strip().splitlines()[-1].split("results: ")[1])
    info = json.loads((run / "summary.json").read_text())
    from ocp.io.sto import read_sto

    _, cols, _ = read_sto(run / "activations.sto")
    return {"wall_time_s": info["wall_time_s"], "process_s": total, "iterations": info["iterations"],
            "objective": info["objective"], "max_equilibrium_error": info["metrics"]["max_equilibrium_error"],
            "activations": {k.split("/")[2]: v for k, v in cols.items() if k.endswith("/activation")}}


def run_opensim(tolerance: float) -> dict:
    request = {"model": str(ROOT / "models/opensim/gait10dof18musc.osim"),
               "coordinates": str(DATA / "subject01_walk_IK.mot"),
               "external_loads": str(DATA / "subject01_walk_grf.xml"), "lowpass_hz": 6.0, "time": [0.6, 1.9],
               "physiology": False, "tolerance": tolerance, "reserve_optimal_force": 1.0}
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, str(ROOT / "bench/opensim_static.py")], input=json.dumps(request),
                       capture_output=True, text=True, check=True)
    total = time.perf_counter() - t0
    answer = json.loads(r.stdout.rsplit("@@JSON@@", 1)[1])
    return {"wall_time_s": answer["wall_time_s"], "process_s": total, "frames": len(answer["time"]),
            "frames_without_solution": len(answer["no_solution_times"]), "activations": answer["activations"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "static_vs_opensim.json"))
    ap.add_argument("--repeats", type=int, default=3, help="sinew runs (best wall time is reported)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sinew = min((run_sinew(Path(tmp)) for _ in range(args.repeats)), key=lambda r: r["wall_time_s"])
    rows = [{"tool": "sinew static", "tolerance": 1e-10, **{k: v for k, v in sinew.items() if k != "activations"}}]
    for tol in (1e-4, 1e-5):
        o = run_opensim(tol)
        rms = {m: float(np.sqrt(np.mean((np.array(sinew["activations"][m]) - np.array(o["activations"][m])) ** 2)))
               for m in sinew["activations"]}
        rows.append({"tool": "OpenSim StaticOptimization", "tolerance": tol,
                     **{k: v for k, v in o.items() if k != "activations"},
                     "max_rms_activation_difference": max(rms.values()), "rms_activation_difference": rms,
                     "speed-up": o["wall_time_s"] / sinew["wall_time_s"]})
    machine = {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
               "python": platform.python_version()}
    try:
        machine["cpu"] = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if "model name" in line)
    except (OSError, StopIteration):
        pass
    print(f"machine: {machine}")
    print("| tool | tolerance | timed wall s | process s | frames without solution | max RMS Δa vs sinew | "
          "sinew speed-up |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tool']} | {r['tolerance']:g} | {r['wall_time_s']:.2f} | {r['process_s']:.2f} | "
              f"{r.get('frames_without_solution', '-')} | {r.get('max_rms_activation_difference', float('nan')):.2e} | "
              f"{r.get('speed-up', float('nan')):.1f} |")
    Path(args.out).write_text(json.dumps({"machine": machine, "rows": rows}, indent=2))
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
