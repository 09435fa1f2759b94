"""Smooth sphere–half-space contact against OpenSim 4.6's SmoothSphereHalfSpaceForce.

OpenSim runs in a subprocess: the opensim wheel bundles its own libcasadi with the same
soname (libcasadi.so.3.7) as the casadi wheel, so the two cannot be imported in one process
(whichever comes second fails with an undefined symbol).
"""

from __future__ import annotations

import textwrap

import casadi as ca
import numpy as np
import pytest
from ocp.model import contact
from ocp.model.contact import (
    SmoothContactParameters,
    contact_function,
    half_space_normal_from_frame,
    smooth_saturation,
    sphere_half_space_force,
)
from opensim_oracle import opensim_json

RADIUS = 0.04  # m
SPHERE_LOCATION = [0.05, -0.03, 0.02]  # m, in the body frame
FLOOR_LOCATION = [0.3, 0.01, -0.2]  # m, in ground
FLOOR_ORIENTATION = [0.0, 0.0, -1.5707963267948966]  # rad, body-fixed XYZ, as in 2D_gait.osim

# Non-default parameters, with mu_s != mu_d so that the Stribeck term is exercised.
PARAMS = SmoothContactParameters(
    radius=RADIUS,
    stiffness=2.5e6,
    dissipation=1.5,
    static_friction=0.9,
    dynamic_friction=0.6,
    viscous_friction=0.3,
    transition_velocity=0.15,
    constant_contact_force=2e-5,
    hertz_smoothing=250.0,
    hunt_crossley_smoothing=40.0,
)
GAIT_PARAMS = SmoothContactParameters(  # contactHeel_r of 2D_gait.osim
    radius=0.035,
    stiffness=3067776.0,
    dissipation=2.0,
    static_friction=0.8,
    dynamic_friction=0.8,
    viscous_friction=0.5,
    transition_velocity=0.2,
)
OPENSIM_PROPERTIES = [
    "stiffness",
    "dissipation",
    "static_friction",
    "dynamic_friction",
    "viscous_friction",
    "transition_velocity",
    "constant_contact_force",
    "hertz_smoothing",
    "hunt_crossley_smoothing",
]

