"""Parameter studies (ocp/study): exact sensitivities against re-solves, warm-started sweeps,
rebuilt keys, multi-starts, resume, Dask workers (one killed mid-study) and bad input."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.cli import main
from ocp.problem.phases import load_spec
from ocp.run import Run
from ocp.study.sensitivity import Sensitivities, barrier_weights
from ocp.study.spec import load_study_spec

ROOT = Path(__file__).resolve().parents[2]
PENDULUM = ROOT / "problems/pendulum/swing_up.yaml"
STUDY = ROOT / "problems/studies/pendulum_mass.yaml"


def _pendulum_run(tolerance=1e-10, intervals=20):
    ov = {"mesh.intervals": intervals, "solver.tolerance": tolerance, "solver.print_level": 0,
          "parameters.m": {"target": "model.bodies.rod.mass", "value": 1.0, "relative": True},
          "parameters.w": {"target": "goals.effort.weight", "value": 0.1},
          "parameters.tau": {"target": "actuator/theta/optimal_force", "value": 10.0}}
    return Run.build(load_spec(PENDULUM, ov), print_level=0)


def test_sensitivities_equal_central_differences_of_tight_resolves():
    """Envelope and KKT sensitivities of four expressions with respect to three parameters (a
    relative mass, a goal weight, an actuator strength) against central differences of
    re-solves at tolerance 1e-10, to 1e-4 relative."""
    run = _pendulum_run()
    names = ["objective", "final_time", "goals.effort", "goals.time"]
    sens = Sensitivities(run, names)
    sol = run.solve()
    assert sol.success
    p = run.parameter_vector()
    exact = sens.at(sol, p, [0, 1, 2])
    assert exact.error is None and exact.n_active_bounds > 0  # the torque saturates: bounds fix variables
    for j, name in enumerate(run.nlp.p_names):
        h = 1e-4 * max(1.0, abs(p[j]))
        ends = []
        for sign in (1, -1):
            values = dict(zip(run.nlp.p_names, p))
            values[name] += sign * h
            re_solve = run.solve(warm=sol, parameters=values)
            assert re_solve.success
            ends.append(np.array(sens._values(re_solve.w, run.parameter_vector(values))).ravel())
        fd = (ends[0] - ends[1]) / (2 * h)
        for k, expr in enumerate(names):
            d = exact.derivatives[expr][j]
            assert abs(d - fd[k]) <= 1e-4 * max(abs(fd[k]), 1e-3), (expr, name, d, fd[k])
    # the objective's derivative by the envelope theorem equals the chain rule through dw/dp
    assert np.allclose(exact.derivatives["objective"],
                       exact.derivatives["goals.effort"] + exact.derivatives["goals.time"], rtol=1e-6)


def test_barrier_weights_follow_the_multiplier_sign():
    """|λ|/s with s measured from the bound λ's sign points to; equalities infinite."""
    value = np.array([0.0 + 1e-9, 0.5, 1.0 - 1e-11, 2.0, 0.25])
    lower, upper = np.array([0.0, 0.0, 0.0, 2.0, 0.0]), np.array([1.0, 1.0, 1.0, 2.0, 1.0])
    lam = np.array([-0.3, 1e-11, 0.7, 0.0, 0.0])
    sig = barrier_weights(value, lower, upper, lam)
    assert sig[0] == pytest.approx(0.3 / 1e-9) and sig[1] == pytest.approx(1e-11 / 0.5)
    assert sig[2] == pytest.approx(0.7 / 1e-11, rel=1e-4) and sig[3] == np.inf and sig[4] == 0.0


