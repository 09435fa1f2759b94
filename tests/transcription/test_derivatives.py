"""solver.derivatives: per_point (ocp.derivatives) gives the same constraint Jacobian and
Lagrangian Hessian as CasADi's differentiation of the whole NLP, to rounding, at random points
of problems covering every kind of grid Function: free and fixed final time, Hermite–Simpson,
trapezoidal and Radau (whose first point repeats a column), muscles with implicit tendons and
contact (squat jump), tracking references as constant inputs (gait tracking), endpoint goals and
constraints, design variables and NLP parameters (the parameter tests' damped pendulum)."""
from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from ocp.derivatives import per_point_derivatives
from ocp.problem.problem import build_problem
from ocp.problem.spec import load_problem_spec
from ocp.transcription import transcribe
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
SWING = ROOT / "problems/pendulum/swing_up.yaml"

CASES = {
    "swing-up, Hermite–Simpson": (SWING, {"mesh.intervals": 8}),
    "swing-up, trapezoidal": (SWING, {"mesh.intervals": 8, "mesh.scheme": "trapezoidal"}),
    "swing-up, Radau 3": (SWING, {"mesh.intervals": 5, "mesh.scheme": "radau", "mesh.degree": 3}),
    "swing-up, non-uniform": (SWING, {"mesh.intervals": 6, "mesh.density": [[0, 1], [0.5, 3]]}),
    "squat to stand": (ROOT / "problems/squat/squat_to_stand_torque.yaml", {"mesh.intervals": 4}),
    "squat jump": (ROOT / "problems/jump/squat_jump_2d.yaml", {"mesh.intervals": 3, "guess.starts": {}}),
    "gait tracking": (ROOT / "problems/gait/track_2d.yaml", {"mesh.intervals": 3}),
}


def damped_pendulum(tmp_path) -> Path:
    """A design variable (the damping) and an NLP parameter (the rod's mass) together."""
    data = {"name": "damped", "model": str(ROOT / "models/pendulum/model.yaml"),
            "dynamics": {"actuators": {"theta": {"optimal_force": 10.0}}, "passive": {"theta": {"damping": 0.1}}},
            "time": {"final": [0.5, 2.0]}, "mesh": {"intervals": 6},
            "variables": {"/q/theta": {"bounds": [-10, 10], "initial": 0.0, "final": 3.141592653589793},
                          "/qdot/theta": {"bounds": [-20, 20], "initial": 0.0, "final": 0.0}},
            "goals": {"effort": {"type": "effort"}, "time": {"type": "final_time", "weight": 0.1}},
            "parameters": {"c": {"target": "passive/theta/damping", "bounds": [0.0, 2.0], "guess": 1.0},
                           "m": {"target": "body/rod/mass", "value": 1.5}}}
    path = tmp_path / "damped.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def compare(nlp, seed=0):
    """Max relative difference of the per-point Jacobian and Hessian from CasADi's."""
    d = per_point_derivatives(nlp)
    w, p, f, g = nlp.w, nlp.p, nlp.f, nlp.g
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.numel())
    jac = ca.Function("reference_jac_g", [w, p], [g, ca.jacobian(g, w)])
    hess = ca.Function("reference_hess_lag", [w, p, lam_f, lam_g], [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), w)[0])])
    rng = np.random.default_rng(seed)
    w0 = np.clip(rng.normal(size=w.numel()), nlp.lbw, nlp.ubw)
    l0 = rng.normal(size=g.numel())
    p0 = nlp.p_default * (1 + 0.1 * rng.random(p.numel()))
    errors = {}
    for name, mine, ref, args in (("g", d["jac_g"], jac, (w0, p0)), ("hess", d["hess_lag"], hess, (w0, p0, 0.7, l0))):
        a, b = mine.call(list(args)), ref.call(list(args))
        for k, (x, y) in enumerate(zip(a, b)):
            x, y = ca.DM(x), ca.DM(y)
            assert x.shape == y.shape
            errors[f"{name}{k}"] = float(ca.norm_inf(x - y)) / max(1.0, float(ca.norm_inf(y)))
    return errors


