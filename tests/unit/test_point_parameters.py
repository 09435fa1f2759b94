"""Point coordinates as NLP parameters: muscle path points (``muscle/<m>/path/<point>/<x|y|z>``)
and contact spheres (``contact/<s>/location/<axis>``, ``contact/<s>/radius``, …). The symbolic
model at a parameter value equals the model rebuilt with that number, and its derivative with
respect to the parameter matches central differences of rebuilt models."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from ocp.dynamics import MusculoskeletalDynamics
from ocp.dynamics.assembly import canonical_target
from ocp.model import load_model
from ocp.model.skeleton import Skeleton
from ocp.problem.spec import DynamicsOptions, MuscleOptions, ParameterSpec

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def gait():
    return load_model(ROOT / "models/opensim/2D_gait.osim")


@pytest.fixture(scope="module")
def arm():
    return load_model(ROOT / "models/opensim/arm26.osim")


def dynamics(spec, parameters=(), include=".*"):
    return MusculoskeletalDynamics(Skeleton(spec), DynamicsOptions(
        muscles=MuscleOptions(tendon="implicit", include=include), parameters=tuple(parameters)))


def moved_point(spec, muscle, point, axis, value):
    def move(p):
        if p.name != point:
            return p
        loc = list(p.location)
        loc["xyz".index(axis)] = value
        return dataclasses.replace(p, location=tuple(loc))
    return dataclasses.replace(spec, muscles=tuple(
        dataclasses.replace(m, path_points=tuple(move(p) for p in m.path_points)) if m.name == muscle else m
        for m in spec.muscles))


def changed_sphere(spec, sphere, key, value):
    def change(s):
        if s.name != sphere:
            return s
        if key.startswith("location/"):
            loc = list(s.location)
            loc["xyz".index(key[-1])] = value
            return dataclasses.replace(s, location=tuple(loc))
        return dataclasses.replace(s, parameters={**s.parameters, key: value})
    return dataclasses.replace(spec, contact_spheres=tuple(change(s) for s in spec.contact_spheres))


def point(dyn, seed=3, lift=0.0):
    """A random grid point (x, z, u); `lift` moves the root's vertical coordinate (contact)."""
    rng = np.random.default_rng(seed)
    sk = dyn.skeleton
    n, M = sk.n_q, len(dyn.muscles.names)
    q = sk.default_q + rng.uniform(-0.2, 0.2, n)
    if lift:
        q[sk.coordinate_names.index("pelvis_ty")] = lift
    x = np.concatenate([q, rng.uniform(-1, 1, n), rng.uniform(0.1, 0.9, M),
                        rng.uniform(0.2, 0.8, len(dyn.state_names) - 2 * n - M)])
    return x, rng.uniform(-5, 5, len(dyn.algebraic_names)), rng.uniform(0.1, 0.9, len(dyn.control_names))


def heel_in_floor(dyn, sphere, depth=0.005):
    """The pelvis height that puts `sphere` `depth` (m) into the floor (y = 0) at point()'s pose."""
    x, _, _ = point(dyn, lift=1.0)
    sk = dyn.skeleton
    y = float(sk.frame_position(sphere.name)(x[:sk.n_q])[1]) - 1.0
    return sphere.parameters["radius"] - depth - y


def evaluate(dyn, p, outputs, **kw):
    x, z, u = point(dyn, **kw)
    return np.concatenate([np.array(f(x, z, u, p)).ravel()
                           for f in (dyn.dynamics, dyn.residual, *(dyn.output(o) for o in outputs))])


PATH_CASES = [  # (model fixture, muscle, point, axis): fixed and conditional points, a wrapped path
    ("gait", "soleus_r", "soleus_r-P1", "x"),
    ("gait", "gastroc_r", "med_gas_r-P2", "y"),
    ("arm", "TRIlong", "TRIlong-P1", "y"),
]


