"""Joint reaction forces (ocp/model/joint_loads.py, docs/joint_loads.md).

Checked against statics by hand, Pinocchio's RNEA (the spatial force each joint transmits),
OpenSim 4.6's ``Joint::calcReactionOnChildExpressedInGround`` (muscles with overridden
tensions, contact, the lumbar actuator) and the virtual work of the muscle forces (the moment
about a hinge axis equals the muscles' generalized force), which covers wrapped segments.
"""
from __future__ import annotations

import textwrap
import warnings

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT, skeleton_of
from opensim_oracle import needs_opensim, opensim_json

from ocp.model.joint_loads import joint_reaction_function, subtree_bodies
from ocp.model.paths import MusclePaths

GAIT = ROOT / "models" / "opensim" / "2D_gait.osim"
LEG3 = ROOT / "models" / "leg3" / "model.yaml"
ARM26 = ROOT / "models" / "opensim" / "arm26.osim"
GAIT_JOINTS = ["hip_r", "knee_r", "ankle_r", "subtalar_r", "hip_l", "knee_l", "mtp_l", "lumbar", "groundPelvis"]


@pytest.fixture(scope="module")
def gait():
    sk = skeleton_of(GAIT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        paths = MusclePaths(sk)
    return sk, paths, joint_reaction_function(sk, paths, GAIT_JOINTS)


def _no_wrench(sk):
    return np.zeros((6, len(sk.body_names)))


def test_subtree_includes_welded_bodies():
    sk = skeleton_of(GAIT)
    assert subtree_bodies(sk.spec, "hip_r") == ("femur_r", "tibia_r", "talus_r", "calcn_r", "toes_r")
    assert subtree_bodies(sk.spec, "subtalar_r") == ("calcn_r", "toes_r")
    with pytest.raises(KeyError, match="did you mean 'hip_r'"):
        subtree_bodies(sk.spec, "hip_rr")


def test_statics_reaction_is_weight_of_subtree():
    """At rest, no contact: each joint carries the weight of the bodies below it, and its moment
    about the joint centre is that of their weights."""
    sk = skeleton_of(LEG3)
    joints = ["ground_pelvis", "hip", "knee", "ankle"]
    f = joint_reaction_function(sk, None, joints)
    q = sk.default_q + np.array([0.1, 0.2, 0.0, 0.4, -0.6, 0.2])
    z = np.zeros(sk.n_q)
    F, M = (np.array(x) for x in f(q, z, z, np.zeros(0), _no_wrench(sk)))
    g = np.array(sk.spec.gravity)
    masses = {b.name: b.mass for b in sk.spec.bodies}
    for k, joint in enumerate(joints):
        below = subtree_bodies(sk.spec, joint)
        np.testing.assert_allclose(F[:, k], -sum(masses[b] for b in below) * g, atol=1e-12)
        jspec = next(j for j in sk.spec.joints if j.name == joint)
        c = np.array(sk.body_point_position(jspec.child)(q, jspec.child_frame.translation)).ravel()
        moment = sum(np.cross(np.array(sk.body_point_position(b.name)(q, b.com)).ravel() - c, -b.mass * g)
                     for b in sk.spec.bodies if b.name in below)
        np.testing.assert_allclose(M[:, k], moment, atol=1e-12)
    assert F[1, 0] == pytest.approx(sk.spec.total_mass * 9.80665, rel=1e-14)


def test_root_reaction_is_newton_for_the_whole_body():
    """Root joint: F = m_total (a_com - g) - Σ contact forces, with a_com from the centre-of-mass
    velocity function (a separate route) and the model's own contact forces."""
    from ocp.model.contact import contact_forces_function

    sk = skeleton_of(LEG3)
    f = joint_reaction_function(sk, None, ["ground_pelvis"])
    rng = np.random.default_rng(3)
    q = sk.default_q + rng.uniform(-0.3, 0.3, sk.n_q)
    lowest = min(float(sk.frame_position(sp.name)(q)[1]) - sp.parameters["radius"] for sp in sk.spec.contact_spheres)
    q[2] -= lowest + 0.005  # the lowest sphere 5 mm into the floor (y = 0)
    v, a = rng.uniform(-0.1, 0.1, sk.n_q), rng.uniform(-10, 10, sk.n_q)  # slow: the contact stays loaded
    forces, _, W = contact_forces_function(sk)(q, v)
    assert np.abs(np.array(forces)).max() > 1.0
    qs, vs, as_ = (ca.SX.sym(s, sk.n_q) for s in "qva")
    vc = sk.center_of_mass(qs, vs)[1]
    acc = ca.Function("a_com", [qs, vs, as_], [ca.jtimes(vc, qs, vs) + ca.jtimes(vc, vs, as_)])
    expected = sk.spec.total_mass * (np.array(acc(q, v, a)).ravel() - np.array(sk.spec.gravity)) \
        - np.array(ca.sum2(forces)).ravel()
    F = np.array(f(q, v, a, np.zeros(0), W)[0]).ravel()
    np.testing.assert_allclose(F, expected, rtol=1e-12, atol=1e-10)


def test_matches_pinocchio_rnea_transmitted_force(gait):
    """Random (q, v, a) and external body wrenches: force and moment equal Pinocchio's data.f of
    the joint (parent → child, the muscle-free part), moved to ground axes and the joint centre."""
    sk, _, f = gait
    m = sk.pin_model
    data = m.createData()
    s = sk._sym
    to_full = ca.Function("full", [s["q"], s["v"], s["a"]],
                          [s["qf"], s["vf"], ca.mtimes(s["G"], s["a"]) + s["Gdot_v"]])
    rng = np.random.default_rng(7)
    n_muscles = f.size1_in(3)
    for _ in range(3):
        q = sk.default_q + rng.uniform(-0.5, 0.5, sk.n_q)
        v, a = rng.uniform(-3, 3, sk.n_q), rng.uniform(-10, 10, sk.n_q)
        W = rng.uniform(-100, 100, (6, len(sk.body_names)))
        F, M = (np.array(x) for x in f(q, v, a, np.zeros(n_muscles), W))
        qf, vf, af = (np.array(x).ravel() for x in to_full(q, v, a))
        pin.forwardKinematics(m, data, qf)
        fext = [pin.Force.Zero() for _ in range(m.njoints)]
        for b, jid in enumerate(sk._body_joint):  # ground wrenches → each joint's local frame
            fext[jid] += data.oMi[jid].actInv(pin.Force(W[:3, b], W[3:, b]))
        pin.rnea(m, data, qf, vf, af, fext)
        for k, joint in enumerate(GAIT_JOINTS):
            jids = [i for i in range(1, m.njoints) if m.names[i].startswith(f"{joint}/")]
            if not jids:  # a weld: its bodies ride on the parent's pinocchio joint
                continue
            jid = jids[-1]
            fw = data.oMi[jid].act(data.f[jid])
            c = data.oMi[jid].translation
            scale = np.abs(fw.linear).max() + 1.0
            np.testing.assert_allclose(F[:, k], fw.linear, atol=1e-12 * scale)
            np.testing.assert_allclose(M[:, k], fw.angular - np.cross(c, fw.linear), atol=1e-12 * scale)


# --------------------------------------------------------------------------------------------
# OpenSim's JointReaction: muscles with set tensions, contact, the lumbar actuator
# --------------------------------------------------------------------------------------------
OPENSIM_SCRIPT = textwrap.dedent(
    """
    import json, os, sys
    import opensim as osim

    def vec(v):
        return [v.get(i) for i in range(3)]

    req = json.load(sys.stdin)
    model = osim.Model(req["model"])
    state = model.initSystem()
    paths = {c.getName(): c.getAbsolutePathString() for c in model.getComponentsList()}
    component = lambda name: model.getComponent(paths[name])
    coords = model.getCoordinateSet()
    muscles = [osim.Muscle.safeDownCast(component(n)) for n in req["muscles"]]
    lumbar = osim.ScalarActuator.safeDownCast(component("lumbarAct"))
    out = {"version": osim.__version__, "cases": []}
    for case in req["cases"]:
        for name, value in case["q"].items():
            coords.get(name).setValue(state, value, False)
        for name, value in case["u"].items():
            coords.get(name).setSpeedValue(state, value)
        for m in muscles:  # the path applies exactly this tension
            m.overrideActuation(state, True)
            m.setOverrideActuation(state, case["tension"][m.getName()])
        lumbar.overrideActuation(state, True)
        lumbar.setOverrideActuation(state, case["lumbar_torque"])
        model.realizeAcceleration(state)
        contact = {}
        for name in req["contacts"]:
            force = osim.Force.safeDownCast(component(name))
            labels, values = force.getRecordLabels(), force.getRecordValues(state)
            contact[name] = {labels.get(i): values.get(i) for i in range(values.getSize())}
        reactions = {}
        for name in req["joints"]:
            r = model.getJointSet().get(name).calcReactionOnChildExpressedInGround(state)
            reactions[name] = {"moment": vec(r.get(0)), "force": vec(r.get(1))}
        out["cases"].append({
            "udot": {coords.get(i).getName(): coords.get(i).getAccelerationValue(state)
                     for i in range(coords.getSize())},
            "lengths": {m.getName(): m.getLength(state) for m in muscles},
            "contact": contact,
            "body_origins": {b: vec(model.getBodySet().get(b).getPositionInGround(state))
                             for b in req["contact_bodies"]},
            "reactions": reactions})
    sys.stdout.write("@@JSON@@" + json.dumps(out) + "\\n")
    sys.stdout.flush()
    os._exit(0)  # skip swig's teardown messages on stdout
    """
)
PELVIS_TY = (0.949, 0.943, 1.1)  # m: right foot 4-5 mm in the floor, then airborne


def _opensim_cases(sk, paths) -> list[dict]:
    """Poses with every ConditionalPathPoint gate saturated (knee_r in [-0.7, -0.1]: gastroc P2
    on, rect_fem P2 and vas_int P3 off; knee_l in [-2.0, -1.8]: gastroc P2 off, the other two
    on; docs/paths.md has the bands), random speeds, tensions and lumbar torque."""
    rng = np.random.default_rng(20240611)
    cases = []
    for ty in PELVIS_TY:
        q = dict(zip(sk.coordinate_names, map(float, sk.default_q)))
        q.update(pelvis_tilt=rng.uniform(-0.2, 0.1), pelvis_tx=0.3, pelvis_ty=ty, lumbar=rng.uniform(0, 0.3))
        for side in "rl":
            q[f"hip_flexion_{side}"] = rng.uniform(-0.3, 0.6)
            q[f"knee_angle_{side}"] = rng.uniform(-0.7, -0.1) if side == "r" else rng.uniform(-2.0, -1.8)
            q[f"ankle_angle_{side}"] = rng.uniform(-0.2, 0.3)
        cases.append({"q": q, "u": {c: float(rng.uniform(-2, 2)) for c in sk.coordinate_names},
                      "tension": {m: float(rng.uniform(50, 1500)) for m in paths.names},
                      "lumbar_torque": float(rng.uniform(-30, 30))})
    return cases


@needs_opensim
def test_matches_opensim_joint_reaction(gait, record_property):
    """At OpenSim's q, u, udot, tensions and contact forces, force and moment agree to 1e-9."""
    sk, paths, f = gait
    cases = _opensim_cases(sk, paths)
    spheres = sk.spec.contact_spheres
    out = opensim_json(OPENSIM_SCRIPT, {
        "model": str(GAIT), "muscles": list(paths.names), "cases": cases, "joints": GAIT_JOINTS,
        "contacts": [s.name for s in spheres], "contact_bodies": sorted({s.body for s in spheres})})
    worst, contact_seen = 0.0, 0.0
    for case, res in zip(cases, out["cases"]):
        q, v, a = (np.array([d[c] for c in sk.coordinate_names]) for d in (case["q"], case["u"], res["udot"]))
        T = np.array([case["tension"][m] for m in paths.names])
        L = np.array([res["lengths"][m] for m in paths.names])
        np.testing.assert_allclose(np.array(paths.lengths(q)).ravel(), L, atol=1e-12)  # gates saturated
        W = _no_wrench(sk)
        for s in spheres:  # OpenSim's sphere force and its moment about the sphere's body origin
            rec = res["contact"][s.name]
            force = np.array([rec[f"{s.name}.Sphere.force.{x}"] for x in "XYZ"])
            torque = np.array([rec[f"{s.name}.Sphere.torque.{x}"] for x in "XYZ"])
            origin = np.array(res["body_origins"][s.body])
            W[:, sk.body_names.index(s.body)] += np.concatenate([force, np.cross(origin, force) + torque])
            contact_seen = max(contact_seen, float(np.abs(force).max()))
        F, M = (np.array(x) for x in f(q, v, a, T, W))
        for k, joint in enumerate(GAIT_JOINTS):
            ref = res["reactions"][joint]
            scale = max(np.abs(ref["force"]).max(), 1.0)
            err = max(np.abs(F[:, k] - ref["force"]).max(), np.abs(M[:, k] - ref["moment"]).max()) / scale
            assert err < 1e-9, (joint, F[:, k], ref)
            worst = max(worst, err)
    assert contact_seen > 100.0  # the stance cases do load the foot
    record_property("max_relative_error", worst)


def test_muscle_moment_about_the_hinge_is_the_generalized_muscle_force():
    """Virtual work: the muscles' part of the moment about a hinge's axis is minus their generalized
    force on its coordinate, -(Rᵀ T)_k, when no path point moves with that coordinate. arm26's
    elbow: straight and wrapped segments (TRI cylinder, BIClonghh ellipsoid) cross it."""
    cases = [(ARM26, "r_elbow", "r_elbow_flex"), (GAIT, "hip_r", "hip_flexion_r")]
    for model, joint, coordinate in cases:
        sk = skeleton_of(model)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            paths = MusclePaths(sk)
        f = joint_reaction_function(sk, paths, [joint])
        child = next(j.child for j in sk.spec.joints if j.name == joint)
        k = sk.coordinate_names.index(coordinate)
        weights = _wrap_weights(paths)
        rng = np.random.default_rng(0)
        wrapped = []
        for _ in range(5):
            q = sk.default_q + rng.uniform(-0.3, 0.3, sk.n_q)
            if model == ARM26:
                q[k] = rng.uniform(0.2, 2.0)
            T, z = rng.uniform(10, 500, paths.n_muscles), np.zeros(sk.n_q)
            dM = np.array(f(q, z, z, T, _no_wrench(sk))[1] - f(q, z, z, 0 * T, _no_wrench(sk))[1]).ravel()
            axis = np.array(sk.frame_jacobian(child)(q))[3:, k]
            generalized = np.array(paths.moment_arms(q)).T @ T
            assert axis @ dM == pytest.approx(-generalized[k], rel=1e-10, abs=1e-10)
            wrapped.append(np.array(weights(q)).ravel())
        if model == ARM26:  # the poses do wrap: tangent-point forces exercised at weight 1
            assert np.max(wrapped) == pytest.approx(1.0)


def _wrap_weights(paths) -> ca.Function:
    """q -> the wrap weights (0 straight … 1 wrapped) of the segments over one wrap object."""
    q = ca.SX.sym("q", paths.n_q)
    weights = [paths.wrapped_segment(wrap, frame, *seg["points"])[1]
               for segments in paths.segments(q) for seg in segments if len(seg["wraps"]) == 1
               for _, wrap, frame in seg["wraps"]]
    return ca.Function("wrap_weights", [q], [ca.vertcat(*weights) if weights else ca.SX(0, 1)])


def test_several_wraps_across_the_joint_raise():
    sk = skeleton_of(ARM26)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        paths = MusclePaths(sk)
    with pytest.raises(NotImplementedError, match="TRIlong"):
        joint_reaction_function(sk, paths, ["r_shoulder"])


def test_problem_outputs(gait):
    """``joint_reaction/<joint>/...`` are outputs of the dynamics model, wired to the muscle
    tendon forces, the accelerations and the contact wrench."""
    from ocp.dynamics import MusculoskeletalDynamics
    from ocp.dynamics.joint_reactions import JOINT_REACTION_EPS
    from ocp.problem.spec import DynamicsOptions, MuscleOptions

    sk, _, f = gait
    dyn = MusculoskeletalDynamics(sk, DynamicsOptions(muscles=MuscleOptions(tendon="rigid")))
    names = dyn.output_names()
    for k in ("force", "force_bw", "magnitude_bw", "moment"):
        assert f"joint_reaction/hip_r/{k}" in names
    rng = np.random.default_rng(5)
    n = sk.n_q
    x = np.concatenate([sk.default_q + rng.uniform(-0.2, 0.2, n), rng.uniform(-1, 1, n),
                        rng.uniform(0.1, 0.9, len(dyn.muscles.names))])
    x[sk.coordinate_names.index("pelvis_ty")] = 0.93
    z, u, p = rng.uniform(-5, 5, len(dyn.algebraic_names)), np.full(len(dyn.control_names), 0.3), np.zeros(0)
    out = {k: np.array(dyn.output(f"joint_reaction/hip_r/{k}")(x, z, u, p)).ravel()
           for k in ("force", "force_bw", "magnitude_bw", "moment")}
    T = np.array(dyn.output("muscle_forces")(x, z, u, p)).ravel()
    W = np.array(dyn.component("contact").function(x[:n], x[n:2 * n])[2])
    F, M = (np.array(y)[:, GAIT_JOINTS.index("hip_r")] for y in f(x[:n], x[n:2 * n], z, T, W))
    np.testing.assert_allclose(out["force"], F, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out["moment"], M, rtol=1e-12, atol=1e-9)
    bw = sk.spec.total_mass * 9.80665
    np.testing.assert_allclose(out["force_bw"], F / bw, rtol=1e-12, atol=1e-12)
    assert out["magnitude_bw"][0] == pytest.approx(np.sqrt(np.sum((F / bw) ** 2) + JOINT_REACTION_EPS**2), rel=1e-12)
    assert dyn.output("joint_reaction/knee_r/force_bw[1]").size1_out(0) == 1
    with pytest.raises(KeyError, match="did you mean 'joint_reaction/hip_r/force_bw'"):
        dyn.output("joint_reaction/hip_r/force_bww")
