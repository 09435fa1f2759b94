"""Every shipped problem solved as ``sinew solve`` solves it (its own guess, its starts and mesh
continuation), one after another: wall time, iterations, objective, and a fingerprint of the NLP
(objective and constraint norm at the problem's own guess) that a refactoring must leave as it
is. Used for before/after tables (docs/architecture.md).

Usage: python bench/problems.py [--only SUBSTRING ...] [--set key.path=value ...] [--out FILE.json]
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def fingerprint(nlp, w0, p) -> dict:
    """f and |g|₂ of the NLP at the scaled guess ``w0`` (NLP parameters ``p``)."""
    import casadi as ca

    fg = ca.Function("fg", [nlp.w, nlp.p], [nlp.f, nlp.g])
    f, g = fg(w0, p)
    return {"f_guess": float(f), "g_norm_guess": float(np.linalg.norm(np.array(g).ravel()))}


def solve_one(path: Path, overrides: dict) -> dict:
    from ocp.problem.phases import PhasedSpec, load_spec

    t0 = time.perf_counter()
    spec = load_spec(path, overrides)
    if isinstance(spec, PhasedSpec):
        try:
            from ocp.run import Run
            run = Run.build(spec, print_level=0)
            w0 = run.initial_w(run.default_guess())
        except (ImportError, AttributeError, TypeError):  # before issue 17: PhasedRun
            from ocp.phased import PhasedRun
            run = PhasedRun.build(spec, print_level=0)
            w0 = np.concatenate([r.initial_w(g) for r, g in zip(run.runs, run.default_guess())])
        fp = fingerprint(run.nlp, w0, run.nlp.p_default)
        sol = run.solve()
        nlp, extra = run.nlp, {}
    else:
        from ocp.run import Run, solve_continued

        built = []
        run, sol, report = solve_continued(spec, print_level=0, on_build=built.append)
        first = built[0]
        fp = fingerprint(first.nlp, first.initial_w(first.default_guess()), first.nlp.p_default)
        nlp = run.nlp
        extra = {"starts": [{k: s[k] for k in ("start", "iterations", "objective", "status")}
                            for s in report.get("starts", [])]}
    return {"problem": str(path.relative_to(ROOT)), "success": bool(sol.success), "status": sol.status,
            "iterations": int(sol.iterations), "objective": float(sol.objective),
            "wall_time_s": time.perf_counter() - t0, "n_variables": nlp.n_variables,
            "n_constraints": nlp.n_constraints, **fp, **extra}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--only", nargs="*", default=[], help="problems whose path contains one of these")
    ap.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    ap.add_argument("--out", default=str(ROOT / "bench" / "problems.json"))
    args = ap.parse_args()
    overrides = {k: yaml.safe_load(v) for k, _, v in (s.partition("=") for s in args.set)}
    paths = sorted(p for p in (ROOT / "problems").rglob("*.yaml") if not p.parent.name.startswith("_"))
    paths = [p for p in paths if not args.only or any(s in str(p) for s in args.only)]
    rows = []
    print("| problem | status | iterations | objective | wall s | f(guess) | abs g(guess) |")
    print("|---|---|---|---|---|---|---|")
    for path in paths:
        r = solve_one(path, overrides)
        rows.append(r)
        print(f"| {r['problem']} | {'ok' if r['success'] else r['status']} | {r['iterations']} | "
              f"{r['objective']:.10g} | {r['wall_time_s']:.1f} | {r['f_guess']:.10g} | {r['g_norm_guess']:.10g} |",
              flush=True)
    out = {"machine": {"platform": platform.platform(), "cpus": __import__("os").cpu_count(),
                       "python": platform.python_version()}, "overrides": overrides, "rows": rows}
    Path(args.out).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
