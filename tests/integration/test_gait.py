"""The 2D gait tracking problem (problems/gait/track_2d.yaml) on a coarse mesh from the
problem's own guess: it converges, tracks the reference coordinates and ground reactions, and
the gait metrics are sensible. The full-size problem is a slow test (test_slow.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ocp.analysis.metrics import body_weight, output_along
from ocp.io.sto import read_sto
from ocp.problem.spec import load_problem_spec
from ocp.run import Run, summary

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "models/opensim/data"


@pytest.fixture(scope="module")
def tracking():
    spec = load_problem_spec(ROOT / "problems/gait/track_2d.yaml", {"mesh.intervals": 10})
    run = Run.build(spec, print_level=0)
    sol = run.solve()
    return run, sol, summary(run, sol, 0.0)


def test_coarse_tracking_follows_the_reference(tracking):
    """RMS against referenceCoordinates.sto: joint angles below 12 deg, pelvis translations below
    0.1 m. Measured at 10 intervals (50 iterations, objective 0.826): joint angles 2.4–7.9 deg,
    pelvis_tx 66 mm, pelvis_ty 14 mm."""
    _, sol, _ = tracking
    assert sol.success, sol.status
    time, cols, _ = read_sto(DATA / "referenceCoordinates.sto")
    rms = {}
    for column, values in cols.items():
        name = "/q/" + column.split("/")[3]
        rms[name] = float(np.sqrt(np.mean((sol.get(name) - np.interp(sol.time, time, values)) ** 2)))
    for name, value in rms.items():
        limit = 0.1 if name in ("/q/pelvis_tx", "/q/pelvis_ty") else np.radians(12)
        assert value < limit, (name, value)


def test_coarse_tracking_ground_reactions_and_metrics(tracking):
    """The vertical GRF of the right foot follows referenceGRF.sto (RMS below 0.05 body weights;
    measured 0.011) and the gait metrics are those of walking (measured: 0.88 m/s, the
    reference walks at 1.33 m/s; stance 0.55 of the stride; peak vertical GRF 1.75 BW)."""
    run, sol, info = tracking
    sk = run.problem.model.skeleton
    time, cols, _ = read_sto(DATA / "referenceGRF.sto")
    right = sum(output_along(run, sol, f"contact/{s}/force")[1] for s in ("contactHeel_r", "contactFront_r"))
    ref = np.interp(sol.time, time, cols["ground_force_r_vy"])
    rms_bw = float(np.sqrt(np.mean((right - ref) ** 2)) / body_weight(sk))
    assert rms_bw < 0.05
    m = info["metrics"]
    assert 0.6 < m["average_speed_mps"] < 1.6
    assert 0.5 < m["stance_fraction"] < 0.75
    assert 0.9 < m["peak_vertical_grf_bw"] < 2.0


def test_stride_figures_mirror_the_half_cycle(tracking, tmp_path):
    """The stride figures are written for the tracked gait, and the mirrored stride is the half
    cycle followed by the other leg's half cycle: at 50 % of the stride the right foot carries
    what the left carried at 0 % (the periodicity constraint makes them meet)."""
    from ocp.analysis.gait_figures import _foot_grf, mirror, write_stride_figures
    from ocp.analysis.metrics import body_contact_forces

    run, sol, _ = tracking
    paths = write_stride_figures(run, sol, tmp_path)
    assert sorted(p.name for p in paths) == ["stride_grf.png", "stride_joint_angles.png", "stride_joint_reactions.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
    feet = body_contact_forces(run, sol)
    fr, fl = _foot_grf(feet, "r")[1], _foot_grf(feet, "l")[1]
    pct, y = mirror(sol.time, fr, fl)
    n = len(sol.time)
    assert pct[0] == 0.0 and pct[-1] == pytest.approx(100.0) and pct[n - 1] == pytest.approx(50.0)
    assert len(y) == 2 * n - 1 and y[n] == fl[1]
    # periodicity: the right hip at the end of the half cycle is the left hip at its start
    _, hip = mirror(sol.time, sol.get("/q/hip_flexion_r"), sol.get("/q/hip_flexion_l"))
    assert hip[n - 1] == pytest.approx(sol.get("/q/hip_flexion_l")[0], abs=1e-3)


def test_predictive_problem_names_its_references():
    """predict_2d.yaml tracks nothing but names the tables its stride figures plot against;
    track_2d.yaml's come from its tracking goals."""
    from ocp.analysis.gait_figures import references

    pred = references(load_problem_spec(ROOT / "problems/gait/predict_2d.yaml"))
    track = references(load_problem_spec(ROOT / "problems/gait/track_2d.yaml"))
    for refs in (pred, track):
        assert refs["coordinates"].resolve() == (DATA / "referenceCoordinates.sto").resolve()
        assert refs["grf"].resolve() == (DATA / "referenceGRF.sto").resolve()
