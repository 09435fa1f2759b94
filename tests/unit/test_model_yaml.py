"""model.yaml: loading the shipped models and one clear error per kind of bad input."""
from __future__ import annotations

import copy
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.errors import InputError
from ocp.model import load_model, resolve_model_path
from ocp.model.load import load_model_yaml

ROOT = Path(__file__).resolve().parents[2]

BASE = {
    "name": "two_link",
    "bodies": {
        "upper": {"mass": 2.0, "com": [0, -0.2, 0], "inertia": [0.03, 0.002, 0.03]},
        "lower": {"mass": 1.0, "com": [0, -0.2, 0], "inertia": [0.01, 0.001, 0.01, 0.0, 0.0, 0.0]},
    },
    "joints": {
        "shoulder": {"type": "revolute", "parent": "ground", "child": "upper", "axis": [0, 0, 1],
                     "coordinates": [{"name": "q1", "range": [-3, 3]}]},
        "elbow": {"type": "revolute", "parent": "upper", "child": "lower", "axis": [0, 0, 1],
                  "parent_frame": {"translation": [0, -0.4, 0]}, "coordinates": ["q2"]},
    },
}


def write(tmp_path: Path, data=None, text: str | None = None) -> Path:
    path = tmp_path / "model.yaml"
    path.write_text(text if text is not None else yaml.safe_dump(data, sort_keys=False))
    return path


def modified(edit) -> dict:
    data = copy.deepcopy(BASE)
    edit(data)
    return data


def test_base_model_loads_in_tree_order(tmp_path):
    spec = load_model_yaml(write(tmp_path, BASE))
    assert [b.name for b in spec.bodies] == ["upper", "lower"]
    assert [c.name for c in spec.coordinates] == ["q1", "q2"]
    assert spec.total_mass == pytest.approx(3.0)
    assert spec.coordinates[0].range == (-3.0, 3.0)


@pytest.mark.parametrize("path", sorted((ROOT / "models").glob("*/model.yaml")), ids=lambda p: p.parent.name)
def test_shipped_yaml_models_load(path):
    spec = load_model_yaml(path)
    assert spec.bodies and spec.joints


def test_short_names_resolve():
    assert resolve_model_path("leg3").name == "model.yaml"
    assert resolve_model_path("2D_gait").name == "2D_gait.osim"
    with pytest.raises(InputError, match="did you mean 'leg3'"):
        resolve_model_path("leg4")


def test_exponent_floats_without_sign_are_numbers(tmp_path):
    text = yaml.safe_dump(BASE, sort_keys=False).replace("mass: 2.0", "mass: 2.0e0")
    assert load_model_yaml(write(tmp_path, text=text)).bodies[0].mass == 2.0


@pytest.mark.parametrize("edit, key, message", [
    (lambda d: d["bodies"]["upper"].update(mass=-1.0), "bodies.upper.mass", "expected a number >= 0.0 kg"),
    (lambda d: d["bodies"]["upper"].update(mass="2 kg"), "bodies.upper.mass", "expected a number in kg"),
    (lambda d: d["bodies"]["upper"].update(com=[0, 1]), "bodies.upper.com", "list of 3 numbers in m"),
    (lambda d: d["bodies"]["upper"].update(inertia=[0.03, -0.002, 0.03]), "bodies.upper.inertia",
     "not positive definite"),
    (lambda d: d["bodies"]["upper"].update(inertia=[0.01, 0.01, 0.05]), "bodies.upper.inertia",
     "triangle inequality"),
    (lambda d: d["bodies"]["upper"].update(masss=1.0), "bodies.upper.masss", "did you mean 'mass'"),
    (lambda d: d["joints"]["elbow"].update(parent="uper"), "joints.elbow.parent",
     "unknown body 'uper'; did you mean 'upper'"),
    (lambda d: d["joints"]["elbow"].update(type="hinge"), "joints.elbow.type", "unknown joint type 'hinge'"),
    (lambda d: d["joints"]["elbow"].update(axis=[0, 0, 0]), "joints.elbow.axis", "nonzero"),
    (lambda d: d["joints"]["elbow"].update(coordinates=["q1"]), "coordinates.q1", "duplicate name"),
    (lambda d: d["joints"]["elbow"]["coordinates"].append("q3"), "joints.elbow.coordinates",
     "has 1 coordinate"),
    (lambda d: d["joints"]["shoulder"]["coordinates"][0].update(range=[1, -1]),
     "joints.shoulder.coordinates[0].range", "exceeds upper bound"),
    (lambda d: d["joints"].pop("elbow"), "bodies.lower", "not the child of any joint"),
    (lambda d: d["joints"]["elbow"].update(child="upper"), "joints.elbow.child", "already has a parent joint"),
    (lambda d: d.update(gravity=[0, -9.81]), "gravity", "list of 3 numbers"),
    (lambda d: d.update(bodys={}), "bodys", "did you mean 'bodies'"),
    (lambda d: d.update(points={"tip": {"body": "lowr", "location": [0, 0, 0]}}), "points.tip.body",
     "did you mean 'lower'"),
    (lambda d: d["bodies"].update(ground={"mass": 1, "com": [0, 0, 0], "inertia": [1, 1, 1]}), "bodies.ground",
     "fixed world body"),
])
def test_bad_input_names_file_and_key(tmp_path, edit, key, message):
    path = write(tmp_path, modified(edit))
    with pytest.raises(InputError, match=re.escape(message)) as info:
        load_model_yaml(path)
    assert str(path) in str(info.value)
    assert key in str(info.value)


def test_cycle_is_reported(tmp_path):
    def edit(d):
        d["bodies"]["third"] = {"mass": 1.0, "com": [0, 0, 0], "inertia": [0.01, 0.01, 0.01]}
        d["joints"]["elbow"]["parent"] = "third"
        d["joints"]["loop"] = {"type": "weld", "parent": "lower", "child": "third"}
    path = write(tmp_path, modified(edit))
    with pytest.raises(InputError, match="cycle"):
        load_model_yaml(path)


def test_yaml_syntax_error_gives_line(tmp_path):
    path = write(tmp_path, text="name: x\nbodies:\n  a: {mass: 1\njoints: {}\n")
    with pytest.raises(InputError, match=r"model\.yaml:\d+:\d+: YAML syntax error"):
        load_model_yaml(path)


def test_duplicate_yaml_key_is_an_error(tmp_path):
    text = yaml.safe_dump(BASE, sort_keys=False).replace("  lower:", "  upper:", 1)
    with pytest.raises(InputError, match="duplicate key 'upper'"):
        load_model_yaml(write(tmp_path, text=text))


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_model(tmp_path / "nope.yaml")


def test_mesh_body_mass_properties(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=[0.5, 0.25, 0.125])
    box.export(tmp_path / "box.obj")
    data = modified(lambda d: d["bodies"].update(lower={"mesh": "box.obj", "density": 1000.0}))
    spec = load_model_yaml(write(tmp_path, data))
    lower = spec.bodies[1]
    m = 1000.0 * 0.5 * 0.25 * 0.125
    assert lower.mass == pytest.approx(m, rel=1e-9)
    assert np.allclose(np.diag(lower.inertia), m / 12 * np.array([0.25**2 + 0.125**2, 0.5**2 + 0.125**2,
                                                                   0.5**2 + 0.25**2]), rtol=1e-9)
