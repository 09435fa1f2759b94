"""OCP benchmark: NLP size, build time, solve time and iterations of the shipped problems at
several mesh sizes (build and solve time should grow about linearly with the mesh).

Usage: python bench/ocp.py [--out bench/ocp.json]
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

CASES = [("problems/pendulum/swing_up.yaml", (25, 50, 100))]


def main() -> None:
    from ocp.problem.spec import load_problem_spec
    from ocp.run import Run

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(ROOT / "bench" / "ocp.json"))
    args = ap.parse_args()
    extra = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "problems").rglob("*.yaml")
                   if not p.parent.name.startswith("_") and str(p.relative_to(ROOT)) not in dict(CASES))
    rows = []
    for problem, meshes in CASES + [(p, (25, 50)) for p in extra]:
        for scheme in ("trapezoidal", "hermite_simpson", "radau"):
            for n in meshes:
                spec = load_problem_spec(ROOT / problem, {"mesh.intervals": n, "mesh.scheme": scheme})
                t = time.perf_counter()
                run = Run.build(spec, print_level=0)
                run.solver._solver(False)  # include nlpsol construction (AD, expand) in build time
                build = time.perf_counter() - t
                sol = run.solve()
                rows.append({"problem": problem, "scheme": scheme, "intervals": n, "n_variables": run.nlp.n_variables,
                             "n_constraints": run.nlp.n_constraints, "build_s": build, "solve_s": sol.solve_time_s,
                             "iterations": sol.iterations, "success": sol.success, "objective": sol.objective})
    print("| problem | scheme | intervals | variables | constraints | build s | solve s | iterations | status |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['problem']} | {r['scheme']} | {r['intervals']} | {r['n_variables']} | {r['n_constraints']} | "
              f"{r['build_s']:.3f} | {r['solve_s']:.3f} | {r['iterations']} | {'ok' if r['success'] else 'FAILED'} |")
    out = {"machine": {"platform": platform.platform(), "cpus": __import__("os").cpu_count(),
                       "python": platform.python_version()}, "rows": rows}
    Path(args.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
