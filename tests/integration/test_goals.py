"""Goals beyond effort: periodicity (same/swap/negate), average speed, effort per displacement."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
TWO_LINK = {
    "bodies": {"upper": {"mass": 2.0, "com": [0, -0.2, 0], "inertia": [0.03, 0.002, 0.03]},
               "lower": {"mass": 1.0, "com": [0, -0.2, 0], "inertia": [0.01, 0.001, 0.01]}},
    "joints": {"shoulder": {"type": "revolute", "parent": "ground", "child": "upper", "axis": [0, 0, 1],
                            "coordinates": ["q1"]},
               "elbow": {"type": "revolute", "parent": "upper", "child": "lower", "axis": [0, 0, 1],
                         "parent_frame": {"translation": [0, -0.4, 0]}, "coordinates": ["q2"]}}}


def solve(tmp_path, data):
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    run = Run.build(load_problem_spec(path), print_level=0)
    return run, run.solve()


def test_swap_and_same_periodicity(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "model.yaml").write_text(yaml.safe_dump(TWO_LINK))
    run, sol = solve(tmp_path, {
        "model": str(tmp_path / "m" / "model.yaml"),
        "dynamics": {"actuators": {".*": {"optimal_force": 20.0}}},
        "time": {"final": 1.0}, "mesh": {"intervals": 20},
        "variables": {"/q/q1": {"initial": 0.3}, "/q/q2": {"initial": -0.2}},
        "goals": {"effort": {"type": "effort"},
                  "mirror": {"type": "periodicity", "swap": [["/q/q1", "/q/q2"]], "same": ["/qdot/.*"]}},
        "solver": {"print_level": 0, "tolerance": 1e-9}})
    assert sol.success
    q1, q2 = sol.get("/q/q1"), sol.get("/q/q2")
    assert q1[-1] == pytest.approx(-0.2, abs=1e-8) and q2[-1] == pytest.approx(0.3, abs=1e-8)
    for n in ("/qdot/q1", "/qdot/q2"):
        assert sol.get(n)[-1] == pytest.approx(sol.get(n)[0], abs=1e-8)
    assert set(sol.objective_terms) == {"effort"}  # the constraint-mode goal is not a cost


def test_negated_periodicity_and_average_speed(tmp_path):
    slider = str(ROOT / "tests/data/models/slider/model.yaml")
    run, sol = solve(tmp_path, {
        "model": slider, "dynamics": {"actuators": {"x": {"optimal_force": 10.0}}},
        "time": {"final": 2.0}, "mesh": {"intervals": 20},
        "variables": {"/q/x": {"initial": -0.5}, "/qdot/x": {"initial": 0.2}},
        "goals": {"effort": {"type": "effort"},
                  "speed": {"type": "average_speed", "output": "/q/x", "target": 0.5},
                  "flip": {"type": "periodicity", "negate": ["/q/x"]}},
        "solver": {"print_level": 0, "tolerance": 1e-9}})
    assert sol.success
    x = sol.get("/q/x")
    assert (x[-1] - x[0]) / 2.0 == pytest.approx(0.5, abs=1e-8)
    assert x[-1] == pytest.approx(0.5, abs=1e-8)  # = -x(0)


def test_effort_divided_by_displacement(tmp_path):
    """Slider from 0 to 1.5 m in 1 s at rest at both ends: ∫u² = 12 d² for the double integrator
    (F = u · 10 N, m = 1 kg → u* = (6 − 12 t) d / 10): divided by d = 1.5 gives 12 d / 100."""
    slider = str(ROOT / "tests/data/models/slider/model.yaml")
    run, sol = solve(tmp_path, {
        "model": slider, "dynamics": {"actuators": {"x": {"optimal_force": 10.0, "bounds": [-5, 5]}}},
        "time": {"final": 1.0}, "mesh": {"intervals": 20},
        "variables": {"/q/x": {"initial": 0.0, "final": 1.5}, "/qdot/x": {"initial": 0.0, "final": 0.0}},
        "goals": {"effort": {"type": "effort", "divide_by_displacement": True}},
        "solver": {"print_level": 0, "tolerance": 1e-10}})
    assert sol.success
    assert sol.objective == pytest.approx(12 * 1.5 / 100, rel=1e-7)


def test_equal_constraint_and_apex_output(tmp_path):
    """Two-link arm: the two joints are forced to move identically; the slider's apex height."""
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "model.yaml").write_text(yaml.safe_dump(TWO_LINK))
    run, sol = solve(tmp_path, {
        "model": str(tmp_path / "m" / "model.yaml"),
        "dynamics": {"actuators": {".*": {"optimal_force": 20.0}}},
        "time": {"final": 1.0}, "mesh": {"intervals": 15},
        "variables": {"/q/.*": {"initial": 0.0}, "/q/q1": {"final": 0.5}},
        "goals": {"effort": {"type": "effort"}},
        "constraints": {"same": {"type": "equal", "pairs": [["/q/q1", "/q/q2"]]}},
        "solver": {"print_level": 0}})
    assert sol.success
    assert np.abs(sol.get("/q/q1") - sol.get("/q/q2")).max() < 1e-8
    f = run.problem.model.output("com_apex_height")
    x = np.zeros(4)
    x[2:] = [1.0, 0.0]  # rotating: the CoM moves sideways and up/down
    com = np.array(run.problem.model.output("com_position")(x, np.zeros(2), np.zeros(2), [])).ravel()
    vel = np.array(run.problem.model.output("com_velocity")(x, np.zeros(2), np.zeros(2), [])).ravel()
    assert float(f(x, np.zeros(2), np.zeros(2), [])) == pytest.approx(com[1] + vel[1] ** 2 / (2 * 9.80665))


