"""Command-line interface: ``sinew model MODEL [--state FILE] [--json]``, ``sinew --version``.

Bad input exits with code 2 and one message naming the file and key; no traceback.
"""
from __future__ import annotations

import argparse
import json
import sys

from . import __version__
from .errors import InputError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sinew", description="Optimal control of musculoskeletal models.")
    p.add_argument("--version", action="version", version=f"sinew {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("model", help="summarise a model, or evaluate its dynamics at given states")
    m.add_argument("model", help="model.yaml or .osim path, a model folder, or a shipped model name (e.g. leg3)")
    m.add_argument("--state", metavar="STATE.json",
                   help='{"coordinates": {...}, "speeds": {...}, "accelerations": {...}} or a list of them')
    m.add_argument("--json", action="store_true", help="print JSON instead of text")
    return p


def _cmd_model(args) -> int:
    from .model import load_model
    from .model.inspect import evaluate_state, read_states, summary_text
    from .model.skeleton import Skeleton

    sk = Skeleton(load_model(args.model))
    if args.state is None:
        if args.json:
            print(json.dumps({"name": sk.spec.name, "total_mass": sk.spec.total_mass,
                              "coordinate_order": list(sk.coordinate_names), "bodies": list(sk.body_names),
                              "points": [p.name for p in sk.spec.points],
                              "contact_spheres": [s.name for s in sk.spec.contact_spheres]}, indent=2))
        else:
            print(summary_text(sk))
        return 0
    states, as_list = read_states(args.state, sk)
    results = [evaluate_state(sk, s) for s in states]
    out = results if as_list else results[0]
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for r in results:
            print("inverse dynamics (gravity only):", ", ".join(f"{k}={v:.6g}" for k, v in r["inverse_dynamics"].items()))
            print("com:", r["com"])
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return {"model": _cmd_model}[args.command](args)
    except InputError as exc:
        print(f"sinew: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
