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
    for translations is 0.08 m (it was 0.06 m with the GRF weight 1, measured 42 mm). The table
    has coordinates only: the guess's speeds are their time derivatives (with zero speeds the
    solve ended in another local optimum, objective 0.8439 and pelvis_tx RMS 99.8 mm, instead of
    0.8141 and 64.6 mm, measured 2026-12-22)."""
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
    """The shipped jumps as `sinew solve` runs them, from their automatic guesses, on 30
    intervals, elastic tendons, from a held start (start: held): each from its own guess and its
    guess.starts, keeping the lowest objective. Measured on 2026-12-22 (2-core EPYC): squat jump
    0.3386, 0.3311 and 0.3311 m, so 0.3386 m, take-off 2.265 m/s at 0.545 s, peak vGRF 3.25 BW;
    countermovement jump (mesh denser over the push-off, final time free up to 2.5 s) 0.3996 and
    0.3997 m, so 0.3996 m (the lower objective), 2.653 m/s at 1.571 s (inside its bound), 2.65
    BW. The headline numbers are pinned: heights within 5 mm (the squat jump's nearest other
    optimum at this tolerance is 7.5 mm below; a 1e-12 relative change of the squat angles moved
    it by 1.2 mm, bench/jump_reproducibility.py), take-off speeds within 0.05 m/s, peak vGRF
    within 0.1 BW; the countermovement jump's final time stays inside its bound."""
    from ocp.run import solve_continued, summary

    spec = load_problem_spec(ROOT / "problems/jump" / f"{problem}.yaml")
    run, sol, report = solve_continued(spec, print_level=0)
    assert sol.success, sol.status
    assert run.nlp.n_intervals == 30
    m = summary(run, sol, 0.0)["metrics"]
    print(f"\n{problem}: " + ", ".join(f"{k} {v:.4g}" for k, v in m.items() if isinstance(v, float)))
    print(f"{problem} starts: " + ", ".join(f"{st['objective']:.6g} ({st['status']})" for st in report.get("starts", [])))
    documented = {"squat_jump_2d": (0.3386, 2.265, 3.254), "countermovement_jump_2d": (0.3996, 2.653, 2.648)}
    height, speed, grf = documented[problem]
    assert m["jump_height_m"] == pytest.approx(height, abs=0.005)
    assert m["takeoff_vertical_velocity_mps"] == pytest.approx(speed, abs=0.05)
    assert m["peak_vertical_grf_bw"] == pytest.approx(grf, abs=0.1)
    assert sol.time[-1] < spec.final_time[1] - 0.05  # free final time, its bound not active (DECISIONS.md)
    starts = report.get("starts", [])
    assert len(starts) == 1 + len(spec.guess["starts"]) and all(st["status"] == "success" for st in starts)
    (best,) = [st for st in starts if st["chosen"]]
    assert best["objective"] == min(st["objective"] for st in starts) == sol.objective
    for stage in report.get("continuation", []):  # mesh continuation: the finer mesh refines the coarse optimum
        assert stage["status"] == "success"
        assert abs(m["jump_height_m"] - stage["metrics"]["jump_height_m"]) < 0.01
    if problem == "squat_jump_2d":  # mesh refinement (issue): 45 intervals from this optimum keep the height
        from dataclasses import replace

        from ocp.run import REFINE_MU_INIT

        fine_spec = replace(spec, mesh=replace(spec.mesh, intervals=45))
        fine = Run.build(fine_spec, print_level=0)
        fine_sol = fine.solve(guess=sol, mu_init=REFINE_MU_INIT)
        assert fine_sol.success, fine_sol.status
        fine_height = summary(fine, fine_sol, 0.0)["metrics"]["jump_height_m"]
        assert abs(fine_height - m["jump_height_m"]) < 0.01, (m["jump_height_m"], fine_height)  # measured 0.302, 0.300


