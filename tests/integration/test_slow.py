"""Long solves (``pytest -m slow``): full-size problems that take minutes."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def test_gait_tracking_coarse_mesh():
    """problems/gait/track_2d.yaml at 25 intervals from the reference as guess. With the GRF goal
    on Moco's scale (weight 1/(m g)) the measured pelvis_tx RMS is 65 mm: the optimum walks
    slower than the reference, and Moco's optimum of the same problem at 50 intervals is within
    1.5 mm RMS of sinew's (bench/gait_vs_moco.py), so this is the problem's answer; the bound
    for translations is 0.08 m (it was 0.06 m with the GRF weight 1, measured 42 mm)."""
    from ocp.cli import _table_guess
    from ocp.io.sto import read_sto

    ref_file = ROOT / "models/opensim/data/referenceCoordinates.sto"
    run = Run.build(load_problem_spec(ROOT / "problems/gait/track_2d.yaml", {"mesh.intervals": 25}), print_level=0)
    sol = run.solve(guess=_table_guess(run, ref_file))
    assert sol.success, sol.status
    time, cols, _ = read_sto(ref_file)
    for column, values in cols.items():
        name = "/q/" + column.split("/")[3]
        rms = np.sqrt(np.mean((sol.get(name) - np.interp(sol.time, time, values)) ** 2))
        limit = 0.08 if name in ("/q/pelvis_tx", "/q/pelvis_ty") else np.radians(15)
        assert rms < limit, (name, rms)


def test_arm_reach_with_exact_wrapping_paths():
    """problems/arm/reach.yaml with the exact (smooth-wrapping) paths instead of the surrogate."""
    spec = load_problem_spec(ROOT / "problems/arm/reach.yaml", {"dynamics.muscles.paths": "exact"})
    sol = Run.build(spec, print_level=0).solve()
    assert sol.success, sol.status


@pytest.mark.parametrize("problem", ["squat_jump_2d", "countermovement_jump_2d"])
def test_full_size_jumps(problem):
    """The shipped jumps at their shipped mesh (30 intervals) from their automatic guesses.
    Measured: squat jump (elastic tendons) 0.23 m, take-off 1.93 m/s; countermovement jump
    (rigid tendons) 0.26 m, 1.83 m/s."""
    from ocp.run import Run, summary

    spec = load_problem_spec(ROOT / "problems/jump" / f"{problem}.yaml")
    run = Run.build(spec, print_level=0)
    sol = run.solve()
    assert sol.success, sol.status
    m = summary(run, sol, 0.0)["metrics"]
    assert m["jump_height_m"] > 0.15
    assert m["takeoff_vertical_velocity_mps"] > 1.2