@pytest.mark.parametrize("model, muscle, name, axis", PATH_CASES)
def test_symbolic_path_point_equals_the_rebuilt_model(request, model, muscle, name, axis):
    spec = request.getfixturevalue(model)
    p0 = next(p for m in spec.muscles if m.name == muscle for p in m.path_points if p.name == name)
    nominal = p0.location["xyz".index(axis)]
    target = f"muscle/{muscle}/path/{name}/{axis}"
    symbolic = dynamics(spec, [ParameterSpec("c", target, value=nominal)])
    assert target in symbolic.parameter_targets()
    outputs = ("muscle_tendon_lengths", "muscle_forces")
    moved = nominal + 0.01
    np.testing.assert_allclose(evaluate(symbolic, [moved], outputs),
                               evaluate(dynamics(moved_point(spec, muscle, name, axis, moved)), [], outputs),
                               rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(evaluate(symbolic, [nominal], outputs), evaluate(dynamics(spec), [], outputs),
                               rtol=1e-11, atol=1e-9)


def test_derivative_with_respect_to_a_path_point_is_exact(gait):
    muscle, name, axis = "soleus_r", "soleus_r-P1", "x"
    nominal = next(p for m in gait.muscles if m.name == muscle for p in m.path_points if p.name == name).location[0]
    dyn = dynamics(gait, [ParameterSpec("c", f"muscle/{muscle}/path/{name}/{axis}", value=nominal)])
    x, z, u = point(dyn)
    p = ca.SX.sym("p")
    jac = ca.Function("j", [p], [ca.jacobian(dyn.residual(x, z, u, p), p)])
    exact = np.array(jac(nominal)).ravel()
    h = 1e-6
    plus, minus = (np.array(dynamics(moved_point(gait, muscle, name, axis, nominal + s * h)).residual(x, z, u, []))
                   .ravel() for s in (1, -1))
    fd = (plus - minus) / (2 * h)
    assert np.abs(exact).max() > 1.0  # the soleus origin moves the ankle moment and its equilibrium
    np.testing.assert_allclose(exact, fd, rtol=1e-5, atol=1e-4 * np.abs(fd).max())


@pytest.mark.parametrize("key, delta", [("location/y", 0.005), ("location/x", -0.01), ("radius", 0.004),
                                        ("stiffness", 2e5), ("static_friction", 0.1)])
def test_symbolic_contact_sphere_equals_the_rebuilt_model(gait, key, delta):
    sphere = "contactHeel_r"
    target = f"contact/{sphere}/{key}"
    sp = next(s for s in gait.contact_spheres if s.name == sphere)
    nominal = sp.location["xyz".index(key[-1])] if key.startswith("location/") else sp.parameters[key]
    include = "soleus_r"
    symbolic = dynamics(gait, [ParameterSpec("c", target, value=nominal)], include=include)
    outputs = ("contact_force", f"contact/{sphere}/force")
    kw = {"lift": heel_in_floor(symbolic, sp)}
    rebuilt = evaluate(dynamics(changed_sphere(gait, sphere, key, nominal + delta), include=include), [], outputs,
                       **kw)
    assert abs(rebuilt[-3:]).max() > 1.0, "the heel must be in contact for this test to mean anything"
    np.testing.assert_allclose(evaluate(symbolic, [nominal + delta], outputs, **kw), rebuilt, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(evaluate(symbolic, [nominal], outputs, **kw),
                               evaluate(dynamics(gait, include=include), [], outputs, **kw), rtol=1e-10, atol=1e-8)


def test_path_forms_of_point_targets():
    assert canonical_target("model.muscles.vasti_r.path.vas_int_r-P2.x") == "muscle/vasti_r/path/vas_int_r-P2/x"
    assert canonical_target("model.contact.spheres.contactHeel_r.location.y") == "contact/contactHeel_r/location/y"
    assert canonical_target("model.contact.spheres.contactHeel_r.radius") == "contact/contactHeel_r/radius"


def test_moving_points_and_polynomial_paths_offer_no_point_targets(gait):
    targets = dynamics(gait).parameter_targets()
    assert "muscle/rect_fem_r/path/rect_fem_r-P2/x" in targets      # conditional
    assert not any("rect_fem_r-P3" in t for t in targets)           # moving: its location is a function of q
    poly = MusculoskeletalDynamics(Skeleton(gait), DynamicsOptions(muscles=MuscleOptions(
        tendon="implicit", include="soleus_r", paths="polynomial")))
    assert not any("/path/" in t for t in poly.parameter_targets())


def test_joint_reactions_refuse_path_point_parameters(gait):
    dyn = dynamics(gait, [ParameterSpec("c", "muscle/soleus_r/path/soleus_r-P1/x", value=0.0)], include="soleus_r")
    dyn.dynamics  # assemble
    with pytest.raises(KeyError, match="path point parameters"):
        dyn.output("joint_reaction/ankle_r/force")
