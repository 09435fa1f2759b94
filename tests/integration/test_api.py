"""The Python API (ocp/api.py): key paths read and overridden as --set does, in-memory and
written solves that agree, load_run, sampling and plotting by name, failed solves that stay
failed, and bad input."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import ocp
from ocp.errors import InputError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def pendulum():
    problem = ocp.load_problem("pendulum/swing_up", {"mesh.intervals": 20})
    return problem, problem.solve()


def test_key_paths_read_the_file_and_overrides_as_set_does(pendulum):
    problem, _ = pendulum
    assert problem.path == ROOT / "problems/pendulum/swing_up.yaml"
    assert problem.kind == "problem" and problem.name == "pendulum_swing_up"
    assert problem["mesh.intervals"] == 20 and problem["goals.effort.weight"] == 0.1
    with pytest.raises(KeyError, match="mesh.intervalz.*did you mean 'intervals'"):
        problem["mesh.intervalz"]
    copy = ocp.load_problem(problem.path)
    copy["mesh.intervals"] = 7
    assert "× 41 points" in problem.check() and copy.spec().mesh.intervals == 7  # 20 Hermite–Simpson intervals


def test_in_memory_and_written_solves_agree(pendulum, tmp_path):
    problem, result = pendulum
    assert result.success and result.run_dir is None and result.status == "Solve_Succeeded"
    written = problem.solve(out=tmp_path)
    assert written.run_dir.parent == tmp_path / "pendulum_swing_up"
    assert written.objective == pytest.approx(result.objective, rel=1e-9)
    loaded = ocp.load_run(written.run_dir)
    assert loaded.success and set(loaded.names()) == set(result.names())  # variables and outputs.sto
    t = np.linspace(0.0, result.summary["final_time"], 7)
    for name in ("/q/theta", "/control/theta", "tip/position[1]"):
        assert np.allclose(loaded.sample(name, t), result.sample(name, t), atol=1e-6)
    summary = json.loads((written.run_dir / "summary.json").read_text())
    assert loaded.summary == summary


def test_sample_interpolates_the_grid_and_checks_times(pendulum):
    _, result = pendulum
    t, v = result.columns()["/q/theta"]
    mid = 0.5 * (t[3] + t[4])
    assert result.sample("/q/theta", [t[3], mid])[1] == pytest.approx(0.5 * (v[3] + v[4]))
    assert result.sample("/q/theta", [0.0])[0] == pytest.approx(0.0, abs=1e-9)  # the file's initial angle
    with pytest.raises(ValueError, match="times must lie in"):
        result.sample("/q/theta", [t[-1] + 0.1])
    with pytest.raises(KeyError, match="did you mean '/q/theta'"):
        result.sample("/q/thetaa", [0.1])


def test_plot_draws_one_line_per_name(pendulum, tmp_path):
    _, result = pendulum
    fig = result.plot(["/q/theta", "/qdot/theta"], path=tmp_path / "p.png")
    assert len(fig.axes[0].lines) == 2 and (tmp_path / "p.png").stat().st_size > 1000
    with pytest.raises(KeyError):
        result.plot(["nothing"])


def test_warm_start_from_a_result(pendulum):
    problem, result = pendulum
    again = problem.solve(guess=result)
    assert again.success and again.summary["iterations"] <= 2


def test_a_failed_solve_stays_failed(tmp_path):
    problem = ocp.load_problem("pendulum/swing_up", {"mesh.intervals": 20, "solver.max_iterations": 2})
    result = problem.solve()
    assert not result.success and result.status == "Maximum_Iterations_Exceeded"
    with pytest.raises(RuntimeError, match="failed_ok=True"):
        result.sample("/q/theta", [0.1])
    assert np.isfinite(result.sample("/q/theta", [0.1], failed_ok=True)).all()
    with pytest.raises(InputError, match="allow_failed_guess"):
        problem.solve(guess=result)
    written = problem.solve(out=tmp_path)
    loaded = ocp.load_run(written.run_dir)
    assert not loaded.success and loaded.solution.sealed
    with pytest.raises(RuntimeError):
        loaded.sample("/q/theta", [0.1])


def test_static_and_study_files_write_their_run_directories(tmp_path):
    static = ocp.load_problem("stress/walk_static", {"motion.time": [0.6, 0.7]})
    assert static.kind == "static"
    result = static.solve(out=tmp_path)
    assert result.success and result.kind == "static" and (result.run_dir / "activations.sto").is_file()
    a = result.sample("/forceset/soleus_r/activation", [0.6, 0.65, 0.7])
    assert ((a >= 0.01 - 1e-9) & (a <= 1.0 + 1e-9)).all()
    with pytest.raises(InputError, match="kind: problem"):
        static.spec()
    study = ocp.load_problem("studies/pendulum_mass", {"parameters": {"goals.effort.weight": [0.1, 0.2]}})
    result = study.solve(out=tmp_path)
    assert result.kind == "study" and result.success and [r["goals.effort.weight"] for r in result.table] == [0.1, 0.2]
    assert result.table[1]["warm_start"] == 0  # the second point from the first


def test_bad_input_names_the_file_and_key(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        ocp.load_problem(tmp_path / "nothing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: riddle\nname: x\n")
    with pytest.raises(InputError, match="kind.*expected one of"):
        ocp.load_problem(bad).solve()
    with pytest.raises(InputError, match="not a sinew run directory"):
        ocp.load_run(tmp_path)