def test_relative_parameter_is_a_factor_of_the_nominal():
    """mass factor 1.3 (relative) and mass 1.3 kg (the rod's nominal is 1 kg) are the same problem."""
    common = {"mesh.intervals": 15, "solver.print_level": 0}
    rel = Run.build(load_spec(PENDULUM, {**common, "parameters.m": {"target": "body/rod/mass", "value": 1.3,
                                                                    "relative": True}}), print_level=0).solve()
    ab = Run.build(load_spec(PENDULUM, {**common, "parameters.m": {"target": "body/rod/mass", "value": 1.3}}),
                   print_level=0).solve()
    assert rel.success and ab.success
    assert rel.objective == pytest.approx(ab.objective, rel=1e-9)
    nominal = Run.build(load_spec(PENDULUM, common), print_level=0).solve()
    assert abs(rel.objective - nominal.objective) > 1e-3


def _study(tmp_path, **changes) -> Path:
    data = yaml.safe_load(STUDY.read_text())
    data["problem"] = str(PENDULUM)
    data.update(changes)
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _table(run_dir: Path) -> list[dict]:
    with open(run_dir / "study.csv") as f:
        return list(csv.DictReader(f))


def _run_dir(out: Path) -> Path:
    (run_dir,) = [p for p in (out / "pendulum_mass").iterdir() if p.is_dir()]
    return run_dir


def test_sweep_warm_starts_along_the_chain_and_writes_the_table(tmp_path, capsys):
    study = _study(tmp_path)
    assert main(["sweep", str(study), "--out", str(tmp_path / "res"), "--workers", "0"]) == 0
    run_dir = _run_dir(tmp_path / "res")
    rows = _table(run_dir)
    assert [int(r["point"]) for r in rows] == list(range(9))
    assert rows[0]["warm_start"] == "cold" and [r["warm_start"] for r in rows[1:]] == [str(k) for k in range(8)]
    assert all(r["status"] == "success" for r in rows)
    cols = rows[0].keys()
    for c in ("scale(model.bodies.rod.mass)", "goals.effort.weight", "iterations", "wall_time_s", "objective",
              "final_time", "d(objective)/d(scale(model.bodies.rod.mass))", "d(final_time)/d(goals.effort.weight)"):
        assert c in cols
    # the snake order: each point differs from the previous one in one parameter
    for a, b in zip(rows, rows[1:]):
        assert sum(a[c] != b[c] for c in ("scale(model.bodies.rod.mass)", "goals.effort.weight")) == 1
    # warm starts pay: the same points solved cold take more iterations
    spec = load_study_spec(study)
    run = Run.build(load_spec(PENDULUM, spec.problem_overrides(spec.points[0])), print_level=0)
    cold = sum(run.solve(parameters=spec.parameter_values(p)).iterations for p in spec.points[1:])
    warm = sum(int(r["iterations"]) for r in rows[1:])
    assert warm < cold, (warm, cold)
    # the sub-runs are sinew solve run directories; the figures exist
    assert (run_dir / "points/0004/solution.npz").is_file() and (run_dir / "points/0004/ipopt.log").stat().st_size
    assert (run_dir / "figures/objective.png").is_file()
    info = json.loads((run_dir / "study.json").read_text())
    assert info["converged"] == 9 and info["total_iterations"] == sum(int(r["iterations"]) for r in rows)


def test_rebuilt_keys_warm_start_on_the_same_layout_and_interpolate_on_another(tmp_path):
    """A bound change keeps the NLP layout (primal-dual warm start); a mesh change does not (the
    neighbour's trajectory interpolated, a cold start)."""
    study = _study(tmp_path, parameters={"mesh.intervals": [20, 25], "variables./q/theta.final": [3.14159, 3.3]},
                   sensitivities=["objective"])
    assert main(["sweep", str(study), "--out", str(tmp_path / "res"), "--workers", "0", "--quiet"]) == 0
    rows = _table(_run_dir(tmp_path / "res"))
    by = {(r["mesh.intervals"], r["variables./q/theta.final"]): r for r in rows}
    assert by[("20", "3.14159")]["warm_start"] == "cold"
    assert by[("20", "3.3")]["warm_start"] == "0"                       # same layout: warm
    assert by[("25", "3.3")]["warm_start"] == "interpolated from 1"     # new mesh: interpolated
    assert by[("25", "3.14159")]["warm_start"] == "2"
    assert all(r["status"] == "success" for r in rows)
    assert "d(objective)/d(mesh.intervals)" not in rows[0]  # rebuilt keys have no sensitivities