# Reads a JSON list of cases on stdin, writes the OpenSim results as JSON on stdout. Each
# state gives the body rotation coordinates, its angular velocity, the sphere centre and
# the slip velocity wanted at the contact point; the body's translation and linear speed
# are solved for, and every kinematic quantity is read back from OpenSim.
OPENSIM_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    import opensim as osim

    PROPERTIES = %(properties)r

    def vec(v):
        return np.array([v.get(i) for i in range(3)])

    def run_case(case):
        model = osim.Model()
        body = osim.Body("body", 2.0, osim.Vec3(0.01, 0.02, -0.01), osim.Inertia(0.01, 0.02, 0.03))
        model.addBody(body)
        model.addJoint(osim.FreeJoint("free", model.getGround(), body))
        sphere = osim.ContactSphere(case["radius"], osim.Vec3(*case["sphere_location"]), body, "sphere")
        floor = osim.ContactHalfSpace(osim.Vec3(*case["floor_location"]),
                                      osim.Vec3(*case["floor_orientation"]), model.getGround(), "floor")
        model.addContactGeometry(sphere)
        model.addContactGeometry(floor)
        force = osim.SmoothSphereHalfSpaceForce("contact", sphere, floor)
        for name in PROPERTIES:
            getattr(force, "set_" + name)(case["params"][name])
        model.addForce(force)
        state = model.initSystem()
        coords = model.getCoordinateSet()  # rotations (0-2), translations (3-5)
        labels = force.getRecordLabels()

        model.realizePosition(state)
        frame = floor.getFrame().getTransformInGround(state)
        offset = floor.getTransform()  # keep the Transforms alive while reading their parts
        rot_frame, rot_floor = (np.array([[r.get(i, j) for j in range(3)] for i in range(3)])
                                for r in (frame.R(), offset.R()))
        floor_rotation = rot_frame @ rot_floor
        floor_origin = vec(frame.p()) + rot_frame @ vec(offset.p())
        normal = floor_rotation[:, 0]

        results = []
        for s in case["states"]:
            for i in range(3):
                coords.get(i).setValue(state, s["rotation"][i], False)
                coords.get(i).setSpeedValue(state, s["angular_velocity"][i])
                coords.get(i + 3).setValue(state, 0.0, False)
                coords.get(i + 3).setSpeedValue(state, 0.0)
            model.realizePosition(state)
            center0 = vec(sphere.getFrame().findStationLocationInGround(state, sphere.get_location()))
            for i in range(3):
                coords.get(i + 3).setValue(state, s["center"][i] - center0[i], False)
            model.realizePosition(state)
            center = np.array(s["center"])
            delta = (center - floor_origin) @ normal + case["radius"]
            point = center + (case["radius"] - delta / 2) * normal
            origin = vec(body.getPositionInGround(state))
            v_origin = np.array(s["slip_velocity"]) - np.cross(s["angular_velocity"], point - origin)
            for i in range(3):
                coords.get(i + 3).setSpeedValue(state, v_origin[i])
            model.realizeDynamics(state)
            values = force.getRecordValues(state)
            results.append({
                "center": vec(sphere.getFrame().findStationLocationInGround(state, sphere.get_location())).tolist(),
                "center_velocity": vec(sphere.getFrame().findStationVelocityInGround(state, sphere.get_location())).tolist(),
                "angular_velocity": vec(body.getAngularVelocityInGround(state)).tolist(),
                "body_origin": vec(body.getPositionInGround(state)).tolist(),
                "record": {labels.get(i): values.get(i) for i in range(values.getSize())},
            })
        return {"floor_rotation": floor_rotation.tolist(), "floor_origin": floor_origin.tolist(), "states": results}

    default = osim.SmoothSphereHalfSpaceForce()
    out = {"version": osim.__version__,
           "defaults": {name: getattr(default, "get_" + name)() for name in PROPERTIES},
           "cases": [run_case(case) for case in json.load(sys.stdin)]}
    json.dump(out, sys.stdout)
    """
    % {"properties": OPENSIM_PROPERTIES}
)


def _state(rng, kind: str, transition_velocity: float) -> dict:
    """A random sphere state of the given kind (geometry for RADIUS and the floor above)."""
    indentation = rng.uniform(-0.03, -1e-4) if kind == "airborne" else rng.uniform(0.0, 4e-3)  # m
    v_rel = {"sliding": rng.uniform(2.0, 15.0), "sticking": rng.uniform(0.0, 0.25),
             "transition": rng.uniform(0.3, 1.7), "airborne": rng.uniform(2.0, 10.0)}[kind]
    heading = rng.uniform(0, 2 * np.pi)
    v_tangent = v_rel * transition_velocity * np.array([np.cos(heading), 0.0, np.sin(heading)])
    v_normal = rng.uniform(-0.4, 0.3)  # m/s along -y, i.e. positive when approaching the floor
    height = FLOOR_LOCATION[1] + RADIUS - indentation
    return {
        "kind": kind,
        "rotation": rng.uniform(-0.6, 0.6, 3).tolist(),
        "angular_velocity": rng.uniform(-5, 5, 3).tolist() if rng.uniform() < 0.5 else [0.0, 0.0, 0.0],
        "center": [rng.uniform(-1, 1), height, rng.uniform(-1, 1)],
        "slip_velocity": (v_tangent + np.array([0.0, -v_normal, 0.0])).tolist(),
    }


def _case(params: SmoothContactParameters, states: list[dict]) -> dict:
    return {
        "radius": params.radius,
        "sphere_location": SPHERE_LOCATION,
        "floor_location": FLOOR_LOCATION,
        "floor_orientation": FLOOR_ORIENTATION,
        "params": {name: getattr(params, name) for name in OPENSIM_PROPERTIES},
        "states": states,
    }


def _sweep_states(params: SmoothContactParameters) -> list[dict]:
    """Slip speeds from 0 to 3 transition velocities at 2 mm indentation, no normal motion."""
    return [
        {"kind": "sweep", "rotation": [0.1, -0.2, 0.3], "angular_velocity": [0.0, 0.0, 0.0],
         "center": [0.0, FLOOR_LOCATION[1] + params.radius - 2e-3, 0.0],
         "slip_velocity": [v_rel * params.transition_velocity, 0.0, 0.0]}
        for v_rel in np.linspace(0.0, 3.0, 301)
    ]


@pytest.fixture(scope="module")
def reference() -> dict:
    """States and OpenSim results: 20 random states, OpenSim defaults, two slip sweeps."""
    rng = np.random.default_rng(20190624)
    kinds = ["sliding"] * 8 + ["sticking"] * 4 + ["transition"] * 4 + ["airborne"] * 4
    random_states = [_state(rng, kind, PARAMS.transition_velocity) for kind in kinds]
    default_params = SmoothContactParameters(radius=RADIUS)
    default_states = [_state(rng, kind, default_params.transition_velocity)
                      for kind in ["sliding", "sticking", "sliding", "airborne"]]
    cases = {
        "random": (PARAMS, random_states),
        "defaults": (default_params, default_states),
        "sweep": (PARAMS, _sweep_states(PARAMS)),
        "sweep_gait": (GAIT_PARAMS, _sweep_states(GAIT_PARAMS)),
    }
    out = opensim_json(OPENSIM_SCRIPT, [_case(p, s) for p, s in cases.values()])
    out["cases"] = {
        name: dict(result, params=p, inputs=s)
        for (name, (p, s)), result in zip(cases.items(), out["cases"])
    }
    return out


def _opensim_wrench(result: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(force on sphere, its torque about the body origin, force and torque on the floor)."""
    record = result["record"]
    get = lambda body, what: np.array([record[f"contact.{body}.{what}.{a}"] for a in "XYZ"])
    return get("Sphere", "force"), get("Sphere", "torque"), get("HalfSpace", "force"), get("HalfSpace", "torque")


