"""The squat jump (problems/jump/squat_jump_2d.yaml) on a coarse mesh: solves from the
problem's automatic guess, jumps, keeps the feet pushing (never pulling) on the ground, and the
optimal excitations re-simulated (explicit dynamics, scipy) reproduce the collocated motion
over each mesh interval. The full-size jumps are slow tests (test_slow.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ocp.analysis.metrics import output_along, standing_com_height
from ocp.problem.problem import build_problem
from ocp.problem.spec import load_problem_spec
from ocp.run import Run, summary

ROOT = Path(__file__).resolve().parents[2]
PROBLEM = ROOT / "problems/jump/squat_jump_2d.yaml"
INTERVALS = 15


@pytest.fixture(scope="module")
def jump():
    spec = load_problem_spec(PROBLEM, {"mesh.intervals": INTERVALS, "mesh.refine_from": []})
    run = Run.build(spec, print_level=0)
    sol = run.solve()
    return run, sol, summary(run, sol, 0.0)


def test_squat_jump_solves_and_jumps(jump):
    run, sol, info = jump
    assert sol.success, sol.status
    m = info["metrics"]
    assert m["jump_height_m"] > 0.15
    assert m["takeoff_vertical_velocity_mps"] > 1.0
    grf = output_along(run, sol, "contact_force")[1]
    assert grf.min() >= -1.0  # N: the ground pushes, never pulls
    assert grf[-1] <= 5.0 + 1e-3  # take-off
    body = run.problem.model.skeleton.spec
    weight = sum(b.mass for b in body.bodies) * np.linalg.norm(body.gravity)
    assert abs(grf[0] - weight) < 1e-3  # N: held at rest, the ground carries the body weight (start: held)
    for name in sol.state_names:
        if name.endswith("/activation"):
            a = sol.get(name)
            assert a.min() >= 0.01 - 1e-6 and a.max() <= 1.0 + 1e-6
    assert set(m["peak_muscle_force_over_f0"]) == set(run.problem.model.muscles.names)
    held = info["held_start"]  # summary.json reports the held squat: the given pose, low antagonists
    assert held["/q/knee_angle_r"] == pytest.approx(-1.2217, abs=1e-9)
    assert held["/muscle/tib_ant_r/activation"] == pytest.approx(0.01, abs=1e-6)
    assert held["/muscle/vasti_r/activation"] == pytest.approx(sol.get("/muscle/vasti_r/activation")[0])


def test_standing_reference_height_is_the_static_standing_com():
    """Upright standing under body weight: the CoM (about 0.96 m for 2D_gait) is a few mm
    lower than with the spheres just touching."""
    problem = build_problem(load_problem_spec(PROBLEM))
    sk = problem.model.skeleton
    h = standing_com_height(sk)
    assert 0.9 < h < 1.0


def test_resimulated_excitations_follow_the_collocated_motion(jump):
    """From each mesh node, integrate the explicit model (forward dynamics, explicit tendon
    dynamics: only excitations and the lumbar control are inputs) under the interpolated optimal
    controls over one mesh interval; the coordinates reach the next
    node's collocated values (rad or m). Measured at 15 intervals from the held squat
    (start: held): median 0.0066, max 0.016. Before, with the body weight
    on the ground at t = 0 (`static_start`), from the guess taking off at 0.6 s (88 iterations,
    0.238 m): median 0.021, max 0.044 (from the earlier guess taking off at 0.4 s: 0.023 and
    0.072; at 20 intervals 0.010 and 0.049; before `static_start`, at 15, 0.007 and 0.05). The
    error is the collocation error of the stiff contact on this coarse mesh; the median bound
    was 0.02 before `static_start`. The explicit model only re-simulates, so it needs no held
    start of its own (`start: null`)."""
    _, sol, _ = jump
    explicit = build_problem(load_problem_spec(PROBLEM, {"mesh.intervals": INTERVALS, "mesh.refine_from": [],
                                                         "dynamics.mode": "explicit", "start": None,
                                                         "dynamics.muscles.tendon": "explicit"}))
    model = explicit.model
    assert list(model.state_names) == list(sol.state_names)
    U = np.array([sol.get(n) for n in model.control_names])

    def rhs(t, y):
        u = [np.interp(t, sol.time, row) for row in U]
        return np.array(model.dynamics(y, [], u, [])).ravel()

    iq = [i for i, n in enumerate(model.state_names) if n.startswith("/q/")]
    errors = []
    for k in range(0, len(sol.time) - 2, 2):  # Hermite-Simpson: mesh nodes are every other grid point
        x0 = np.array([sol.get(n)[k] for n in model.state_names])
        sim = solve_ivp(rhs, (sol.time[k], sol.time[k + 2]), x0, method="LSODA", rtol=1e-8, atol=1e-10)
        assert sim.success
        x1 = np.array([sol.get(n)[k + 2] for n in model.state_names])
        errors.append(np.max(np.abs(sim.y[iq, -1] - x1[iq])))
    print(f"re-simulation over one interval: median {np.median(errors):.4f}, max {np.max(errors):.4f}")
    assert np.median(errors) < 0.03, errors
    assert np.max(errors) < 0.1, errors
