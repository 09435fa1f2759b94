"""models/jump/2D_jump_symmetric.osim, the 2D_gait model folded onto one leg: the committed file
is what its script generates, and a symmetric state of 2D_gait has the same dynamics in it."""
from __future__ import annotations

import importlib.util
import warnings

import numpy as np
import xml.etree.ElementTree as ET
from conftest import ROOT

from ocp.model import load_model
from ocp.model.skeleton import Skeleton
from ocp.dynamics import MusculoskeletalDynamics
from ocp.problem.spec import ActuatorSpec, DynamicsOptions, MuscleOptions

FOLDER = ROOT / "models/jump"


def _script():
    spec = importlib.util.spec_from_file_location("make_symmetric_model", FOLDER / "make_symmetric_model.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_committed_model_is_the_generated_one():
    built = _script().build()
    ET.indent(built)
    committed = ET.parse(FOLDER / "2D_jump_symmetric.osim")
    ET.indent(committed)
    assert ET.tostring(built.getroot()) == ET.tostring(committed.getroot())


def _mirror(name: str) -> str:
    """The half model's name for a 2D_gait state or control (left side → right side)."""
    return name.replace("_l/", "_r/") if "_l/" in name else (name[:-2] + "_r" if name.endswith("_l") else name)


def test_symmetric_states_of_2d_gait_have_the_same_dynamics_in_the_half_model():
    opts = DynamicsOptions(mode="explicit", actuators=(ActuatorSpec("lumbar", 150.0),),
                           muscles=MuscleOptions(tendon="implicit"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = MusculoskeletalDynamics(Skeleton(load_model(ROOT / "models/opensim/2D_gait.osim")), opts)
        half = MusculoskeletalDynamics(Skeleton(load_model(FOLDER / "2D_jump_symmetric.osim")), opts)
    assert len(half.state_names) == 32 and len(half.control_names) == 19
    rng = np.random.default_rng(3)
    for _ in range(4):   # feet in the ground, above it, moving: every contact regime
        x = {n: (rng.uniform(-0.5, 0.5) if n.startswith("/q/") else rng.uniform(-2, 2) if n.startswith("/qdot/")
                 else rng.uniform(0.05, 0.9)) for n in half.state_names}
        x["/q/pelvis_ty"] = rng.uniform(0.85, 0.95)
        u = {n: rng.uniform(0, 1) if n.endswith("excitation") else rng.uniform(-1, 1) for n in half.control_names}
        xh, uh = np.array([x[n] for n in half.state_names]), np.array([u[n] for n in half.control_names])
        xf = np.array([x[_mirror(n)] for n in full.state_names])
        uf = np.array([u[_mirror(n)] for n in full.control_names])
        dh = np.array(half.dynamics(xh, [], uh, [])).ravel()
        df = dict(zip(full.state_names, np.array(full.dynamics(xf, [], uf, [])).ravel()))
        np.testing.assert_allclose(dh, [df[n] for n in half.state_names], rtol=1e-10, atol=1e-9)
        for out in ("contact_force", "com_velocity"):   # both feet's force; the CoM moves alike
            np.testing.assert_allclose(np.array(half.output(out)(xh, [], uh, [])).ravel(),
                                       np.array(full.output(out)(xf, [], uf, [])).ravel(), rtol=1e-10, atol=1e-9)
        com = [np.array(m.output("com_position")(x_, [], u_, [])).ravel() for m, x_, u_ in ((half, xh, uh), (full, xf, uf))]
        np.testing.assert_allclose(com[0][:2], com[1][:2], rtol=1e-12, atol=1e-12)   # in the plane of motion