def _sinew(params: SmoothContactParameters, case: dict, result: dict) -> tuple[np.ndarray, np.ndarray]:
    normal = half_space_normal_from_frame(np.array(case["floor_rotation"]))
    return sphere_half_space_force(params, result["center"], result["center_velocity"],
                                   case["floor_origin"], normal,
                                   angular_velocity=result["angular_velocity"])


def test_defaults_are_opensim_defaults(reference):
    assert reference["version"].startswith("4.6")
    for name, value in reference["defaults"].items():
        assert getattr(SmoothContactParameters(radius=1.0), name) == value, name


def test_half_space_normal_is_x_axis_of_frame(reference):
    case = reference["cases"]["random"]
    normal = half_space_normal_from_frame(np.array(case["floor_rotation"]))
    np.testing.assert_allclose(normal, [0.0, -1.0, 0.0], atol=1e-12)
    symbolic = half_space_normal_from_frame(ca.DM(case["floor_rotation"]))
    np.testing.assert_allclose(np.asarray(symbolic).ravel(), normal, atol=0)


@pytest.mark.parametrize("name", ["random", "defaults"])
def test_matches_opensim_where_smoothing_is_inactive(reference, name):
    """Force and application point (via the moments about both bodies' origins), 1e-6 relative.

    OpenSim applies no pure torque: its "torque" records are the moments of the contact
    force about the sphere body's origin and about ground's origin.
    """
    case = reference["cases"][name]
    params = case["params"]
    checked = 0
    for inputs, result in zip(case["inputs"], case["states"]):
        if inputs["kind"] == "transition":
            continue
        force_os, torque_os, floor_force_os, floor_torque_os = _opensim_wrench(result)
        force, point = _sinew(params, case, result)
        scale = np.linalg.norm(force_os)
        np.testing.assert_allclose(force, force_os, rtol=0, atol=1e-6 * scale + 1e-15)
        np.testing.assert_allclose(floor_force_os, -force_os, rtol=0, atol=1e-12 * scale)
        lever = point - np.array(result["body_origin"])
        np.testing.assert_allclose(np.cross(lever, force), torque_os, rtol=0, atol=1e-6 * scale * np.linalg.norm(lever))
        np.testing.assert_allclose(np.cross(point, -force), floor_torque_os, rtol=0,
                                   atol=1e-6 * scale * np.linalg.norm(point))
        checked += 1
    assert checked >= 4


