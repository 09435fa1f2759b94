"""Skeleton Functions (Pinocchio over casadi SX) against numeric Pinocchio and mechanics.

The compiled Functions are compared with numeric ``pinocchio`` on the same pinocchio.Model at
50 random states; the composed Functions of model coordinates are checked against Pinocchio
through the coordinate map, and against Lagrangian mechanics derived by CasADi AD from the
energy Functions (this also covers coupled joints).
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

N_STATES = 50
TOL = 1e-10


def _random_full(sk, rng):
    nv = sk.pin_model.nv
    return rng.uniform(-1.5, 1.5, nv), rng.normal(size=nv), rng.normal(size=nv)


def _sym(M):
    return np.triu(M) + np.triu(M, 1).T


def _local_fext(model, data, W):
    return [pin.Force.Zero()] + [data.oMi[k].actInv(pin.Force(W[:3, k - 1], W[3:, k - 1]))
                                 for k in range(1, model.njoints)]


def test_compiled_functions_match_numeric_pinocchio(shipped_skeleton):
    sk = shipped_skeleton
    m, raw = sk.pin_model, sk._raw
    d = m.createData()
    rng = np.random.default_rng(0)
    frames = [m.getFrameId(n) for n in sk.frame_names]
    for _ in range(N_STATES):
        q, v, a = _random_full(sk, rng)
        W = rng.normal(size=(6, m.njoints - 1)) * 10
        pin.forwardKinematics(m, d, q)
        fext = _local_fext(m, d, W)
        assert np.allclose(np.array(raw["rnea"](q, v, a, W)).ravel(), pin.rnea(m, d, q, v, a, fext), rtol=0, atol=TOL * 100)
        assert np.allclose(np.array(raw["rnea"](q, v, a, 0)).ravel(), pin.rnea(m, d, q, v, a), rtol=0, atol=TOL * 10)
        tau = rng.normal(size=m.nv) * 10
        assert np.allclose(np.array(raw["aba"](q, v, tau, W)).ravel(), pin.aba(m, d, q, v, tau, fext), rtol=1e-10, atol=TOL * 100)
        assert np.allclose(np.array(raw["crba"](q)), _sym(pin.crba(m, d, q)), rtol=0, atol=TOL)
        assert np.allclose(np.array(raw["nle"](q, v)).ravel(), pin.nonLinearEffects(m, d, q, v), rtol=0, atol=TOL * 10)
        assert np.allclose(np.array(raw["gravity"](q)).ravel(), pin.computeGeneralizedGravity(m, d, q), rtol=0, atol=TOL * 10)
        pos, rot, vlin, omega = (np.array(x) for x in raw["frames"](q, v))
        pin.forwardKinematics(m, d, q, v)
        pin.updateFramePlacements(m, d)
        pin.computeJointJacobians(m, d, q)
        J = np.array(raw["jacobians"](q))
        for k, fid in enumerate(frames):
            assert np.allclose(pos[:, k], d.oMf[fid].translation, atol=TOL)
            assert np.allclose(rot[:, 3 * k:3 * k + 3], d.oMf[fid].rotation, atol=TOL)
            vel = pin.getFrameVelocity(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            assert np.allclose(vlin[:, k], vel.linear, atol=TOL)
            assert np.allclose(omega[:, k], vel.angular, atol=TOL)
            Jf = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            assert np.allclose(J[:, k * m.nv:(k + 1) * m.nv], np.reshape(Jf, (6, m.nv)), atol=TOL)
        com, vcom = raw["com"](q, v)
        assert np.allclose(np.array(com).ravel(), pin.centerOfMass(m, d, q, v), atol=TOL)
        assert np.allclose(np.array(vcom).ravel(), d.vcom[0], atol=TOL)
        ke, pe = raw["energy"](q, v)
        assert float(ke) == pytest.approx(pin.computeKineticEnergy(m, d, q, v), abs=TOL)
        assert float(pe) == pytest.approx(pin.computePotentialEnergy(m, d, q), abs=TOL * 10)
        # whole-body com including bodies welded to ground (pinocchio's universe inertia)
        Y0, total = m.inertias[0], sk.spec.total_mass
        com_all = (pin.centerOfMass(m, d, q) * (total - Y0.mass) + Y0.mass * Y0.lever) / total
        qm = np.linalg.lstsq(np.array(ca.Function("G", [sk._sym["q"]], [sk._sym["G"]])(np.zeros(sk.n_q))),
                             q, rcond=None)[0] if not sk.is_coupled else None
        if qm is not None:
            assert np.allclose(np.array(sk.center_of_mass(qm, np.zeros(sk.n_q))[0]).ravel(), com_all, atol=TOL)


def test_rnea_jacobians_match_pinocchio_derivatives(shipped_skeleton):
    sk = shipped_skeleton
    m, rnea = sk.pin_model, sk._raw["rnea"]
    d = m.createData()
    q, v, a = (ca.SX.sym(s, m.nv) for s in "qva")
    tau = rnea(q, v, a, 0)
    jac = ca.Function("rnea_jacobians", [q, v, a], [ca.jacobian(tau, q), ca.jacobian(tau, v), ca.jacobian(tau, a)])
    rng = np.random.default_rng(1)
    for _ in range(N_STATES):
        qn, vn, an = _random_full(sk, rng)
        dq, dv, da = pin.computeRNEADerivatives(m, d, qn, vn, an)
        Jq, Jv, Ja = (np.array(x) for x in jac(qn, vn, an))
        dq, dv, da = (np.reshape(x, (m.nv, m.nv)) for x in (dq, dv, da))
        assert np.allclose(Jq, dq, rtol=0, atol=1e-8)
        assert np.allclose(Jv, dv, rtol=0, atol=1e-8)
        assert np.allclose(Ja, _sym(da), rtol=0, atol=1e-8)


def test_model_coordinate_functions_match_pinocchio_through_the_map(shipped_skeleton):
    """inverse/forward dynamics, mass matrix, frames, com in model coordinates (uncoupled models)."""
    sk = shipped_skeleton
    if sk.is_coupled:
        pytest.skip("coupled joints: covered by the Lagrangian and OpenSim tests")
    m = sk.pin_model
    d = m.createData()
    P = np.array(ca.Function("G", [sk._sym["q"]], [sk._sym["G"]])(np.zeros(sk.n_q)))
    rng = np.random.default_rng(2)
    nb = len(sk.body_names)
    for _ in range(N_STATES):
        q, v, a = rng.uniform(-1.5, 1.5, sk.n_q), rng.normal(size=sk.n_q), rng.normal(size=sk.n_q)
        W = rng.normal(size=(6, nb))
        qf, vf, af = P @ q, P @ v, P @ a
        Wj = np.zeros((6, m.njoints - 1))
        for b, jid in enumerate(sk._body_joint):
            if jid:
                Wj[:, jid - 1] += W[:, b]
        pin.forwardKinematics(m, d, qf)
        fext = _local_fext(m, d, Wj)
        tau = np.array(sk.inverse_dynamics(q, v, a, W)).ravel()
        assert np.allclose(tau, P.T @ pin.rnea(m, d, qf, vf, af, fext), atol=1e-9)
        acc = np.array(sk.forward_dynamics(q, v, tau, W)).ravel()
        assert np.allclose(acc, a, atol=1e-8)
        assert np.allclose(np.array(sk.mass_matrix(q)), P.T @ _sym(pin.crba(m, d, qf)) @ P, atol=TOL)
        pin.framesForwardKinematics(m, d, qf)
        for name in sk.frame_names[:5]:
            fid = m.getFrameId(name)
            assert np.allclose(np.array(sk.frame_position(name)(q)).ravel(), d.oMf[fid].translation, atol=TOL)


def _lagrangian_residual(sk):
    """tau_EL(q, v, a) = d/dt ∂L/∂v - ∂L/∂q with L = T - V from the energy Function."""
    q, v, a = (ca.SX.sym(s, sk.n_q) for s in "qva")
    T, V = sk.energy(q, v)
    L = T - V
    dL_dv = ca.gradient(L, v)
    tau = ca.mtimes(ca.jacobian(dL_dv, v), a) + ca.mtimes(ca.jacobian(dL_dv, q), v) - ca.gradient(L, q)
    return ca.Function("tau_el", [q, v, a], [tau, ca.jacobian(dL_dv, v)])


def test_inverse_dynamics_equals_lagrangian_mechanics(shipped_skeleton):
    """Independent of the map's implementation: Euler–Lagrange from the kinetic/potential energy."""
    sk = shipped_skeleton
    el = _lagrangian_residual(sk)
    rng = np.random.default_rng(3)
    for _ in range(N_STATES):
        lo = np.array([c.range[0] for c in sk.coordinates])
        hi = np.array([c.range[1] for c in sk.coordinates])
        q = rng.uniform(lo, hi)
        v, a = rng.normal(size=sk.n_q), rng.normal(size=sk.n_q)
        tau_el, M_el = (np.array(x) for x in el(q, v, a))
        tau = np.array(sk.inverse_dynamics(q, v, a, 0)).ravel()
        scale = 1 + np.abs(tau_el).max()
        assert np.abs(tau - tau_el.ravel()).max() < 1e-9 * scale
        assert np.allclose(np.array(sk.mass_matrix(q)), M_el, atol=1e-10 * (1 + np.abs(M_el).max()))
        assert np.allclose(np.array(sk.bias_forces(q, v)).ravel(), np.array(el(q, v, 0 * a)[0]).ravel(),
                           atol=1e-9 * scale)