def test_contact_tracking_meets_a_ground_reaction_target(tmp_path):
    """A 10 kg block on its contact sphere, pushed by an actuator: tracking a ground reaction of
    half its weight, the contact carries half and the actuator the rest."""
    t = np.linspace(0, 0.3, 31)
    weight = 10.0 * 9.80665
    from ocp.io.sto import write_sto
    write_sto(tmp_path / "grf.sto", t, {"ground_force_vx": 0 * t, "ground_force_vy": 0.5 * weight + 0 * t,
                                        "ground_force_vz": 0 * t})
    run, sol = solve(tmp_path, {
        "model": str(ROOT / "tests/data/models/bouncer/model.yaml"),
        "dynamics": {"actuators": {"height": {"optimal_force": 100.0}}},
        "time": {"final": 0.3}, "mesh": {"intervals": 10},
        "variables": {"/q/height": {"bounds": [0.0, 0.1]}, "/qdot/height": {"bounds": [-5, 5], "initial": 0.0,
                                                                          "final": 0.0}},
        "goals": {"grf": {"type": "contact_tracking", "file": "grf.sto",
                          "groups": {"ground_force_v": ["pad"]}},
                  "effort": {"type": "effort", "weight": 1e-3}},
        "solver": {"print_level": 0, "tolerance": 1e-8}})
    assert sol.success, sol.status
    model = run.problem.model
    fy = np.array([float(model.output("contact/pad/force[1]")(sol.states[:, k], sol.algebraics[:, k],
                                                              sol.controls[:, k], [])) for k in range(len(sol.time))])
    u = sol.get("/control/height") * 100.0
    assert np.abs(fy - 0.5 * weight).max() < 0.01 * weight
    assert np.abs(u + fy - weight).max() < 0.01 * weight  # static: actuator + contact = weight