def test_states_cover_contact_regimes(reference):
    case = reference["cases"]["random"]
    normal = np.array([0.0, -1.0, 0.0])
    indentation = [(np.array(r["center"]) - case["floor_origin"]) @ normal + RADIUS for r in case["states"]]
    forces = [np.linalg.norm(_opensim_wrench(r)[0]) for r in case["states"]]
    assert min(indentation) < -1e-4 and max(indentation) > 2e-3
    assert max(forces) > 100.0 and min(forces) < 1.0
    assert any(np.any(np.array(s["angular_velocity"]) != 0) for s in case["inputs"])


def test_casadi_function_matches_opensim(reference):
    """The 4-input Function is exact for omega = 0; the 5-input one for any omega."""
    case = reference["cases"]["random"]
    normal = half_space_normal_from_frame(np.array(case["floor_rotation"]))
    f4 = contact_function(PARAMS)
    f5 = contact_function(PARAMS, angular_velocity_input=True)
    n_still = 0
    for inputs, result in zip(case["inputs"], case["states"]):
        if inputs["kind"] == "transition":
            continue
        force_os = _opensim_wrench(result)[0]
        args = [result["center"], result["center_velocity"], case["floor_origin"], normal]
        scale = np.linalg.norm(force_os)
        np.testing.assert_allclose(np.asarray(f5(*args, result["angular_velocity"])[0]).ravel(), force_os,
                                   rtol=0, atol=1e-6 * scale)
        force4 = np.asarray(f4(*args)[0]).ravel()
        if not np.any(inputs["angular_velocity"]):
            np.testing.assert_allclose(force4, force_os, rtol=0, atol=1e-6 * scale)
            n_still += 1
        else:  # omega x (p - c) changes the slip velocity: ignoring it is a real error
            assert np.linalg.norm(force4 - force_os) > 1e-2 * scale
    assert n_still >= 3


def _transition_error(case: dict) -> tuple[float, float]:
    """Max |F_sinew - F_opensim| relative to |F_opensim| and to the friction scale f_n mu."""
    p = case["params"]
    rel_total, rel_friction = 0.0, 0.0
    for inputs, result in zip(case["inputs"], case["states"]):
        force_os = _opensim_wrench(result)[0]
        force, _ = _sinew(p, case, result)
        f_normal = force_os[1]  # the floor normal is -y, so the normal force on the sphere is +y
        v_tangent = np.array(inputs["slip_velocity"])[[0, 2]]
        v_rel = np.sqrt(v_tangent @ v_tangent + p.constant_contact_force) / p.transition_velocity
        mu = p.dynamic_friction + 2 * (p.static_friction - p.dynamic_friction) / (1 + v_rel**2)
        rel_total = max(rel_total, np.linalg.norm(force - force_os) / np.linalg.norm(force_os))
        rel_friction = max(rel_friction, np.linalg.norm(force - force_os) / (f_normal * mu))
    return rel_total, rel_friction


