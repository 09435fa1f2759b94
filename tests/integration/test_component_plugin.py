"""A new dynamics component in one file: a linear spring–damper from a body point to a ground
anchor, registered here and used from a problem file (``dynamics.components``), with its own
output used by a goal. Nothing in the transcription, goals, solver or CLI knows it
(docs/architecture.md, "Where does my change go")."""
from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from ocp.dynamics import Base, Declaration, System, register_component
from ocp.errors import InputError
from ocp.model.skeleton import point_force_wrench
from ocp.problem.keys import Key
from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]


@register_component("anchored_spring")
class AnchoredSpring(Base):
    """Tension ``k (L − L0) + c dL/dt`` (N) along the line from a fixed ground ``anchor`` (m) to
    the frame ``point``; output ``spring/<name>/tension``; ``spring/<name>/stiffness`` may be
    an NLP parameter."""

    keys = {"point": Key("string", required=True), "anchor": Key("list", required=True),
            "stiffness": Key("number", "N/m", required=True), "damping": Key("number", "N s/m", default=0.0),
            "rest_length": Key("number", "m", default=0.0)}

    def __init__(self, name, skeleton, point, anchor, stiffness, damping, rest_length):
        self.name, self.skeleton, self.point = name, skeleton, point
        self.anchor, self.k, self.c, self.rest = ca.DM(anchor), stiffness, damping, rest_length
        self._tension = None

    @classmethod
    def from_spec(cls, name, params, skeleton, where):
        if params["point"] not in skeleton.frame_names:
            raise InputError(f"{where}.point", f"unknown frame '{params['point']}'")
        return cls(name, skeleton, params["point"], params["anchor"], params["stiffness"], params["damping"],
                   params["rest_length"])

    def declare(self):
        return Declaration(parameter_targets={f"spring/{self.name}/stiffness": self.k})

    def forces(self, s: System):
        p = self.skeleton.frame_position(self.point)(s.q)
        v = self.skeleton.frame_velocity(self.point)(s.q, s.v)[0]
        d = p - self.anchor
        length = ca.sqrt(ca.sumsqr(d))
        speed = ca.dot(d, v) / length
        self._tension = s.param(f"spring/{self.name}/stiffness", self.k) * (length - self.rest) + self.c * speed
        body = self.skeleton.body_names.index(self.point)
        s.W[:, body] += point_force_wrench(p, -self._tension * d / length)

    def outputs(self, s: System):
        return {f"spring/{self.name}/tension": lambda: self._tension}


def problem(tmp_path, **spring):
    data = {"model": str(ROOT / "tests/data/models/slider/model.yaml"), "time": {"final": 1.0},
            "mesh": {"intervals": 40},
            "dynamics": {"components": {"s1": {"type": "anchored_spring", "point": "mass", "anchor": [-0.5, 0, 0],
                                               "stiffness": 40.0, "damping": 0.4, "rest_length": 0.5, **spring}}},
            "variables": {"/q/x": {"initial": 0.1}, "/qdot/x": {"initial": 0.0}},
            "goals": {"load": {"type": "integral", "output": "spring/s1/tension", "exponent": 2}},
            "solver": {"print_level": 0, "tolerance": 1e-10}}
    path = tmp_path / "spring.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_registered_component_moves_the_model_and_feeds_a_goal(tmp_path):
    """No actuator: the slider (1 kg) released from x = 0.1 m oscillates on the spring as
    x'' = −(k x + c x')/m, whose closed form the collocated motion matches; the goal integrates
    the component's own output."""
    run = Run.build(load_problem_spec(problem(tmp_path)), print_level=0)
    assert "spring/s1/tension" in run.problem.model.output_names()
    sol = run.solve()
    assert sol.success, sol.status
    k, c, m, x0 = 40.0, 0.4, 1.0, 0.1
    w = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    wd = w * np.sqrt(1 - zeta**2)
    t = sol.time
    exact = np.exp(-zeta * w * t) * (x0 * np.cos(wd * t) + zeta * w * x0 / wd * np.sin(wd * t))
    np.testing.assert_allclose(sol.get("/q/x"), exact, atol=1e-5)
    tension = k * exact + c * np.gradient(exact, t)
    assert sol.objective == pytest.approx(np.trapezoid(tension**2, t), rel=1e-2)


def test_component_keys_are_validated_from_its_declaration(tmp_path):
    with pytest.raises(InputError, match=r"dynamics\.components\.s1\.stifness: unknown key 'stifness'; "
                                         r"did you mean 'stiffness'"):
        Run.build(load_problem_spec(problem(tmp_path, stifness=1.0)), print_level=0)
    data = yaml.safe_load(problem(tmp_path).read_text())
    data["dynamics"]["components"]["s1"]["type"] = "anchored_sprng"
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(InputError, match="unknown component type 'anchored_sprng'; did you mean 'anchored_spring'"):
        Run.build(load_problem_spec(tmp_path / "bad.yaml"), print_level=0)


def test_component_quantity_as_nlp_parameter(tmp_path):
    """The component's declared target ``spring/s1/stiffness`` as an NLP parameter: a solve with
    another value (no rebuild) follows the softer spring's closed form."""
    data = yaml.safe_load(problem(tmp_path, damping=0.0).read_text())
    data["parameters"] = {"k": {"target": "spring/s1/stiffness", "value": 40.0}}
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(data))
    run = Run.build(load_problem_spec(tmp_path / "p.yaml"), print_level=0)
    sol = run.solve(parameters={"k": 10.0})
    assert sol.success, sol.status
    np.testing.assert_allclose(sol.get("/q/x"), 0.1 * np.cos(np.sqrt(10.0) * sol.time), atol=1e-5)


def test_check_lists_components_and_parameter_targets(tmp_path):
    from ocp.cli import _components_text

    data = yaml.safe_load(problem(tmp_path).read_text())
    data["parameters"] = {"k": {"target": "spring/s1/stiffness", "value": 40.0}}
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(data))
    text = _components_text(Run.build(load_problem_spec(tmp_path / "p.yaml"), print_level=0).problem.model)
    assert "  skeleton: 2 states, 1 algebraics" in text and "  s1: no variables" in text
    assert "spring/s1/stiffness  <- NLP parameter 'k'" in text and "body/mass/mass" in text