def test_external_wrench_equals_jacobian_transpose_force(shipped_skeleton):
    """A point force f at a named point enters inverse dynamics as -Jᵀ f (principle of virtual work)."""
    from ocp.model.skeleton import point_force_wrench

    sk = shipped_skeleton
    rng = np.random.default_rng(4)
    point = sk.frame_names[-1]
    body = next(p.body for p in (*sk.spec.points, *sk.spec.contact_spheres) if p.name == point) \
        if point not in sk.body_names else point
    b = sk.body_names.index(body) if body in sk.body_names else None
    if b is None:
        pytest.skip("last frame is on ground")
    for _ in range(10):
        q, v, a = rng.uniform(-1, 1, sk.n_q), rng.normal(size=sk.n_q), rng.normal(size=sk.n_q)
        f = rng.normal(size=3) * 100
        p = np.array(sk.frame_position(point)(q)).ravel()
        W = np.zeros((6, len(sk.body_names)))
        W[:, b] = np.array(point_force_wrench(p, f)).ravel()
        J = np.array(sk.frame_jacobian(point)(q))[:3]
        diff = np.array(sk.inverse_dynamics(q, v, a, W) - sk.inverse_dynamics(q, v, a, 0)).ravel()
        assert np.allclose(diff, -J.T @ f, atol=1e-9 * (1 + np.abs(f).sum()))


