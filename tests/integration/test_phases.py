"""Multi-phase problems (ocp/problem/phases.py, ocp/phased.py) on the slider (double integrator
x'' = F/m, m = 1 kg, F = 10 u N) against closed forms and the single-phase solution."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.errors import InputError
from ocp.problem.phases import PhasedSpec, load_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
SLIDER = str(ROOT / "tests/data/models/slider/model.yaml")


def write(tmp_path, data, name="problem.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def effort_problem(phased: bool, scheme: str = "hermite_simpson") -> dict:
    """Kirk's minimum effort: 0 → 1 m in 1 s, at rest at both ends; u* = (6 − 12 t)/10, ∫u² = 0.12."""
    base = {"model": SLIDER, "dynamics": {"actuators": {"x": {"optimal_force": 10.0, "bounds": [-5, 5]}}},
            "goals": {"effort": {"type": "effort"}}, "solver": {"print_level": 0, "tolerance": 1e-10},
            "mesh": {"intervals": 10, "scheme": scheme}}
    if not phased:
        return {**base, "time": {"final": 1.0}, "mesh": {"intervals": 20, "scheme": scheme},
                "variables": {"/q/x": {"initial": 0.0, "final": 1.0}, "/qdot/x": {"initial": 0.0, "final": 0.0}}}
    return {**base, "name": "kirk2", "time": {"initial": 0.0},
            "phases": {"first": {"duration": 0.5, "variables": {"/q/x": {"initial": 0.0}, "/qdot/x": {"initial": 0.0}}},
                       "second": {"duration": 0.5, "variables": {"/q/x": {"final": 1.0}, "/qdot/x": {"final": 0.0}}}}}


@pytest.mark.parametrize("scheme", ["trapezoidal", "hermite_simpson"])
def test_two_fixed_phases_equal_the_single_phase_solution(tmp_path, scheme):
    """Two phases of 10 intervals on [0, 0.5] and [0.5, 1] have the grid of one 20-interval phase;
    the NLPs differ only in the control at the boundary, which each phase has of its own (controls
    are not linked). Hermite–Simpson is exact for this cubic x(t): both give the analytic 0.12.
    Trapezoidal: the extra control freedom lowers the discrete optimum slightly (measured 4e-4)."""
    single = Run.build(load_spec(write(tmp_path, effort_problem(False, scheme), "one.yaml")), print_level=0).solve()
    spec = load_spec(write(tmp_path, effort_problem(True, scheme)))
    assert isinstance(spec, PhasedSpec) and spec.phase_names == ("first", "second")
    run = Run.build(spec, print_level=0)
    sol = run.solve()
    assert sol.success and single.success
    assert sol.objective == pytest.approx(single.objective, rel=1e-3)
    assert sol.objective <= single.objective * (1 + 1e-9)  # a relaxation of the single-phase NLP
    assert set(sol.objective_terms) == {"first/effort", "second/effort"}
    assert sum(sol.objective_terms.values()) == pytest.approx(sol.objective, rel=1e-12)
    assert np.allclose(sol.time, single.time, atol=1e-12)  # the solution is the phases joined
    assert np.allclose(sol.get("/q/x"), single.get("/q/x"), atol=1e-3)
    assert sol.phases[1].time[0] == pytest.approx(0.5)
    if scheme == "hermite_simpson":
        assert sol.objective == pytest.approx(0.12, rel=1e-8) and single.objective == pytest.approx(0.12, rel=1e-8)


def test_free_durations_switch_exactly_at_the_phase_boundary(tmp_path):
    """Minimum time rest to rest over 1 m with |u| ≤ 1 (F ≤ 10 N): bang-bang, full push for
    √(1/10) s then full brake as long; total 2/√10 = 0.6325 s. With a phase per arc the switch is
    a free phase boundary and the collocation is exact (u constant within each phase)."""
    data = {"model": SLIDER, "name": "bang", "dynamics": {"actuators": {"x": {"optimal_force": 10.0}}},
            "goals": {"time": {"type": "final_time"}}, "mesh": {"intervals": 5, "scheme": "trapezoidal"},
            "solver": {"print_level": 0, "tolerance": 1e-10},
            "phases": {"push": {"duration": [0.05, 2.0], "variables": {"/q/x": {"initial": 0.0},
                                                                        "/qdot/x": {"initial": 0.0}}},
                       "brake": {"duration": [0.05, 2.0], "variables": {"/q/x": {"final": 1.0},
                                                                         "/qdot/x": {"final": 0.0}}}}}
    run = Run.build(load_spec(write(tmp_path, data)), print_level=0)
    sol = run.solve()
    assert sol.success
    t_switch = 1.0 / np.sqrt(10.0)
    assert sol.phases[0].time[-1] == pytest.approx(t_switch, rel=1e-6)
    assert sol.phases[1].time[-1] == pytest.approx(2 * t_switch, rel=1e-6)
    assert np.allclose(sol.phases[0].get("/control/x"), 1.0, atol=1e-6)
    assert np.allclose(sol.phases[1].get("/control/x"), -1.0, atol=1e-6)
    # continuity links: the brake phase starts where the push ended
    for n in ("/q/x", "/qdot/x"):
        assert sol.phases[1].get(n)[0] == pytest.approx(sol.phases[0].get(n)[-1], abs=1e-9)


