"""Kinematic loop constraints: a free rod whose top is held at a ground point is a pendulum."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]


def swing(tmp_path, model, **extra):
    data = {"name": "swing", "model": str(model),
            "dynamics": {"actuators": {"theta": {"optimal_force": 10.0}}},
            "time": {"final": 1.2}, "mesh": {"intervals": 30},
            "variables": {"/q/theta": {"bounds": [-10, 10], "initial": 0.0, "final": 3.141592653589793},
                          "/qdot/theta": {"bounds": [-20, 20], "initial": 0.0, "final": 0.0}},
            "goals": {"effort": {"type": "effort"}}, "solver": {"print_level": 0, "tolerance": 1e-10}}
    for k, v in extra.items():
        data[k] = {**data.get(k, {}), **v}
    path = tmp_path / f"{Path(model).parent.name}.yaml"
    path.write_text(yaml.safe_dump(data))
    run = Run.build(load_problem_spec(path), print_level=0)
    return run, run.solve()


@pytest.mark.parametrize("scheme", ["hermite_simpson", "radau"])
def test_loop_closed_rod_equals_the_pendulum(tmp_path, scheme):
    mesh = {"mesh": {"intervals": 30, "scheme": scheme}}
    _, pend = swing(tmp_path, ROOT / "models/pendulum/model.yaml", **mesh)
    run, rod = swing(tmp_path, ROOT / "tests/data/models/free_rod/model.yaml", **mesh,
                     dynamics={"loops": {"pin": {"point_a": "top", "point_b": "anchor", "directions": [0, 1]}}},
                     variables={"/q/t[xy]": {"initial": 0.0}})
    assert pend.success and rod.success
    assert rod.objective == pytest.approx(pend.objective, rel=1e-7)
    assert np.abs(rod.get("/q/theta") - pend.get("/q/theta")).max() < 1e-6
    assert np.abs(rod.get("/q/tx")).max() < 1e-9 and np.abs(rod.get("/q/ty")).max() < 1e-9
    # the loop force is the hinge reaction: it carries the rod's weight at rest (t = 0; Radau's
    # algebraics at t0 repeat its first collocation point, so only Hermite–Simpson has them there)
    if scheme == "hermite_simpson":
        assert rod.get("/loop/pin/force_y")[0] == pytest.approx(9.80665, rel=1e-6)


def test_loop_input_errors(tmp_path):
    from ocp.errors import InputError
    with pytest.raises(InputError, match="unknown body or point 'tpo'; did you mean 'top'"):
        swing(tmp_path, ROOT / "tests/data/models/free_rod/model.yaml",
              dynamics={"loops": {"pin": {"point_a": "tpo", "point_b": "anchor"}}})
    with pytest.raises(InputError, match="implicit dynamics"):
        swing(tmp_path, ROOT / "tests/data/models/free_rod/model.yaml",
              dynamics={"mode": "explicit", "loops": {"pin": {"point_a": "top", "point_b": "anchor"}}})