@pytest.mark.parametrize("case", list(CASES))
def test_per_point_derivatives_equal_casadi_whole_nlp(case):
    path, overrides = CASES[case]
    nlp = transcribe(build_problem(load_problem_spec(path, overrides)))
    errors = compare(nlp)
    assert max(errors.values()) < 1e-12, errors


def test_per_point_derivatives_with_design_variables_and_parameters(tmp_path):
    nlp = transcribe(build_problem(load_problem_spec(damped_pendulum(tmp_path))))
    assert nlp.layout.design_names == ("c",) and nlp.p_names == ("m",)
    errors = compare(nlp)
    assert max(errors.values()) < 1e-12, errors


def test_per_point_solve_matches_the_whole_nlp_solve(tmp_path):
    """The same optimum, the solver built in a fraction of the time."""
    path = damped_pendulum(tmp_path)
    runs = {mode: Run.build(load_problem_spec(path, {"solver.derivatives": mode}), print_level=0)
            for mode in ("whole", "per_point")}
    sols = {mode: run.solve() for mode, run in runs.items()}
    assert all(s.success for s in sols.values())
    assert sols["per_point"].objective == pytest.approx(sols["whole"].objective, rel=1e-8)
    assert sols["per_point"].parameters["c"] == pytest.approx(sols["whole"].parameters["c"], abs=1e-6)
    assert abs(sols["per_point"].iterations - sols["whole"].iterations) <= 2


def test_auto_derivatives_are_per_point_also_for_phased_problems():
    """``solver.derivatives`` defaults to auto: per_point, for a phased problem too (its NLP
    joins the phases' expressions on slices of one decision vector, keeping their grid calls)."""
    from ocp.problem.phases import load_spec

    spec = load_problem_spec(SWING, {"mesh.intervals": 4})
    assert spec.solver.derivatives == "auto"
    assert Run.build(spec, print_level=0).solver.settings.derivatives == "per_point"
    assert Run.build(load_problem_spec(SWING, {"mesh.intervals": 4, "solver.derivatives": "whole"}),
                     print_level=0).solver.settings.derivatives == "whole"
    phased = load_spec(ROOT / "problems/jump/squat_jump_flight_2d.yaml", {"solver.derivatives": "auto"})
    assert Run.build(phased, print_level=0).solver.settings.derivatives == "per_point"


def test_per_point_derivatives_of_a_phased_problem_equal_casadi_whole_nlp():
    """The two-phase squat jump (push-off with contact, flight without; continuity links) on 3
    intervals per phase: one grid per phase, each phase's calls on its own slice of w."""
    from ocp.problem.phases import load_spec

    spec = load_spec(ROOT / "problems/jump/squat_jump_flight_2d.yaml",
                     {"phases.push_off.mesh.intervals": 3, "phases.flight.mesh.intervals": 3})
    nlp = Run.build(spec, print_level=0).nlp
    assert len({id(c.grid) for c in nlp.grid_calls}) == 2
    errors = compare(nlp)
    assert max(errors.values()) < 1e-12, errors


def test_nlp_names_its_constraint_blocks():
    """NLP.g_blocks: named slices of g that tile it, each labelled row inside its block."""
    from ocp.problem.phases import load_spec

    for spec in (load_problem_spec(SWING, {"mesh.intervals": 4}),
                 load_spec(ROOT / "problems/jump/squat_jump_flight_2d.yaml",
                           {"phases.push_off.mesh.intervals": 3, "phases.flight.mesh.intervals": 3})):
        nlp = Run.build(spec, print_level=0).nlp
        spans = sorted((s.start, s.stop) for s in nlp.g_blocks.values() if s.stop > s.start)
        assert spans[0][0] == 0 and spans[-1][1] == nlp.n_constraints
        assert all(a[1] == b[0] for a, b in zip(spans, spans[1:]))
        for name, s in nlp.g_blocks.items():
            if "defects" in name:
                assert all("dynamics defect" in nlp.g_labels[i] for i in range(s.start, s.stop))
    assert "links" in nlp.g_blocks and "push_off/dynamics residuals" in nlp.g_blocks