def test_control_rate_goal_smooths_the_controls(tmp_path):
    """Kirk's double integrator (slider): with a control-rate term the control's total variation
    drops, and the term equals Σ (Δu/Δt)² Δt of the solution."""
    slider = str(ROOT / "tests/data/models/slider/model.yaml")
    base = {"model": slider, "dynamics": {"actuators": {"x": {"optimal_force": 1.0, "bounds": [-50, 50]}}},
            "time": {"final": 1.0}, "mesh": {"intervals": 20, "scheme": "trapezoidal"},
            "variables": {"/q/x": {"initial": 0.0, "final": 1.0}, "/qdot/x": {"initial": 0.0, "final": 0.0}},
            "solver": {"print_level": 0, "tolerance": 1e-10}}
    _, plain = solve(tmp_path, {**base, "goals": {"effort": {"type": "effort"}}})
    _, smooth = solve(tmp_path, {**base, "goals": {"effort": {"type": "effort"},
                                                   "rate": {"type": "control_rate", "weight": 0.1}}})
    assert plain.success and smooth.success
    u = smooth.get("/control/x")
    expected = 0.1 * np.sum(np.diff(u) ** 2 / np.diff(smooth.time))
    assert smooth.objective_terms["rate"] == pytest.approx(expected, rel=1e-9)
    tv = lambda s: np.abs(np.diff(s.get("/control/x"))).sum()  # noqa: E731
    assert tv(smooth) < tv(plain)


@pytest.mark.parametrize("effort", [{"type": "effort"}, {"type": "integral", "output": "/control/x", "exponent": 2}])
def test_effort_in_constraint_mode_bounds_the_minimum_time(tmp_path, effort):
    """Minimum time for the slider from rest at 0 to rest at 1 m with ∫u² dt ≤ E as a constraint
    (``mode: constraint``, which effort and integral goals used to accept and ignore). The least
    effort in time T is 12 d² m² / (F² T³) (F = 10 N per unit control, m = 1 kg, d = 1 m), so the
    bound E = 0.015 is active and the optimum takes T = (0.12 / E)^(1/3) = 2 s; without it the
    final time sits at its lower bound 0.5 s."""
    slider = str(ROOT / "tests/data/models/slider/model.yaml")
    base = {"model": slider, "dynamics": {"actuators": {"x": {"optimal_force": 10.0, "bounds": [-5, 5]}}},
            "time": {"final": [0.5, 4.0]}, "mesh": {"intervals": 10},
            "variables": {"/q/x": {"initial": 0.0, "final": 1.0}, "/qdot/x": {"initial": 0.0, "final": 0.0}},
            "goals": {"time": {"type": "final_time"}}, "solver": {"print_level": 0, "tolerance": 1e-10}}
    _, free = solve(tmp_path, base)
    assert free.success and free.time[-1] == pytest.approx(0.5, abs=1e-7)  # Ipopt relaxes bounds by 1e-8 relative
    bounded = {**base, "goals": {**base["goals"], "effort": {**effort, "mode": "constraint", "bounds": [0, 0.015]}}}
    _, sol = solve(tmp_path, bounded)
    assert sol.success, sol.status
    assert sol.time[-1] == pytest.approx(2.0, rel=1e-6)
    assert set(sol.objective_terms) == {"time"}
    u = sol.get("/control/x")
    assert np.trapezoid(u ** 2, sol.time) == pytest.approx(0.015, rel=1e-2)  # u is linear in t


def test_constraint_mode_without_bounds_is_an_input_error(tmp_path):
    from ocp.errors import InputError

    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump({"model": str(ROOT / "tests/data/models/slider/model.yaml"), "time": {"final": 1.0},
                                    "dynamics": {"actuators": {"x": {"optimal_force": 1.0}}},
                                    "goals": {"effort": {"type": "effort", "mode": "constraint"}}}))
    with pytest.raises(InputError, match="goals.effort.bounds: a goal in constraint mode needs bounds"):
        load_problem_spec(path)