def test_continuity_exclude_unlinks_a_state(tmp_path):
    """With /qdot/x excluded, the speed may jump at the boundary (here at t = 0.25 s) and the
    minimum effort uses the jump: it costs less than the linked problem's 0.12 and the speeds
    differ across the boundary. (At t = 0.5 s it would not: u* = λ_v = 0 there.)"""
    data = effort_problem(True)
    data["phases"]["first"]["duration"], data["phases"]["second"]["duration"] = 0.25, 0.75
    linked = Run.build(load_spec(write(tmp_path, data)), print_level=0).solve()
    free = Run.build(load_spec(write(tmp_path, {**data, "continuity": {"exclude": ["/qdot/x"]}}, "free.yaml")),
                     print_level=0).solve()
    assert linked.success and free.success
    assert linked.objective == pytest.approx(0.12, rel=1e-8)
    assert free.objective < 0.9 * linked.objective
    assert abs(free.phases[1].get("/qdot/x")[0] - free.phases[0].get("/qdot/x")[-1]) > 0.1
    assert free.phases[1].get("/q/x")[0] == pytest.approx(free.phases[0].get("/q/x")[-1], abs=1e-9)


@pytest.mark.parametrize("changes, key, message", [
    ({"phases": {"a": {"mesh": {"intervals": 5}}}}, "phases.a.duration", "missing required key"),
    ({"phases": {"a": {"duration": 1.0, "solver": {}}}}, "phases.a.solver", "unknown key 'solver'"),
    ({"phases": {"a": {"duration": -1.0}}}, "phases.a.duration", "positive duration"),
    ({"phases": {"a": {"duration": 1.0, "goals": {"g": {"type": "efort"}}}}}, "phases.a.goals.g.type",
     "did you mean 'effort'"),
    ({"phases": []}, "phases", "mapping of phase name"),
    ({"phases": {"a": {"duration": 1.0, "mesh": {"intervals": 8, "refine_from": [4]}}}}, "phases.a.mesh.refine_from",
     "not available for phased problems"),
    ({"phases": {"a": {"duration": 1.0, "guess": {"starts": {"b": {"final_time": 0.5}}}}}}, "phases.a.guess.starts",
     "not available for phased problems"),
    ({"continuity": {"exclude": ["("]}}, "continuity.exclude", "invalid regex"),
    ({"time": {"final": 1.0}}, "time.final", "unknown key 'final'"),
    ({"phases": {"a": {"duration": [0.1, 1.0]},
                 "b": {"duration": 1.0, "goals": {"t": {"type": "state_tracking", "file": "x.sto"}}}}},
     "phases.b.goals.t", "earlier phase has a free duration"),
])
def test_bad_phased_input(tmp_path, changes, key, message):
    data = {"model": SLIDER, "dynamics": {"actuators": {"x": {"optimal_force": 10.0}}},
            "phases": {"a": {"duration": 1.0}}}
    data.update(changes)
    path = write(tmp_path, data)
    with pytest.raises(InputError, match=re.escape(message)) as info:
        Run.build(load_spec(path), print_level=0)
    assert str(path) in str(info.value) and key in str(info.value)


def test_cli_check_lists_the_phases(tmp_path):
    path = write(tmp_path, effort_problem(True))
    r = subprocess.run([sys.executable, "-m", "ocp", "check", str(path), "--set", "phases.second.mesh.intervals=4"],
                       check=False, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "2 phases" in r.stdout and "(2 links)" in r.stdout
    assert "first: NLP:" in r.stdout and "× 21 points" in r.stdout and "× 9 points" in r.stdout


def test_cli_solves_a_phased_problem_and_warm_starts_from_it(tmp_path):
    """`sinew solve` writes the joined solution, one folder per phase and the phase summaries;
    `--guess RUN_DIR` warm-starts (primal and dual) and converges in a few iterations."""
    path = write(tmp_path, effort_problem(True))
    out = tmp_path / "results"
    cmd = [sys.executable, "-m", "ocp", "solve", str(path), "--out", str(out), "--quiet"]
    r = subprocess.run(cmd, check=False, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    (run,) = list((out / "kirk2").iterdir())
    for f in ("summary.json", "solution.npz", "solution.sto", "run.yaml", "phases/first/solution.sto",
              "phases/second/solution.npz", "figures/coordinates.png"):
        assert (run / f).is_file(), f
    info = json.loads((run / "summary.json").read_text())
    assert info["status"] == "success" and set(info["phases"]) == {"first", "second"}
    assert info["phases"]["second"]["initial_time"] == pytest.approx(0.5)
    assert info["objective"] == pytest.approx(0.12, rel=1e-8)
    r2 = subprocess.run([*cmd, "--guess", str(run)], check=False, capture_output=True, text=True, cwd=ROOT)
    assert r2.returncode == 0, r2.stderr
    second = [p for p in (out / "kirk2").iterdir() if p != run]
    assert json.loads((second[0] / "summary.json").read_text())["iterations"] <= 5
    bad = subprocess.run([*cmd, "--guess", str(tmp_path)], check=False, capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode == 2 and "--guess" in bad.stderr and "Traceback" not in bad.stderr


def test_failed_phased_solve_is_reported_as_a_failure(tmp_path):
    """A phased solve stopped after 2 iterations exits 1 with its run written and marked failed,
    listing the most violated constraints (it raised on the sealed phase solutions)."""
    data = effort_problem(True)
    data["solver"] = {**data["solver"], "max_iterations": 2}
    out = tmp_path / "results"
    r = subprocess.run([sys.executable, "-m", "ocp", "solve", str(write(tmp_path, data)), "--out", str(out), "--quiet"],
                       check=False, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr and "most violated constraints" in r.stdout
    (run,) = list((out / "kirk2").iterdir())
    info = json.loads((run / "summary.json").read_text())
    assert info["status"] == "failed" and info["most_violated"]
