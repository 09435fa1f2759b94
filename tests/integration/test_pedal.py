"""Pedalling (problems/pedal/steady_90rpm.yaml, docs/pedal.md): the closed-chain rider solved for
one periodic revolution against a crank damper. Default test: 40 intervals (the shipped file's
first mesh). Slow test: the shipped file (80 intervals from the 40-interval optimum) with its
documented numbers, and the unstabilised closure's drift."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ocp.errors import InputError
from ocp.problem.spec import load_problem_spec
from ocp.run import Run, solve_continued, summary

ROOT = Path(__file__).resolve().parents[2]
PROBLEM = ROOT / "problems/pedal/steady_90rpm.yaml"
COARSE = {"mesh.intervals": 40, "mesh.refine_from": [], "solver.print_level": 0}


def _solve(overrides):
    spec = load_problem_spec(PROBLEM, overrides)
    run = Run.build(spec, print_level=0)
    sol = run.solve()
    return run, sol, summary(run, sol, 0.0)


@pytest.fixture(scope="module")
def coarse():
    return _solve(COARSE)


def test_a_periodic_revolution_at_90_rpm_with_closed_loops_and_balanced_energy(coarse):
    """Measured 2026-12-22 (2-core EPYC), 40 intervals: 75 iterations, objective 0.0841, 272.3 W
    (the crank speed varies, 7.6-12.4 rad/s, so the damper's mean c<w^2> exceeds the 265 W of a
    steady 90 rpm), loop gap 2.6e-5 m, energy balance 3.4e-4."""
    run, sol, info = coarse
    assert sol.success, sol.status
    m = info["metrics"]
    assert m["cadence_rpm"] == pytest.approx(90.0, abs=1e-6)  # one revolution in 2/3 s, by the bounds
    assert 265.0 <= m["mean_power_w"] < 300.0
    t, w = sol.time, sol.get("/qdot/crank_angle")
    by_hand = 2.983 * float(np.sum(0.5 * np.diff(t) * (w[1:] ** 2 + w[:-1] ** 2))) / (t[-1] - t[0])
    assert m["mean_power_w"] == pytest.approx(by_hand, rel=1e-12)  # the damper's c w^2, averaged
    assert m["loop_closure_error_m"] < 1e-4  # Baumgarte-stabilised (the unstabilised drift: slow test)
    assert m["energy_balance_error"] < 1e-3  # muscle work = damper work + change in mechanical energy
    for name in ("/qdot/crank_angle", "/q/ankle_angle_r", "/muscle/soleus_r/activation"):  # periodic
        v = sol.get(name)
        assert v[-1] == pytest.approx(v[0], abs=1e-4)
    assert sol.get("/q/knee_angle_r")[-1] == pytest.approx(sol.get("/q/knee_angle_r")[0], abs=1e-3)  # by the loops
    peaks = m["peak_muscle_force_over_f0"]
    for muscle in ("vasti", "soleus", "hamstrings", "glut_max"):  # the two legs alike, half a revolution apart
        assert peaks[f"{muscle}_r"] == pytest.approx(peaks[f"{muscle}_l"], abs=0.02)
    assert 0.1 < peaks["vasti_r"] < 0.6 and max(peaks.values()) < 1.0


def test_baumgarte_rate_is_checked(tmp_path):
    with pytest.raises(InputError, match=r"loops\.right\.baumgarte: expected a number >= 0\.0 1/s, got -1\.0"):
        load_problem_spec(PROBLEM, {**COARSE, "dynamics.loops.right.baumgarte": -1.0})
    with pytest.raises(InputError, match="baumgarte: expected a finite number"):
        load_problem_spec(PROBLEM, {**COARSE, "dynamics.loops.left.baumgarte": float("inf")})


@pytest.mark.slow
def test_shipped_pedalling_problem():
    """The file as `sinew solve` runs it. Measured 2026-12-22: 40 then 80 intervals, 17 iterations
    on 80, objective 0.1022, 271.9 W, loop gap 1.7e-6 m, energy balance 4.8e-5, 39 s. The gap is
    pinned below 5e-6 m (the issue asks for 1e-6: not met, docs/pedal.md) and the objective to 3 %
    (the nearest other optimum found is 0.0841 on 40 intervals, 18 % lower, on another mesh)."""
    spec = load_problem_spec(PROBLEM, {"solver.print_level": 0})
    run, sol, report = solve_continued(spec, print_level=0)
    assert sol.success, sol.status
    m = summary(run, sol, 0.0)["metrics"]
    assert sol.objective == pytest.approx(0.1022, rel=0.03)
    assert m["loop_closure_error_m"] < 5e-6 and m["energy_balance_error"] < 1e-4
    assert 265.0 <= m["mean_power_w"] < 290.0


@pytest.mark.slow
def test_without_stabilisation_the_feet_drift_off_the_pedals():
    """The pure acceleration-level closure (baumgarte 0), 40 intervals: the gap grows over the
    revolution to millimetres (measured 2.2 mm at tolerance 1e-4), which is why the file
    stabilises it."""
    run, sol, info = _solve({**COARSE, "dynamics.loops.right.baumgarte": 0.0, "dynamics.loops.left.baumgarte": 0.0})
    assert sol.success, sol.status
    assert info["metrics"]["loop_closure_error_m"] > 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["activation", "effort"])
def test_activation_and_effort_variants(variant):
    """The issue's other objectives, ∫Σa² and ∫Σe², as shipped (extends steady_90rpm.yaml).
    Measured 2026-12-22: 24 and 20 iterations on 80 intervals, objectives 0.2820 and 0.2654,
    266.7 W, loop gap 6e-7 m, energy balance 2e-6 and 4e-5; vasti peak 0.42 and 0.39 F0 (the
    stress optimum: 0.29), soleus 0.12 (0.25)."""
    spec = load_problem_spec(ROOT / f"problems/pedal/steady_90rpm_{variant}.yaml", {"solver.print_level": 0})
    run, sol, _ = solve_continued(spec, print_level=0)
    assert sol.success, sol.status
    m = summary(run, sol, 0.0)["metrics"]
    assert sol.objective_terms["stress"] == 0.0 and sol.objective == pytest.approx(
        {"activation": 0.2820, "effort": 0.2654}[variant], rel=0.03)
    assert m["loop_closure_error_m"] < 2e-6 and m["energy_balance_error"] < 1e-4
    assert 265.0 <= m["mean_power_w"] < 290.0