def test_difference_in_transition_is_bounded(reference, record_property):
    """Near v_slip = v_trans the smooth saturation differs by at most 0.1392 / b_f of mu f_n."""
    bound = 0.13924 / PARAMS.transition_smoothing
    for name in ["random", "sweep", "sweep_gait"]:
        case = reference["cases"][name]
        rel_total, rel_friction = _transition_error(case)
        record_property(f"{name}_max_rel_force_diff", rel_total)
        record_property(f"{name}_max_diff_over_mu_fn", rel_friction)
        print(f"{name}: max |dF|/|F| = {rel_total:.3e}, max |dF|/(mu f_n) = {rel_friction:.3e}")
        assert rel_friction <= bound
    # The sweeps do reach the bound: the difference is quantified, not hidden.
    assert _transition_error(reference["cases"]["sweep_gait"])[1] > 0.95 * bound


def test_smooth_saturation_error_bounds():
    x = np.linspace(-1.0, 5.0, 600001)
    for b in [5.0, 10.0, 40.0]:
        err = smooth_saturation(x, b) - np.minimum(x, 1.0)
        assert np.max(np.abs(err)) <= 0.13924 / b
        assert np.all(np.abs(err) <= np.abs(x - 1) * np.exp(-2 * b * np.abs(x - 1)) + 1e-15)
    assert smooth_saturation(1.0, 10.0) == 1.0


def _derivatives(function: ca.Function):
    """Function of the stacked inputs x giving d force / dx (3, 12) and d2 force_i / dx2 (3, 12, 12)."""
    x = ca.SX.sym("x", 3 * function.n_in())
    force = function(*ca.vertsplit(x, 3))[0]
    hessians = ca.vertcat(*[ca.hessian(force[i], x)[0] for i in range(3)])
    f = ca.Function("derivatives", [x], [ca.jacobian(force, x), hessians])
    return lambda x0: tuple(np.asarray(m).reshape(shape) for m, shape in zip(f(x0), [(3, 12), (3, 12, 12)]))


def _slip_input(v_rel: float, transition_velocity: float) -> np.ndarray:
    """Inputs with 2 mm indentation, slip speed v_rel * v_trans at 30 deg, approaching at 5 cm/s."""
    heading = np.deg2rad(30.0)
    v = v_rel * transition_velocity * np.array([np.cos(heading), 0.0, np.sin(heading)])
    return np.concatenate([[0.1, RADIUS - 2e-3, 0.2], v + [0.0, -0.05, 0.0], [0, 0, 0], [0, -1, 0]])


def test_hessian_finite_and_continuous_across_transition_velocity(monkeypatch):
    # OpenSim's v_rel = sqrt(|v_t|^2 + c_f) / v_trans is 1 at |v_t| = sqrt(v_trans^2 - c_f)
    vt = PARAMS.transition_velocity
    at_one = np.sqrt(vt**2 - PARAMS.constant_contact_force) / vt
    vel = slice(3, 6)  # the center_velocity inputs

    smooth = _derivatives(contact_function(PARAMS))
    for h in [1e-3, 1e-6]:
        jac_lo, hess_lo = smooth(_slip_input(at_one - h, vt))
        jac_hi, hess_hi = smooth(_slip_input(at_one + h, vt))
        assert np.all(np.isfinite(hess_lo)) and np.all(np.isfinite(hess_hi))
        # Third derivatives are bounded, so the change across v_trans shrinks like the step.
        hess_v_lo, hess_v_hi = hess_lo[:, vel, vel], hess_hi[:, vel, vel]
        assert np.max(np.abs(hess_v_hi - hess_v_lo)) <= 100 * h * np.max(np.abs(hess_v_lo))
        assert np.max(np.abs(hess_hi - hess_lo)) <= 100 * h * np.max(np.abs(hess_lo))
        assert np.max(np.abs(jac_hi - jac_lo)[:, vel]) <= 100 * h * np.max(np.abs(jac_lo[:, vel]))

    # With OpenSim's min() the Jacobian jumps there: the check above would see the kink.
    monkeypatch.setattr(contact, "smooth_saturation", lambda x, b: ca.fmin(x, 1))
    kinked = _derivatives(contact_function(PARAMS))
    jac_lo, jac_hi = kinked(_slip_input(at_one - 1e-6, vt))[0], kinked(_slip_input(at_one + 1e-6, vt))[0]
    assert np.max(np.abs(jac_hi - jac_lo)[:, vel]) > 0.1 * np.max(np.abs(jac_lo[:, vel]))