def test_multistart_reports_the_best_start_and_the_spread(tmp_path):
    study = _study(tmp_path, parameters=None, sensitivities=["objective", "final_time"], starts={
        "slow": {"final_time": 3.0}, "fast": {"final_time": 0.8}, "swing back": {"final_time": 2.0}})
    data = yaml.safe_load(study.read_text())
    del data["parameters"], data["combine"], data["chains"]
    study.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["sweep", str(study), "--out", str(tmp_path / "res"), "--workers", "0", "--quiet"]) == 0
    run_dir = _run_dir(tmp_path / "res")
    rows = _table(run_dir)
    assert [r["start"] for r in rows] == ["slow", "fast", "swing back"] and all(r["warm_start"] == "cold" for r in rows)
    info = json.loads((run_dir / "study.json").read_text())
    best = min(rows, key=lambda r: float(r["objective"]))
    assert info["best"]["start"] == best["start"]
    assert info["spread"]["objective"]["min"] == pytest.approx(float(best["objective"]))


def test_resume_solves_only_the_missing_points(tmp_path):
    import shutil

    study = _study(tmp_path)
    assert main(["sweep", str(study), "--out", str(tmp_path / "res"), "--workers", "0", "--quiet"]) == 0
    run_dir = _run_dir(tmp_path / "res")
    before = {p.name: (p / "summary.json").stat().st_mtime_ns for p in (run_dir / "points").iterdir()}
    shutil.rmtree(run_dir / "points/0005")
    (run_dir / "study.csv").unlink()
    assert main(["sweep", str(study), "--resume", str(run_dir), "--workers", "0", "--quiet"]) == 0
    after = {p.name: (p / "summary.json").stat().st_mtime_ns for p in (run_dir / "points").iterdir()}
    assert sorted(after) == sorted(before)
    assert [k for k in after if after[k] != before[k]] == ["0005"]
    rows = _table(run_dir)
    assert len(rows) == 9 and rows[5]["warm_start"] == "4"  # from the stored neighbour
    # another study's run directory is refused
    other = _study(tmp_path, chains=3)
    assert main(["sweep", str(other), "--resume", str(run_dir), "--workers", "0"]) == 2


