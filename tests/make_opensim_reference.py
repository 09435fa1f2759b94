"""Regenerate the stored OpenSim answers in tests/data/opensim_reference/.

Runs the test modules that use ``tests/opensim_oracle.py`` under pytest with live OpenSim and
``SINEW_RECORD_OPENSIM=1`` (every marker, slow tests included), after deleting their store
files, so that each store file holds exactly the answers its module asks for; then lists what it
wrote. Needs opensim installed (``pip install -e ".[test]"``)::

    python tests/make_opensim_reference.py                          # every module
    python tests/make_opensim_reference.py tests/unit/test_paths.py  # some modules

Commit the changed files under tests/data/opensim_reference/ with the test change.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import shlex
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
sys.path.insert(0, str(TESTS))
from opensim_oracle import STORE, load_store, store_file


def oracle_modules() -> list[Path]:
    """Test modules that import opensim_oracle."""
    return sorted(p for p in TESTS.rglob("test_*.py")
                  if "opensim_oracle" in p.read_text() and p.name != "test_opensim_reference.py")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("modules", nargs="*", type=Path, help="test modules (default: every module using the oracle)")
    args = parser.parse_args(argv)
    if importlib.util.find_spec("opensim") is None:
        print("opensim is not installed: the reference can only be recorded from live OpenSim", file=sys.stderr)
        return 2
    modules = [m.resolve() for m in args.modules] or oracle_modules()
    for m in modules:
        if not m.is_file() or TESTS not in m.parents:
            print(f"{m}: not a test module under {TESTS}", file=sys.stderr)
            return 2
    for m in modules:
        store_file(m).unlink(missing_ok=True)
    env = dict(os.environ, SINEW_RECORD_OPENSIM="1", SINEW_OPENSIM="live",
               PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "", *map(str, modules)]
    print("$ SINEW_RECORD_OPENSIM=1", shlex.join(command[2:]), flush=True)
    status = subprocess.run(command, cwd=ROOT, env=env, check=False).returncode
    print()
    total = 0
    for m in modules:
        store = store_file(m)
        rel = store.relative_to(ROOT)
        if not store.is_file():
            print(f"{rel}: nothing recorded")
            continue
        data = load_store(store)
        size = store.stat().st_size
        total += size
        print(f"{rel}: {len(data['entries'])} answers, {size / 1024:.0f} KiB, OpenSim {data['opensim_version']}, "
              f"recorded {data['recorded']}")
        for e in data["entries"]:
            print(f"    {e['key']}  {e['test']}")
    everything = sum(p.stat().st_size for p in STORE.rglob("*") if p.is_file())
    print(f"written {total / 1024:.0f} KiB; the store is {everything / 1024:.0f} KiB")
    if status != 0:
        print(f"pytest exited with status {status}: check the failures above (answers were recorded regardless)",
              file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