def test_numeric_and_symbolic_paths_agree():
    x = _slip_input(0.8, PARAMS.transition_velocity)
    c, v, o, n = np.split(x, 4)
    w = np.array([1.0, -2.0, 3.0])
    force, point = sphere_half_space_force(PARAMS, c, v, o, n, angular_velocity=w)
    assert force.shape == (3,) and point.shape == (3,)
    out = contact_function(PARAMS, angular_velocity_input=True)(c, v, o, n, w)
    np.testing.assert_allclose(np.asarray(out[0]).ravel(), force, rtol=1e-14, atol=0)
    np.testing.assert_allclose(np.asarray(out[1]).ravel(), point, rtol=1e-14, atol=0)
    np.testing.assert_allclose(point, c + (RADIUS - 1e-3) * n, rtol=1e-14)  # midway at 2 mm indentation
    # A moving half-space: only the relative velocity matters.
    vh = np.array([0.3, 0.0, -0.1])
    moved, _ = sphere_half_space_force(PARAMS, c, v + vh, o, n, plane_velocity=vh, angular_velocity=w)
    np.testing.assert_allclose(moved, force, rtol=1e-12)
    # An unnormalised normal gives the same result.
    scaled, _ = sphere_half_space_force(PARAMS, c, v, o, 3 * n, angular_velocity=w)
    np.testing.assert_allclose(scaled, force, rtol=1e-12)
    mx = sphere_half_space_force(PARAMS, ca.MX.sym("c", 3), v, o, n)[0]
    assert isinstance(mx, ca.MX) and mx.shape == (3, 1)


def test_invalid_parameters_raise():
    with pytest.raises(ValueError, match="radius"):
        SmoothContactParameters(radius=0.0)
    with pytest.raises(ValueError, match="stiffness"):
        SmoothContactParameters(radius=0.01, stiffness=-1.0)
    with pytest.raises(ValueError, match="constant_contact_force"):
        SmoothContactParameters(radius=0.01, constant_contact_force=0.0)


def test_model_contact_forces_enter_dynamics_as_body_wrenches():
    """leg3 standing on its contact spheres: forces push up when a sphere indents the floor,
    and their wrench in inverse dynamics equals -Jᵀ f at the contact points."""
    from pathlib import Path

    import numpy as np
    from ocp.model import load_model
    from ocp.model.contact import contact_forces_function
    from ocp.model.skeleton import Skeleton

    sk = Skeleton(load_model(Path(__file__).resolve().parents[2] / "models/leg3/model.yaml"))
    contact = contact_forces_function(sk)
    q = sk.default_q.copy()
    heel_y = float(sk.frame_position("heel_sphere")(q)[1])
    q[sk.coordinate_names.index("pelvis_ty")] -= heel_y - 0.025 + 0.002  # 2 mm indentation
    v = np.zeros(sk.n_q)
    force, point, wrench = (np.array(x) for x in contact(q, v))
    assert force.shape == (3, 2)
    assert force[1, 0] > 10.0 and force[1, 1] > 10.0  # both spheres pushed up (y), > 10 N
    assert abs(point[1, 0]) < 0.002  # contact point within the indentation of the floor plane
    tau_w = np.array(sk.inverse_dynamics(q, v, 0 * v, wrench) - sk.inverse_dynamics(q, v, 0 * v, 0)).ravel()
    expected = np.zeros(sk.n_q)
    for k in range(2):
        body_point = np.array(sk.frame_position("foot")(q)).ravel()
        J = np.array(sk.frame_jacobian("foot")(q))
        r = point[:, k] - body_point
        J_point = J[:3] - np.cross(r, J[3:].T).T  # velocity of the material point at the contact
        expected -= J_point.T @ force[:, k]
    assert np.allclose(tau_w, expected, atol=1e-9 * (1 + np.abs(expected).max()))
