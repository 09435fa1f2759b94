"""Muscle-driven problems: a pendulum moved by two De Groote muscles under each tendon model."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "tests/data/models/muscle_pendulum.osim"


def solve(tmp_path, tendon, **extra):
    data = {"name": f"swing_{tendon}", "model": str(MODEL), "dynamics": {"muscles": {"tendon": tendon}},
            "time": {"final": 0.4}, "mesh": {"intervals": 20},
            "variables": {"/q/theta": {"initial": 0.0, "final": 0.8},
                          "/qdot/theta": {"bounds": [-20, 20], "initial": 0.0, "final": 0.0}},
            "goals": {"effort": {"type": "effort"}}, "solver": {"print_level": 0, "tolerance": 1e-8}}
    data.update(extra)
    path = tmp_path / f"{tendon}.yaml"
    path.write_text(yaml.safe_dump(data))
    run = Run.build(load_problem_spec(path), print_level=0)
    return run, run.solve()


@pytest.fixture(scope="module")
def solutions(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("muscles")
    return {t: solve(tmp, t) for t in ("rigid", "implicit")}


def test_rigid_and_implicit_tendon_models_solve(solutions):
    for tendon, (run, sol) in solutions.items():
        assert sol.success, tendon
        names = run.problem.model.state_names
        assert "/muscle/flexor/activation" in names
        assert ("/muscle/flexor/tendon_force" in names) == (tendon != "rigid")
        a = sol.get("/muscle/flexor/activation")
        assert a.min() >= 0.01 - 1e-9 and a.max() <= 1 + 1e-9


def test_explicit_tendon_nlp_shares_the_implicit_optimum(solutions, tmp_path):
    """The explicit tendon model (tendon-force rate from the inverse force–velocity curve) is
    the same dynamics as the implicit one: at the implicit optimum every explicit constraint
    holds and the objective is the same. (Solving the explicit NLP from scratch is poorly
    conditioned at low activation, see docs/muscles.md; implicit is the default for that.)"""
    import casadi as ca

    from ocp.guess import to_w

    run_e, _ = solve(tmp_path, "explicit", solver={"print_level": 0, "max_iterations": 0})
    imp = solutions["implicit"][1]
    w = to_w(imp, run_e.nlp)
    nlp = run_e.nlp
    g = np.array(ca.Function("g", [nlp.w, nlp.p], [nlp.g])(w, nlp.p_default)).ravel()
    assert np.maximum(nlp.lbg - g, g - nlp.ubg).max() < 1e-7
    f = float(ca.Function("f", [nlp.w, nlp.p], [nlp.f])(w, nlp.p_default))
    assert f == pytest.approx(imp.objective, rel=1e-9)


def test_effort_excludes_tendon_force_derivatives(solutions):
    run, _ = solutions["implicit"]
    goal = run.problem.goals[0]
    assert goal.integrand.size1_in(2) == len(run.problem.model.control_names) == 4
    u = np.array([0.0, 0.0, 7.0, -3.0])  # excitations 0, tendon-force derivatives nonzero
    assert float(goal.integrand(np.zeros(6), np.zeros(1), u, [])) == 0.0


def test_muscles_do_the_work(solutions):
    """Lifting the rod from 0 to 0.8 rad in 0.4 s, the flexor (moment arm > 0) accelerates it and
    lifts it against gravity: it is far more active than the extensor early on."""
    run, sol = solutions["rigid"]
    model = run.problem.model
    arms = np.array(model.paths.moment_arms(0.0)).ravel()
    assert arms[0] > 0 > arms[1]
    e_f, e_e = sol.get("/control/flexor/excitation"), sol.get("/control/extensor/excitation")
    n = len(sol.time)
    assert e_f[: n // 3].mean() > 3 * e_e[: n // 3].mean()
    # the generalized force equals Rᵀ F_T from the muscle outputs at every grid point
    k = n // 2
    x = sol.states[:, k]
    z = sol.algebraics[:, k]
    u = sol.controls[:, k]
    tau = float(model.output("generalized_force")(x, z, u, []))
    forces = np.array(model.output("muscle_forces")(x, z, u, [])).ravel()
    R = np.array(model.paths.moment_arms(x[0])).ravel()
    assert tau == pytest.approx(R @ forces, rel=1e-10)


def test_attachment_point_as_design_variable(tmp_path):
    """The flexor's insertion along the rod (``muscle/flexor/path/flexor_insertion/y``, m) as a
    design variable: the optimum is inside its bounds, and the same NLP with the insertion as a
    fixed parameter gives that objective there and more effort on either side of it."""
    target = "muscle/flexor/path/flexor_insertion/y"
    _, designed = solve(tmp_path, "implicit", parameters={"c": {"target": target, "bounds": [-0.4, -0.05],
                                                                "guess": -0.2}})
    assert designed.success, designed.status
    c = designed.parameters["c"]
    assert -0.35 < c < -0.1
    run, _ = solve(tmp_path, "implicit", parameters={"c": {"target": target, "value": -0.2}})
    at = {d: run.solve(parameters={"c": c + d}) for d in (-0.005, 0.0, 0.005)}
    assert all(s.success for s in at.values())
    assert at[0.0].objective == pytest.approx(designed.objective, rel=1e-6)
    assert min(at[-0.005].objective, at[0.005].objective) > designed.objective * 1.05
