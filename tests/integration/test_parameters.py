"""Problem parameters: NLP parameters change without rebuilding; design variables are optimised."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from ocp.io.sto import write_sto
from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
PENDULUM = str(ROOT / "models/pendulum/model.yaml")


def problem(tmp_path, **extra) -> Path:
    data = {"name": "damped", "model": PENDULUM,
            "dynamics": {"actuators": {"theta": {"optimal_force": 10.0}},
                         "passive": {"theta": {"damping": 0.1}}},
            "time": {"final": 1.2}, "mesh": {"intervals": 30},
            "variables": {"/q/theta": {"bounds": [-10, 10], "initial": 0.0, "final": 3.141592653589793},
                          "/qdot/theta": {"bounds": [-20, 20], "initial": 0.0, "final": 0.0}},
            "goals": {"effort": {"type": "effort"}}, "solver": {"tolerance": 1e-10, "print_level": 0}}
    data.update(extra)
    path = tmp_path / "problem.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_nlp_parameter_changes_without_rebuild(tmp_path):
    path = problem(tmp_path, parameters={"damp": {"target": "passive/theta/damping", "value": 0.1}})
    run = Run.build(load_problem_spec(path), print_level=0)
    first = run.solve()
    solver = run.solver._solver(False)
    second = run.solve(parameters={"damp": 0.8})
    assert run.solver._solver(False) is solver  # the same nlpsol: nothing rebuilt
    assert first.success and second.success
    assert second.parameters["damp"] == 0.8 and first.parameters["damp"] == 0.1
    # same answer as a problem built with the constant 0.8
    const = Run.build(load_problem_spec(path, {"dynamics.passive.theta.damping": 0.8, "parameters": {}}),
                      print_level=0).solve()
    assert second.objective == pytest.approx(const.objective, rel=1e-8)
    assert abs(second.objective - first.objective) > 1e-3
    warm = run.solve(warm=second, parameters={"damp": 0.85})  # continuation: primal+dual warm start
    assert warm.success and warm.iterations <= 10
    with pytest.raises(KeyError, match="not an NLP parameter"):
        run.solve(parameters={"nope": 1.0})


def test_optimised_damping_recovers_the_value_that_made_the_data(tmp_path):
    """A free damped swing (c = 0.3 N m s/rad) simulated with solve_ivp; tracking it with c a
    design variable in [0, 2] recovers c."""
    from ocp.model import load_model
    from ocp.model.skeleton import Skeleton

    sk = Skeleton(load_model(PENDULUM))
    c_true = 0.3

    def rhs(t, y):
        return [y[1], float(sk.forward_dynamics(y[0], y[1], -c_true * y[1], 0))]
    t = np.linspace(0, 2.0, 401)
    sim = solve_ivp(rhs, (0, 2.0), [1.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-11)
    write_sto(tmp_path / "swing.sto", t, {"/q/theta": sim.y[0]})
    path = problem(tmp_path, dynamics={"passive": {"theta": {"damping": 1.0}}}, time={"final": 2.0},
                   mesh={"intervals": 40},
                   variables={"/q/theta": {"initial": 1.0}, "/qdot/theta": {"initial": 0.0}},
                   goals={"track": {"type": "state_tracking", "file": "swing.sto"}},
                   parameters={"c": {"target": "passive/theta/damping", "bounds": [0.0, 2.0], "guess": 1.0}})
    run = Run.build(load_problem_spec(path), print_level=0)
    sol = run.solve()
    assert sol.success
    assert sol.parameters["c"] == pytest.approx(c_true, abs=1e-4)
    assert sol.objective < 1e-8


def test_body_mass_parameter_equals_a_heavier_model(tmp_path):
    """The rod's mass as an NLP parameter (2 kg): same optimum and CoM as a model file with a
    2 kg rod (inertia scaled with the mass)."""
    path = problem(tmp_path, parameters={"m": {"target": "body/rod/mass", "value": 2.0}},
                   dynamics={"actuators": {"theta": {"optimal_force": 20.0}}})
    with_param = Run.build(load_problem_spec(path), print_level=0).solve()
    text = (ROOT / "models/pendulum/model.yaml").read_text()
    text = text.replace("mass: 1.0", "mass: 2.0").replace(
        "inertia: [0.0833333333333333, 1.0e-6, 0.0833333333333333]", "inertia: [0.1666666666666666, 2.0e-6, 0.1666666666666666]")
    (tmp_path / "heavy").mkdir()
    (tmp_path / "heavy" / "model.yaml").write_text(text)
    heavy = Run.build(load_problem_spec(path, {"model": str(tmp_path / "heavy" / "model.yaml"), "parameters": {}}),
                      print_level=0)
    ref = heavy.solve()
    assert with_param.success and ref.success
    assert with_param.objective == pytest.approx(ref.objective, rel=1e-8)
    run = Run.build(load_problem_spec(path), print_level=0)
    x = np.array([0.7, 1.3])
    com = np.array(run.problem.model.output("com_position")(x, [0.0], [0.0], [2.0])).ravel()
    com_ref = np.array(heavy.problem.model.output("com_position")(x, [0.0], [0.0], [])).ravel()
    assert np.allclose(com, com_ref, atol=1e-14)