def test_goal_target_as_nlp_parameter(tmp_path):
    """``goals.speed.target`` as an NLP parameter: one built NLP walks the slider at whichever
    average speed each solve asks for; a key that cannot be a parameter is an input error."""
    from ocp.errors import InputError

    data = {"model": str(ROOT / "tests/data/models/slider/model.yaml"),
            "dynamics": {"actuators": {"x": {"optimal_force": 10.0}}}, "time": {"final": 2.0},
            "mesh": {"intervals": 10}, "variables": {"/q/x": {"initial": 0.0}, "/qdot/x": {"initial": 0.0}},
            "goals": {"effort": {"type": "effort"}, "speed": {"type": "average_speed", "output": "/q/x", "target": 0.5}},
            "parameters": {"v": {"target": "goals.speed.target", "value": 0.5}},
            "solver": {"print_level": 0, "tolerance": 1e-9}}
    run, sol = solve(tmp_path, data)
    for v in (0.5, 0.3):
        sol = run.solve(parameters={"v": v})
        assert sol.success and sol.get("/q/x")[-1] == pytest.approx(2.0 * v, abs=1e-8)
    data["parameters"] = {"v": {"target": "goals.effort.exponent", "value": 2.0}}
    with pytest.raises(InputError, match="'exponent' of the effort goal 'effort' cannot be a parameter; "
                                         "these can: weight, bounds\\[0\\], bounds\\[1\\]"):
        solve(tmp_path, data)
    data["parameters"] = {"v": {"target": "goals.sped.target", "value": 0.5}}
    with pytest.raises(InputError, match="no goal 'sped'; did you mean 'speed'"):
        solve(tmp_path, data)


def test_goal_weight_and_bound_as_nlp_parameters(tmp_path):
    """A goal's weight (cost mode) and bounds (constraint mode) as NLP parameters: one NLP,
    re-solved at other values, gives what a problem file with those numbers gives. Slider of
    the constrained-effort test: the least effort in time T is 0.12 / T³, so an active bound E
    gives T = (0.12 / E)^(1/3); with cost T + w ∫u² dt the optimum is T = (0.36 w)^(1/4)."""
    from ocp.errors import InputError

    slider = str(ROOT / "tests/data/models/slider/model.yaml")
    base = {"model": slider, "dynamics": {"actuators": {"x": {"optimal_force": 10.0, "bounds": [-5, 5]}}},
            "time": {"final": [0.5, 4.0]}, "mesh": {"intervals": 10},
            "variables": {"/q/x": {"initial": 0.0, "final": 1.0}, "/qdot/x": {"initial": 0.0, "final": 0.0}},
            "goals": {"time": {"type": "final_time"},
                      "effort": {"type": "effort", "mode": "constraint", "bounds": [0, 0.015]}},
            "parameters": {"E": {"target": "goals.effort.bounds[1]", "value": 0.015}},
            "solver": {"print_level": 0, "tolerance": 1e-10}}
    run, sol = solve(tmp_path, base)
    assert sol.success and sol.time[-1] == pytest.approx(2.0, rel=1e-6)
    for E in (0.12, 0.0075):
        sol = run.solve(parameters={"E": E})
        assert sol.success and sol.time[-1] == pytest.approx((0.12 / E) ** (1 / 3), rel=1e-6)

    weighted = {**base, "goals": {"time": {"type": "final_time"}, "effort": {"type": "effort", "weight": 1.0}},
                "parameters": {"w": {"target": "goals.effort.weight", "value": 1.0}}}
    run, sol = solve(tmp_path, weighted)
    fixed = {}
    for w in (1.0, 3.0):
        sol = run.solve(parameters={"w": w})
        _, ref = solve(tmp_path, {**weighted, "parameters": {},
                                  "goals": {**weighted["goals"], "effort": {"type": "effort", "weight": w}}})
        assert sol.success and ref.success
        assert sol.time[-1] == pytest.approx(ref.time[-1], rel=1e-7)
        assert sol.time[-1] == pytest.approx((0.36 * w) ** 0.25, rel=1e-6)
        assert sol.objective == pytest.approx(ref.objective, rel=1e-7)
        fixed[w] = sol.time[-1]
    assert fixed[3.0] > fixed[1.0] * 1.2  # a heavier effort weight slows the slider down

    bad = {**weighted, "parameters": {"E": {"target": "goals.effort.bounds[1]", "value": 0.01}}}
    with pytest.raises(InputError, match="'bounds\\[1\\]' of goal 'effort' means something only in constraint mode"):
        solve(tmp_path, bad)