def test_two_phase_squat_jump_reaches_the_ballistic_apex():
    """problems/jump/squat_jump_flight_2d.yaml, push-off 15 and flight 5 intervals: the flight
    phase (no contact model) ends at the apex, and the CoM height there equals the ballistic apex
    predicted at take-off by the push-off phase (Hermite–Simpson integrates the ballistic CoM
    exactly; 1 mm allows for the solver tolerance), and it is a real jump, more than 0.10 m above
    standing. Measured with one BLAS thread and the static start: 316 iterations, 348 s; apex
    1.0686 m predicted, 1.0687 m reached; jump height 0.115 m; take-off at 0.722 s, 0.91 m/s.
    (Before the static start: 262 iterations, 0.147 m. With two BLAS threads the same solve
    reached another local optimum, 0.203 m, and the height bound was 0.15 m; docs/jump.md.)
    From a held start (start: held) this test failed on 2026-12-22: the flight climbed to a CoM
    of 2.05 m against a predicted apex of 1.089 m, a discretisation exploit between grid points
    (docs/jump.md, "Two phases"); the file keeps the static start."""
    from ocp.analysis.metrics import output_along
    from ocp.problem.phases import load_spec

    spec = load_spec(ROOT / "problems/jump/squat_jump_flight_2d.yaml",
                     {"phases.push_off.mesh.intervals": 15, "phases.flight.mesh.intervals": 5})
    run = Run.build(spec, print_level=0)
    sol = run.solve()
    assert sol.success, sol.status
    push, flight = sol.phases
    (run_push, run_flight) = run.phases
    predicted = output_along(run_push, push, "com_apex_height")[0, -1]
    reached = output_along(run_flight, flight, "com_position")[1, -1]
    assert reached == pytest.approx(predicted, abs=1e-3)
    assert predicted - 0.953 > 0.10  # m above standing (docs/jump.md)
    assert abs(output_along(run_flight, flight, "com_velocity")[1, -1]) <= 0.01 + 1e-6
    for n in push.state_names:  # continuity at take-off
        assert flight.get(n)[0] == pytest.approx(push.get(n)[-1], abs=1e-6), n
    assert flight.time[0] == pytest.approx(push.time[-1])


def test_full_size_gait_tracking_then_prediction():
    """The full-size problems as shipped (50 intervals): track_2d.yaml from its own guess, then
    predict_2d.yaml from that tracking solution. Both converge; the prediction walks at the
    prescribed 1.2 m/s (pelvis), with a walking stride and loading: stance 50–70 % of the
    stride, one foot's vertical GRF peak 1–3 BW, hip and knee joint reaction peaks 1.5–5 BW
    (docs/gait.md)."""
    from ocp.run import summary

    track = Run.build(load_problem_spec(ROOT / "problems/gait/track_2d.yaml"), print_level=0)
    tracked = track.solve()
    print(f"\ntrack_2d: objective {tracked.objective:.6g}, {tracked.status}, {tracked.iterations} iterations")
    assert tracked.success, tracked.status
    run = Run.build(load_problem_spec(ROOT / "problems/gait/predict_2d.yaml"), print_level=0)
    sol = run.solve(guess=tracked)
    assert sol.success, sol.status
    m = summary(run, sol, 0.0)["metrics"]
    print(f"predict_2d: objective {sol.objective:.6g}, {sol.iterations} iterations, " + ", ".join(f"{k} {v:.4g}" for k, v in m.items()
                                                                    if isinstance(v, float)))
    x = sol.get("/q/pelvis_tx")
    assert (x[-1] - x[0]) / (sol.time[-1] - sol.time[0]) == pytest.approx(1.2, abs=1e-3)
    assert 0.4 - 1e-6 <= sol.time[-1] <= 0.6 + 1e-6
    assert 0.9 < m["stride_length_m"] < 1.5
    assert 0.5 < m["stance_fraction"] < 0.7
    assert 1.0 < m["peak_vertical_grf_bw"] < 3.0
    assert 1.5 < m["peak_hip_joint_reaction_bw"] < 5.0 and 1.5 < m["peak_knee_joint_reaction_bw"] < 5.0

