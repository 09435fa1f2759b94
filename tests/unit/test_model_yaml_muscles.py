"""model.yaml ``muscles:`` and ``wrap_objects:`` sections: the same MuscleSpec/WrapSpec as the
.osim import, checked on a two-link arm against hand-computed path lengths and moment arms."""
from __future__ import annotations

import re

import numpy as np
import pytest
import yaml

from ocp.errors import InputError
from ocp.model import load_model
from ocp.model.paths import MusclePaths
from ocp.model.skeleton import Skeleton

ARM = {
    "bodies": {"upper": {"mass": 2.0, "com": [0, -0.2, 0], "inertia": [0.03, 0.002, 0.03]},
               "lower": {"mass": 1.0, "com": [0, -0.2, 0], "inertia": [0.01, 0.001, 0.01]}},
    "joints": {"shoulder": {"type": "revolute", "parent": "ground", "child": "upper", "axis": [0, 0, 1],
                            "coordinates": ["q1"]},
               "elbow": {"type": "revolute", "parent": "upper", "child": "lower", "axis": [0, 0, 1],
                         "parent_frame": {"translation": [0, -0.4, 0]}, "coordinates": ["q2"]}},
    "wrap_objects": {"elbow_cyl": {"body": "upper", "type": "cylinder", "radius": 0.02, "length": 0.1,
                                   "frame": {"translation": [0, -0.4, 0]}, "quadrant": "-x"}},
    "muscles": {
        "flexor": {"max_isometric_force": 500.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2,
                   "pennation_angle_at_optimal": 0.1, "activation_time_constant": 0.02,
                   "path": [{"body": "upper", "location": [0.03, -0.1, 0]},
                            {"body": "upper", "location": [0.03, -0.38, 0]},
                            {"body": "lower", "location": [0.03, -0.1, 0]}]},
        "switch": {"max_isometric_force": 300.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2,
                   "path": [{"body": "upper", "location": [0.03, -0.1, 0]},
                            {"body": "upper", "location": [0.03, -0.38, 0], "coordinate": "q2", "range": [0, 2]},
                            {"body": "lower", "location": [0.03, -0.1, 0]}]},
        "extensor": {"max_isometric_force": 400.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2,
                     "path": [{"body": "upper", "location": [-0.03, -0.1, 0]},
                              {"body": "lower", "location": [-0.03, -0.05, 0]}],
                     "wraps": [{"wrap_object": "elbow_cyl"}]}}}


def write(tmp_path, data) -> str:
    path = tmp_path / "arm" / "model.yaml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def via_length(q2: float, via: bool) -> float:
    """Path length (m) of flexor/switch: P1 and the via point on the upper arm, P3 on the lower
    arm, whose frame sits 0.4 m below the shoulder rotated by q2."""
    c, s = np.cos(q2), np.sin(q2)
    p1, p2 = np.array([0.03, -0.1]), np.array([0.03, -0.38])
    p3 = np.array([0.0, -0.4]) + np.array([c * 0.03 + s * 0.1, s * 0.03 - c * 0.1])
    return np.linalg.norm(p2 - p1) + np.linalg.norm(p3 - p2) if via else np.linalg.norm(p3 - p1)


def test_yaml_muscles_give_the_paths_and_properties_they_describe(tmp_path):
    spec = load_model(write(tmp_path, ARM))
    assert [m.name for m in spec.muscles] == ["flexor", "switch", "extensor"]
    flexor = spec.muscles[0]
    assert (flexor.max_isometric_force, flexor.pennation_angle_at_optimal, flexor.activation_time_constant) == \
        (500.0, 0.1, 0.02) and flexor.max_contraction_velocity == 10.0  # default as in the .osim import
    assert spec.wrap_objects[0].type == "cylinder" and spec.wrap_objects[0].quadrant == "-x"
    assert spec.muscles[2].wraps[0].wrap_object == "elbow_cyl"
    sk = Skeleton(spec)
    paths = MusclePaths(sk, list(spec.muscles))
    for q2 in (-0.5, 0.3, 0.9):
        q = np.array([0.2, q2])
        lengths = np.array(paths.lengths(q)).ravel()
        arms = np.array(paths.moment_arms(q))
        assert lengths[0] == pytest.approx(via_length(q2, True), abs=1e-12)
        assert lengths[1] == pytest.approx(via_length(q2, 0 <= q2 <= 2), abs=1e-9)  # conditional, off the gate
        h = 1e-6
        assert arms[0, 1] == pytest.approx(-(via_length(q2 + h, True) - via_length(q2 - h, True)) / (2 * h), abs=1e-7)
        assert arms[0, 0] == pytest.approx(0.0, abs=1e-12)  # a one-segment muscle does not cross the shoulder
        straight = np.linalg.norm(np.array([0.0, -0.4]) + np.array([np.cos(q2) * -0.03 + np.sin(q2) * 0.05,
                                                                    np.sin(q2) * -0.03 - np.cos(q2) * 0.05])
                                  - np.array([-0.03, -0.1]))
        assert lengths[2] >= straight - 1e-12  # a wrap only lengthens the path


@pytest.mark.parametrize("change, key, message", [
    (("muscles", "flexor", "path", 1, "body"), "muscles.flexor.path[1].body", "did you mean 'upper'"),
    (("muscles", "flexor", "max_isometric_force"), "muscles.flexor.max_isometric_force", "missing required key"),
    (("muscles", "extensor", "wraps", 0, "wrap_object"), "muscles.extensor.wraps[0].wrap_object",
     "did you mean 'elbow_cyl'"),
    (("muscles", "switch", "path", 1, "coordinate"), "muscles.switch.path[1].coordinate",
     "unknown coordinate 'q3'; coordinates:"),
    (("wrap_objects", "elbow_cyl", "radius"), "wrap_objects.elbow_cyl.radius", "missing required key"),
])
def test_bad_muscle_sections_name_the_key(tmp_path, change, key, message):
    data = yaml.safe_load(yaml.safe_dump(ARM))
    node = data
    for k in change[:-1]:
        node = node[k]
    if change[-1] in ("max_isometric_force", "radius"):
        del node[change[-1]]
    else:
        node[change[-1]] = {"body": "uper", "wrap_object": "elbow_cil", "coordinate": "q3"}[change[-1]]
    path = write(tmp_path, data)
    with pytest.raises(InputError, match=re.escape(message)) as info:
        load_model(path)
    assert f"{path}: {key}" in str(info.value)


def test_yaml_muscles_drive_the_dynamics(tmp_path):
    """The YAML muscles drive the model like .osim ones: an implicit-tendon model whose muscle
    properties are the YAML's (its targets' nominal values) and whose residuals are finite."""
    from ocp.dynamics import MusculoskeletalDynamics
    from ocp.problem.spec import DynamicsOptions, MuscleOptions

    dyn = MusculoskeletalDynamics(Skeleton(load_model(write(tmp_path, ARM))),
                                  DynamicsOptions(muscles=MuscleOptions(tendon="implicit")))
    assert "muscle/flexor/pennation_angle_at_optimal" in dyn.parameter_targets()
    assert dyn.component("muscles").declare().parameter_targets["muscle/switch/max_isometric_force"] == 300.0
    x = np.array([0.2, 0.5, 0.1, -0.3, 0.3, 0.3, 0.3, 0.2, 0.2, 0.2])
    r = np.array(dyn.residual(x, np.zeros(len(dyn.algebraic_names)), np.full(len(dyn.control_names), 0.2), [])).ravel()
    assert r.shape == (2 + 3,) and np.all(np.isfinite(r))