def test_pendulum_matches_closed_form():
    from conftest import ROOT, skeleton_of

    sk = skeleton_of(ROOT / "models/pendulum/model.yaml")
    m, l, g = 1.0, 1.0, 9.80665
    I_O = 0.0833333333333333 + m * (l / 2) ** 2
    for th, om, al in [(0.3, -1.0, 2.0), (-2.0, 0.5, -1.0), (1.2, 3.0, 0.0)]:
        tau = float(sk.inverse_dynamics(th, om, al, 0))
        assert tau == pytest.approx(I_O * al + m * g * (l / 2) * np.sin(th), rel=1e-12)
        tip = np.array(sk.frame_position("tip")(th)).ravel()
        assert np.allclose(tip, [l * np.sin(th), -l * np.cos(th), 0.0], atol=1e-14)
        ke, pe = (float(x) for x in sk.energy(th, om))
        assert ke == pytest.approx(0.5 * I_O * om ** 2, rel=1e-12)
        assert pe == pytest.approx(-m * g * (l / 2) * np.cos(th), rel=1e-12, abs=1e-12)


def test_functions_are_cached_and_named(shipped_skeleton):
    sk = shipped_skeleton
    assert sk.inverse_dynamics is sk.inverse_dynamics
    assert sk.inverse_dynamics.name() == "inverse_dynamics"
    assert sk.inverse_dynamics.name_in() == ["q", "v", "a", "wrench"]
    assert sk.frame_position(sk.body_names[0]) is sk.frame_position(sk.body_names[0])
    with pytest.raises(KeyError, match="unknown body or point"):
        sk.frame_position("no_such_frame")


