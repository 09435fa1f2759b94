"""OpenSim Moco 4.6's MocoInverse vs sinew's muscle-redundancy problem on the same walk, one run.

Both tools get gait10dof18musc, ``subject01_walk_IK.mot`` low-passed at 6 Hz,
``subject01_walk_grf.xml``, t = 0.6–1.9 s, rigid tendons, De Groote muscles, reserves of optimal
force 1 on every coordinate, a 0.02 s mesh and tolerances 1e-3 (MocoInverse's defaults), and
minimise the squared excitations and reserve controls (``problems/stress/walk_inverse.yaml``
with ``solver.tolerance`` and ``constraint_tolerance`` set to 1e-3; ``bench/moco_inverse.py``).
What still differs:
- MocoInverse adds an initial-activation goal (a(0) = e(0)); its transcription is the one
  MocoInverse configures, sinew's is trapezoidal;
- it converts the Millard muscles to DeGrooteFregly2016 with its own mapping, while sinew's .osim
  import maps them itself (docs/muscles.md);
- its kinematics come from its own spline of the filtered table, not OpenSim's AnalyzeTool pipeline.

Timed: sinew's run ``wall_time_s`` (spec, model, kinematics, NLP, solve; its second run, with the
derivatives compiled and cached by the first) against Moco's
``MocoInverse.solve()``; each process's total wall time for information. Activation differences:
RMS per muscle at Moco's mesh times (sinew interpolated linearly), the largest over the muscles.

Usage: python bench/inverse_vs_moco.py [--out bench/inverse_vs_moco.json] [--sinew-set KEY=VALUE ...]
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
DATA = ROOT / "models/opensim/data"


def run_sinew(out: Path, tolerance: float, extra: list[str] = ()) -> dict:
    t0 = time.perf_counter()
    sets = [x for item in extra for x in ("--set", item)]
    r = subprocess.run([sys.executable, "-m", "ocp", "solve", str(ROOT / "problems/stress/walk_inverse.yaml"), "--out",
                        str(out), "--quiet", "--set", f"solver.tolerance={tolerance}",
                        "--set", f"solver.constraint_tolerance={tolerance}", *sets], capture_output=True, text=True,
                       check=True)
    total = time.perf_counter() - t0
    run = Path(r.stdout.strip().splitlines()[-1].split("results: ")[1])
    info = json.loads((run / "summary.json").read_text())
    with np.load(run / "solution.npz") as d:
        names = list(d["state_names"])
        acts = {n.split("/")[2]: d["states"][names.index(n)] for n in names if n.endswith("/activation")}
        t = d["time"]
    return {"wall_time_s": info["wall_time_s"], "process_s": total, "iterations": info["iterations"],
            "objective": info["objective"], "status": info["status"], "time": t, "activations": acts}


def run_moco(tolerance: float, guess_activation: float | None = None) -> dict:
    request = {"guess_activation": guess_activation, "model": str(ROOT / "models/opensim/gait10dof18musc.osim"),
               "coordinates": str(DATA / "subject01_walk_IK.mot"), "external_loads": str(DATA / "subject01_walk_grf.xml"),
               "lowpass_hz": 6.0, "time": [0.6, 1.9], "mesh_interval": 0.02, "reserve_optimal_force": 1.0,
               "tolerance": tolerance}
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, str(ROOT / "bench/moco_inverse.py")], input=json.dumps(request),
                       capture_output=True, text=True)
    total = time.perf_counter() - t0
    if r.returncode != 0 or "@@JSON@@" not in r.stdout:
        raise RuntimeError(f"MocoInverse failed:\n{r.stderr[-3000:]}")
    return {**json.loads(r.stdout.rsplit("@@JSON@@", 1)[1]), "process_s": total}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "inverse_vs_moco.json"))
    ap.add_argument("--tolerance", type=float, default=1e-3)
    ap.add_argument("--sinew-set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="also set this in sinew's problem (e.g. a muscle property as a parameter)")
    ap.add_argument("--same-guess", action="store_true",
                    help="also time each tool from the other's default guess (DECISIONS.md: the same-guess ratio)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:  # the first run fills the compile cache (compile: true)
        first = run_sinew(Path(tmp), args.tolerance, args.sinew_set)
        sinew = run_sinew(Path(tmp), args.tolerance, args.sinew_set)
        if args.same_guess:  # Moco's guess: activations and excitations at their bounds' midpoint 0.505
            sinew_moco_guess = run_sinew(Path(tmp), args.tolerance, [
                *args.sinew_set, 'guess.values={"/muscle/.*/activation": 0.505, "/control/.*/excitation": 0.505}'])
    print(f"sinew's first run (compiling its derivatives if the cache is empty): {first['wall_time_s']:.2f} s")
    moco = run_moco(args.tolerance)
    t = np.asarray(moco["time"])
    rms = {m: float(np.sqrt(np.mean((np.interp(t, sinew["time"], sinew["activations"][m]) - np.asarray(v)) ** 2)))
           for m, v in moco["activations"].items() if m in sinew["activations"]}
    machine = {"platform": platform.platform(), "python": platform.python_version()}
    try:
        machine["cpu"] = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if "model name" in line)
    except (OSError, StopIteration):
        pass
    def row(tool, r):
        return {"tool": tool, **{k: v for k, v in r.items() if k not in ("time", "activations")}}

    rows = [row("sinew (walk_inverse.yaml), its own guess (activations 0.05)", sinew),
            row("MocoInverse, its own guess (0.505)", moco)]
    if args.same_guess:
        moco_sinew_guess = run_moco(args.tolerance, guess_activation=0.05)
        rows += [row("sinew from Moco's guess (0.505)", sinew_moco_guess),
                 row("MocoStudy of MocoInverse from sinew's guess (0.05)", moco_sinew_guess)]
    print(f"machine: {machine}")
    print("| tool | timed wall s | process s | iterations | objective | status |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['tool']} | {r['wall_time_s']:.2f} | {r['process_s']:.2f} | {r['iterations']} | "
              f"{r['objective']:.6g} | {r['status']} |")
    print(f"speed-up (timed), each from its own guess: {moco['wall_time_s'] / sinew['wall_time_s']:.1f}x; largest RMS "
          f"activation difference {max(rms.values()):.4f} ({max(rms, key=rms.get)})")
    if args.same_guess:
        print(f"same guess, Moco's (0.505): {moco['wall_time_s'] / sinew_moco_guess['wall_time_s']:.1f}x; "
              f"same guess, sinew's (0.05): {moco_sinew_guess['wall_time_s'] / sinew['wall_time_s']:.1f}x")
    Path(args.out).write_text(json.dumps({"machine": machine, "rows": rows, "rms_activation_difference": rms}, indent=2))
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
