"""Skeleton benchmark: SX size, evaluation time and build time of the skeleton Functions.

Usage: python bench/skeleton.py [--compile] [--out bench/skeleton.json]

For each shipped model: coordinates, SX instruction counts of inverse dynamics, forward
dynamics and the mass matrix, their evaluation time (µs per evaluation, CasADi's SX virtual
machine, measured over a mapped batch so Python call overhead is excluded), and the time to
build the Skeleton with all its Functions from the model file. ``--compile`` also times a
from-scratch build of the extension (pip wheel, ~2-3 min, ~5 GB RAM).
"""
from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.append(str(Path(__file__).resolve().parent))  # after ROOT: bench/ocp.py must not shadow ocp

from _timing import mapped_eval_us  # noqa: E402


def bench_model(path: Path) -> dict:
    from ocp.model import load_model
    from ocp.model.skeleton import Skeleton

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec = load_model(path)
    t1 = time.perf_counter()
    sk = Skeleton(spec)
    fns = [sk.inverse_dynamics, sk.forward_dynamics, sk.mass_matrix, sk.bias_forces, sk.gravity_forces,
           sk.center_of_mass, sk.energy]
    for name in sk.frame_names:
        fns += [sk.frame_position(name), sk.frame_rotation(name), sk.frame_velocity(name), sk.frame_jacobian(name)]
    t2 = time.perf_counter()
    n, nb = sk.n_q, len(sk.body_names)
    rng = np.random.default_rng(0)
    q, v, a = sk.default_q + 0.1 * rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)
    W = np.zeros((6, nb))
    row = {"model": str(path.relative_to(ROOT)), "coordinates": n, "bodies": nb, "coupled": sk.is_coupled,
           "read_s": t1 - t0, "build_all_functions_s": t2 - t1, "n_functions": len(fns)}
    for key, f, args in (("inverse_dynamics", sk.inverse_dynamics, (q, v, a, W)),
                         ("forward_dynamics", sk.forward_dynamics, (q, v, a, W)),
                         ("mass_matrix", sk.mass_matrix, (q,))):
        try:
            fe = f if f.is_a("SXFunction") else f.expand()
        except RuntimeError:  # coupled models: forward dynamics holds an MX linear solve
            fe = f
        row[f"{key}_instructions"] = int(fe.n_instructions())
        row[f"{key}_us"] = mapped_eval_us(fe, args)
    return row


def bench_compile() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", tmp, str(ROOT)], check=True)
        return {"extension_wheel_build_s": time.perf_counter() - t}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--compile", action="store_true", help="also time building the extension from scratch")
    ap.add_argument("--out", default=str(ROOT / "bench" / "skeleton.json"))
    args = ap.parse_args()
    models = sorted((ROOT / "models").glob("*/model.yaml")) + sorted((ROOT / "models").glob("opensim/*.osim"))
    rows = [bench_model(p) for p in models]
    cols = ["model", "coordinates", "coupled", "build_all_functions_s", "inverse_dynamics_instructions",
            "inverse_dynamics_us", "forward_dynamics_instructions", "forward_dynamics_us",
            "mass_matrix_instructions", "mass_matrix_us"]
    heads = ["model", "n_q", "coupled", "build s", "ID instr", "ID µs", "FD instr", "FD µs", "M instr", "M µs"]
    print("| " + " | ".join(heads) + " |")
    print("|" + "---|" * len(heads))
    for r in rows:
        cells = [f"{r[c]:.3g}" if isinstance(r[c], float) else str(r[c]) for c in cols]
        print("| " + " | ".join(cells) + " |")
    out = {"machine": {"platform": platform.platform(), "processor": platform.processor(),
                       "cpus": __import__("os").cpu_count(), "python": platform.python_version()},
           "models": rows}
    if args.compile:
        out.update(bench_compile())
        print(f"extension wheel build: {out['extension_wheel_build_s']:.1f} s")
    Path(args.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