@pytest.mark.parametrize("changes, message", [
    ({"parameters": {"model.bodies.rodd.mass": [1.0]}}, "unknown parameter target"),
    ({"parameters": {"model.bodies.rod.mass": {"scale": [1, 2]}}}, "expected [lo, hi, n]"),
    ({"sensitivities": ["com_apex_heigth@final"]}, "unknown output"),
    ({"sensitivities": ["goals.nope"]}, "no cost goal 'nope'"),
    ({"chains": 20}, "chains"),
    ({"combine": "zip", "parameters": {"model.bodies.rod.mass": [1.0, 2.0], "goals.effort.weight": [0.1]}},
     "equally many values"),
])
def test_bad_study_input_is_exit_2_naming_the_key(tmp_path, capsys, changes, message):
    study = _study(tmp_path, **changes)
    assert main(["sweep", str(study), "--out", str(tmp_path / "res"), "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert message in err and str(study) in err and "Traceback" not in err
    assert not (tmp_path / "res").exists()  # nothing written before the input is valid


def test_solve_refuses_a_study_file(tmp_path, capsys):
    assert main(["solve", str(STUDY), "--out", str(tmp_path)]) == 2
    assert "sinew sweep" in capsys.readouterr().err


def _children(pid: int) -> list:
    import psutil

    return psutil.Process(pid).children(recursive=True)


def test_dask_workers_survive_killed_workers(tmp_path):
    """Two chains on two Dask workers; both worker processes are killed mid-study. The chains are
    retried on the restarted workers, skipping the points already written: those are not solved
    again, every point converges, and no partial folder is left."""
    study = _study(tmp_path, chains=2, set={"mesh.intervals": 150})
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "ocp", "sweep", str(study), "--out", str(tmp_path / "res"),
                             "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        deadline = time.time() + 120
        written = None
        while time.time() < deadline and written is None:
            time.sleep(0.1)
            points = [p for p in (tmp_path / "res").glob("pendulum_mass/*/points/[0-9]*/summary.json")]
            workers = [c for c in _children(proc.pid) if "spawn_main" in " ".join(c.cmdline())]
            if 1 <= len(points) <= 6 and len(workers) >= 2:
                for victim in workers:
                    victim.send_signal(signal.SIGKILL)
                written = {p.parent.name: p.stat().st_mtime_ns for p in points}  # complete: renamed into place
        out, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert written is not None, "the workers were not found running mid-study"
    assert proc.returncode == 0, err[-3000:]
    run_dir = _run_dir(tmp_path / "res")
    names = sorted(p.name for p in (run_dir / "points").iterdir())
    assert names == [f"{k:04d}" for k in range(9)]  # no duplicate and no .tmp- folder
    for name, mtime in written.items():  # finished before the kill: not solved again
        assert (run_dir / "points" / name / "summary.json").stat().st_mtime_ns == mtime
    assert all(r["status"] == "success" for r in _table(run_dir))


@pytest.mark.slow
def test_squat_jump_height_sensitivity_to_vasti_strength_equals_central_differences():
    """d(apex height)/d(vasti F0 factor) of the 15-interval squat jump (one start), exact at a
    1e-10 optimum, against central differences of 1e-10 re-solves (h = 1e-4), to 1e-4 relative;
    the objective's envelope derivative too."""
    jump = ROOT / "problems/jump/squat_jump_2d.yaml"
    ov = {"mesh.intervals": 15, "guess.starts": {}, "solver.print_level": 0,
          "parameters.vasti": {"target": "model.muscles.vasti_*.max_isometric_force", "value": 1.0, "relative": True}}
    sol = Run.build(load_spec(jump, ov), print_level=0).solve()
    assert sol.success
    tight = Run.build(load_spec(jump, {**ov, "solver.tolerance": 1e-10, "solver.constraint_tolerance": 1e-10,
                                       "solver.max_iterations": 3000}), print_level=0)
    base = tight.solve(warm=sol)
    assert base.success
    names = ["com_apex_height@final", "objective"]
    sens = Sensitivities(tight, names)
    exact = sens.at(base, tight.parameter_vector(), [0])
    assert exact.error is None
    h, ends = 1e-4, []
    for sign in (1, -1):
        values = {"vasti": 1.0 + sign * h}
        re_solve = tight.solve(warm=base, parameters=values)
        assert re_solve.success
        ends.append(np.array(sens._values(re_solve.w, tight.parameter_vector(values))).ravel())
    fd = (ends[0] - ends[1]) / (2 * h)
    assert fd[0] > 0.01  # stronger vasti, higher jump
    for k, name in enumerate(names):
        assert exact.derivatives[name][0] == pytest.approx(fd[k], rel=1e-4), name


def test_brace_alternatives_bind_one_parameter_to_several_muscle_groups():
    from ocp.dynamics.assembly import alternatives
    from ocp.problem.problem import build_problem

    assert alternatives("muscle/{soleus,gastroc}_*/x") == ["muscle/soleus_*/x", "muscle/gastroc_*/x"]
    assert alternatives("a{1,2}b{3,4}") == ["a1b3", "a1b4", "a2b3", "a2b4"]
    spec = load_spec(ROOT / "problems/jump/squat_jump_2d.yaml", {"parameters.achilles": {
        "target": "model.muscles.{soleus,gastroc}_*.tendon_strain_at_one_norm_force", "value": 1.0,
        "relative": True}})
    model = build_problem(spec).model
    assert sorted(t for t in model.bindings) == sorted(
        f"muscle/{m}_{s}/tendon_strain_at_one_norm_force" for m in ("soleus", "gastroc") for s in "lr")


def test_snake_and_outward_orders(tmp_path):
    """Snake: consecutive grid points differ by one step of one parameter; outward: from the
    centre by distance, so the middle value comes first."""
    grid = load_study_spec(_study(tmp_path))
    idx = [p.grid for p in grid.points]
    assert sorted(idx) == [(i, j) for i in range(3) for j in range(3)]
    assert all(sum(abs(a - b) for a, b in zip(u, v)) == 1 for u, v in zip(idx, idx[1:]))
    line = load_study_spec(_study(tmp_path, parameters={"goals.effort.weight": [0.05, 0.1, 0.2, 0.4, 0.8]},
                                  order="outward"))
    assert [p.values[0] for p in line.points] == [0.2, 0.1, 0.4, 0.05, 0.8]
    two = load_study_spec(_study(tmp_path, parameters={"goals.effort.weight": [0.05, 0.1, 0.2, 0.4, 0.8]},
                                 chains=2))
    assert two.chains == ((0, 1), (2, 3, 4)) or two.chains == ((0, 1, 2), (3, 4))


def test_predictor_reaches_the_same_optima(tmp_path):
    """predictor: true (warm starts moved along the neighbour's sensitivities first) converges to
    the same points as plain warm starts on the pendulum."""
    study = _study(tmp_path)
    assert main(["sweep", str(study), "--out", str(tmp_path / "a"), "--workers", "0", "--quiet"]) == 0
    assert main(["sweep", str(study), "--out", str(tmp_path / "b"), "--workers", "0", "--quiet",
                 "--set", "predictor=true"]) == 0
    plain, predicted = (_table(_run_dir(tmp_path / d)) for d in "ab")
    for a, b in zip(plain, predicted):
        assert float(b["objective"]) == pytest.approx(float(a["objective"]), rel=1e-6)


def test_a_failed_point_is_written_and_the_chain_goes_on(tmp_path, capsys):
    """The middle point stops after 2 iterations (failed, exit 1); the last one starts from the
    nearest converged point, the first, and converges."""
    study = _study(tmp_path, parameters={"model.bodies.rod.mass": [1.0, 1.5, 1.0],
                                         "solver.max_iterations": [300, 2, 300]}, combine="zip",
                   sensitivities=["objective"])
    assert main(["sweep", str(study), "--out", str(tmp_path / "res"), "--workers", "0", "--quiet"]) == 1
    rows = _table(_run_dir(tmp_path / "res"))
    assert [r["status"] for r in rows] == ["success", "failed", "success"]
    assert rows[2]["warm_start"] == "0" and rows[1]["objective"]
    assert "2 of 3 points converged, 1 failed" in capsys.readouterr().out


def test_figures_of_a_study_with_list_valued_parameters(tmp_path):
    """A zip study that sweeps bounds (list values, as problems/studies/jump_squat_depth.yaml
    does) draws its figures against the numeric parameters; the bounds are no group key (they
    were, unhashable, and the figures crashed after every point had converged, 2026-12-22)."""
    from ocp.study.results import write_figures
    from ocp.study.spec import load_study_spec

    study = load_study_spec(Path(__file__).resolve().parents[2] / "problems/studies/jump_squat_depth.yaml")
    table = []
    for k, (h, b) in enumerate([(0.8727, 0.8901), (1.0472, 1.0647), (1.2217, 1.2392), (1.3963, 1.4137)]):
        row = {"point": k, "status": "success", "iterations": 10, "wall_time_s": 1.0, "jump_height_m": 0.3 + 0.01 * k}
        for axis in study.axes:
            row[axis.column] = ([-0.5, b] if "hip" in axis.column else [-b, 0.0]) if axis.column.endswith(".bounds") \
                else (h if "hip" in axis.column else -h)
        table.append(row)
    written = write_figures(study, table, tmp_path)
    assert written and all(p.is_file() for p in written)
