"""The gallery (examples/*.py, one script per shipped task): each runs as a user would run it,
from an empty folder, and leaves what it says it writes. The jump, walking, static-vs-dynamic and
pedalling scripts (about 25-30 s each) are slow tests."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
SLOW = {"squat_jump.py", "walking_tracking.py", "static_vs_dynamic.py", "pedalling.py"}
#: what each script leaves in its folder (glob patterns), beside what it prints
WRITES = {"pendulum_swing_up.py": ["pendulum_swing_up.png"], "arm_reach.py": ["arm_reach_activations.png"],
          "squat_to_stand.py": ["results/squat_to_stand_torque/*/report.html"],
          "squat_jump.py": ["results/squat_jump_2d/*/report.html"], "walking_tracking.py": ["walking_angles.png"],
          "static_optimisation.py": ["results/walk_static/*/activations.sto"],
          "parameter_study.py": ["results/pendulum_mass/*/study.csv"],
          "static_vs_dynamic.py": ["results/walk_static_vs_dynamic/*/report.html"],
          "pedalling.py": ["pedalling_activations.png"]}


def test_every_example_is_listed():
    assert {p.name for p in EXAMPLES} == set(WRITES)
    readme = (ROOT / "examples/README.md").read_text()
    assert all(f"`{p.name}`" in readme for p in EXAMPLES)


@pytest.mark.parametrize("script", [pytest.param(p, id=p.stem, marks=[pytest.mark.slow] if p.name in SLOW else [])
                                    for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=900,
                       env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-4000:]
    assert "Traceback" not in r.stderr
    for pattern in WRITES[script.name]:
        assert list(tmp_path.glob(pattern)), f"{script.name} did not write {pattern}"