def test_coupler_makes_the_dependent_coordinate_a_function_of_the_independent():
    """zoo's flap = 0.5 (0.3 a² + 0.8 a + 0.05) of the ankle angle a: not a generalized
    coordinate, and the flap's rotation relative to the foot is exactly that angle about y."""
    from conftest import ROOT, skeleton_of

    from ocp.model.spec import axis_rotation

    sk = skeleton_of(ROOT / "tests/data/models/zoo/model.yaml")
    assert "flap" not in sk.coordinate_names and "ankle" in sk.coordinate_names
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = rng.uniform(-1, 1, sk.n_q)
        a = q[sk.coordinate_names.index("ankle")]
        R_rel = np.array(sk.frame_rotation("foot")(q)).T @ np.array(sk.frame_rotation("flap")(q))
        assert np.allclose(R_rel, axis_rotation((0, 1, 0), 0.5 * (0.3 * a**2 + 0.8 * a + 0.05)), atol=1e-13)


@pytest.mark.parametrize("model, body", [("models/leg3/model.yaml", "shank"),
                                         ("models/opensim/gait10dof18musc.osim", "tibia_r"),
                                         ("tests/data/models/zoo/model.yaml", "flap")])
def test_mass_sensitivity_is_exact(model, body):
    """Scaling one body's mass and inertia by s changes inverse dynamics by (s − 1) ∂tau/∂s,
    with ∂tau/∂s from Pinocchio's joint-torque regressor (checked against a rebuilt model)."""
    import dataclasses

    from conftest import ROOT, skeleton_of

    from ocp.model.skeleton import Skeleton

    sk = skeleton_of(ROOT / model)
    i = sk.body_names.index(body)
    b = sk.spec.bodies[i]
    heavy = dataclasses.replace(b, mass=2.5 * b.mass, inertia=tuple(tuple(2.5 * x for x in row) for row in b.inertia))
    sk2 = Skeleton(dataclasses.replace(sk.spec, bodies=sk.spec.bodies[:i] + (heavy,) + sk.spec.bodies[i + 1:]))
    rng = np.random.default_rng(6)
    for _ in range(10):
        q, v, a = rng.uniform(-1, 1, sk.n_q), rng.normal(size=sk.n_q), rng.normal(size=sk.n_q)
        tau1 = np.array(sk.inverse_dynamics(q, v, a, 0)).ravel()
        tau2 = np.array(sk2.inverse_dynamics(q, v, a, 0)).ravel()
        d = np.array(sk.mass_sensitivity(body)(q, v, a)).ravel()
        assert np.allclose(tau1 + 1.5 * d, tau2, atol=1e-9 * (1 + np.abs(tau2).max()))


def test_regressor_matches_numeric_pinocchio(shipped_skeleton):
    sk = shipped_skeleton
    m = sk.pin_model
    d = m.createData()
    rng = np.random.default_rng(7)
    for _ in range(10):
        q, v, a = _random_full(sk, rng)
        Y = np.array(sk._raw["regressor"](q, v, a))
        assert np.allclose(Y, np.reshape(pin.computeJointTorqueRegressor(m, d, q, v, a), Y.shape), atol=1e-10)
        pi = np.concatenate([m.inertias[j].toDynamicParameters() for j in range(1, m.njoints)])
        assert np.allclose(Y @ pi, pin.rnea(m, d, q, v, a), atol=1e-9)
