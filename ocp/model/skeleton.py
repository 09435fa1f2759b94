"""Skeletal dynamics as symbolic CasADi Functions from Pinocchio's CasADi backend.

A :class:`Skeleton` turns a :class:`~ocp.model.spec.ModelSpec` into

1. a numeric :class:`pinocchio.Model` (``pin_model``) whose joints are elementary 1-DoF motions
   (rotations about / translations along an axis), each driven by a function of one of the
   model's coordinates, and
2. CasADi Functions of the model's *own* coordinates ``q`` (OpenSim's meaning, file order),
   obtained by evaluating Pinocchio's algorithms over ``casadi::SX`` in the compiled extension
   :mod:`ocp._pincas` and composing them with the coordinate map ``q_full = g(q)``.

The coordinate map handles coupled joints exactly (docs/coupled_joints.md):
``v_full = G(q) v``, ``a_full = G(q) a + Ġ v`` with ``G = ∂g/∂q``, and generalized forces are
projected with ``Gᵀ``. For ordinary joints ``g`` is a permutation and costs nothing.

External forces are body wrenches ``W`` (6 × n_bodies, one column per body in
``body_names`` order), expressed in ground axes about the ground origin as
``[force (N); moment (N m)]``; a force ``f`` at point ``p`` is ``[f; p × f]``
(:func:`point_force_wrench`).

Examples
--------
>>> from ocp.model import load_model
>>> sk = Skeleton(load_model("models/pendulum/model.yaml"))   # doctest: +SKIP
>>> sk.inverse_dynamics(q, v, a, 0)                           # doctest: +SKIP
"""
from __future__ import annotations

import functools
import re

import casadi as ca
import numpy as np
import pinocchio as pin

from ..errors import suggest
from .spec import JOINT_MOTIONS, ModelSpec, TransformSpec, axis_rotation

GROUND = "ground"
_ALIGNED = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}


def function_name(*parts: str) -> str:
    """A valid CasADi Function name from parts (letters, digits, single underscores)."""
    name = re.sub(r"[^0-9A-Za-z]+", "_", "_".join(parts)).strip("_")
    return name if name[:1].isalpha() else f"f_{name}"


def point_force_wrench(point, force):
    """Wrench [f; p × f] (ground axes, about the ground origin) of force `force` (N) at `point` (m)."""
    return ca.vertcat(force, ca.cross(point, force))


def _motion_matrix(kind: str, axis, value: float) -> np.ndarray:
    T = np.eye(4)
    if kind == "R":
        T[:3, :3] = axis_rotation(axis, value)
    else:
        T[:3, 3] = np.asarray(axis) * value
    return T


def _joint_model(kind: str, axis):
    key = _ALIGNED.get(tuple(float(a) for a in np.round(axis, 15)))
    if kind == "R":
        return (getattr(pin, f"JointModelR{key}")() if key else pin.JointModelRevoluteUnaligned(np.asarray(axis)))
    return getattr(pin, f"JointModelP{key}")() if key else pin.JointModelPrismaticUnaligned(np.asarray(axis))


def _is_identity(function) -> bool:
    if function is None:
        return True
    spec = function.to_spec() if hasattr(function, "to_spec") else {}
    return spec.get("type") == "linear" and spec.get("slope") == 1 and spec.get("intercept") == 0


class Skeleton:
    """Named, cached CasADi Functions of a model's skeleton (see module docstring).

    Parameters
    ----------
    spec : ModelSpec
        The model. Coordinates ``q`` are ``spec.coordinates`` in order (rad or m), less the
        dependent coordinates of couplers (``spec.couplers``), whose motions become functions
        of their independent coordinates.
    """

    def __init__(self, spec: ModelSpec):
        self.spec = spec
        dependent = {c.dependent for c in spec.couplers}
        #: the generalized coordinates: the model's coordinates less those coupled to others
        self.coordinates = tuple(c for c in spec.coordinates if c.name not in dependent)
        self.coordinate_names: tuple[str, ...] = tuple(c.name for c in self.coordinates)
        self.body_names: tuple[str, ...] = tuple(b.name for b in spec.bodies)
        self.n_q = len(self.coordinate_names)
        self.pin_model, self._elements, self._body_joint = self._build_pinocchio()
        self.frame_names: tuple[str, ...] = tuple(f.name for f in self.pin_model.frames
                                                  if f.type == pin.OP_FRAME)
        data = self.pin_model.createData()
        if not self.pin_model.check(data):
            raise RuntimeError("pinocchio model check failed (joints not in depth-first order)")
        self._functions_cache: dict[str, ca.Function] = {}

    # ------------------------------------------------------------------ pinocchio model
    def _build_pinocchio(self):
        """Expand joints into elementary 1-DoF pinocchio joints; bodies and frames attached."""
        spec = self.spec
        model = pin.Model()
        model.gravity = pin.Motion(np.array(spec.gravity, dtype=float), np.zeros(3))
        index = {n: i for i, n in enumerate(self.coordinate_names)}
        couplers = {c.dependent: c for c in spec.couplers}
        attach: dict[str, tuple[int, np.ndarray]] = {GROUND: (0, np.eye(4))}
        elements: list[tuple[int | None, object]] = []  # (coordinate index, function or None=identity)
        bodies = {b.name: b for b in spec.bodies}
        for joint in spec.joints:
            parent_jid, parent_pose = attach[joint.parent]
            pending = parent_pose @ joint.parent_frame.matrix()
            for k, tr in enumerate(self._motions(joint)):
                if tr.coordinate is None:  # constant motion: fold into the fixed placement
                    pending = pending @ _motion_matrix(tr.kind, tr.axis, float(tr.function(0.0)))
                    continue
                parent_jid = model.addJoint(parent_jid, _joint_model(tr.kind, tr.axis),
                                            pin.SE3(pending), f"{joint.name}/{k}")
                elements.append(self._element(tr, index, couplers))
                pending = np.eye(4)
            pose = pending @ np.linalg.inv(joint.child_frame.matrix())
            body = bodies[joint.child]
            inertia = pin.Inertia(body.mass, np.array(body.com), np.array(body.inertia))
            model.appendBodyToJoint(parent_jid, inertia, pin.SE3(pose))
            attach[body.name] = (parent_jid, pose)

        def add_frame(name, body, location=(0.0, 0.0, 0.0), rotation=None):
            jid, pose = attach[body]
            local = np.eye(4)
            local[:3, 3] = location
            if rotation is not None:
                local[:3, :3] = rotation
            model.addFrame(pin.Frame(name, jid, pin.SE3(pose @ local), pin.OP_FRAME))

        for b in spec.bodies:
            add_frame(b.name, b.name)
        for p in spec.points:
            add_frame(p.name, p.body, p.location)
        for h in spec.half_spaces:
            add_frame(h.name, h.body, h.frame.translation, h.frame.matrix()[:3, :3])
        for s in spec.contact_spheres:
            add_frame(s.name, s.body, s.location)
        body_joint = [attach[b][0] for b in self.body_names]
        self._body_pose = {b: attach[b][1] for b in self.body_names}  # body frame in its joint frame
        return model, elements, body_joint

    @staticmethod
    def _element(tr: TransformSpec, index: dict, couplers: dict):
        """(coordinate index, function of that coordinate or None for identity) of one motion."""
        fn = None if _is_identity(tr.function) else tr.function
        coupler = couplers.get(tr.coordinate)
        if coupler is None:
            return index[tr.coordinate], fn
        inner, scale = coupler.function, coupler.scale

        def composed(x, fn=fn, inner=inner, scale=scale):
            y = scale * inner(x)
            return y if fn is None else fn(y)
        return index[coupler.independent], composed

    @staticmethod
    def _motions(joint) -> list[TransformSpec]:
        if joint.type == "custom":
            return list(joint.transforms)
        return [TransformSpec(kind, axis if axis is not None else joint.axis, joint.coordinates[slot].name, None)
                for kind, axis, slot in JOINT_MOTIONS[joint.type]]

    # ------------------------------------------------------------------ coordinate map
    @property
    def is_coupled(self) -> bool:
        """False when q_full is a permutation of q (each coordinate drives exactly one joint,
        identically); True for coupled joints (splines, scaled or shared coordinates)."""
        used = sorted(i for i, _ in self._elements)
        return any(f is not None for _, f in self._elements) or used != list(range(self.n_q))

    def full_coordinates(self, q):
        """q_full = g(q): the pinocchio joint values (rad/m) for model coordinates `q`."""
        return ca.vertcat(*[q[i] if f is None else f(q[i]) for i, f in self._elements])

    @functools.cached_property
    def _raw(self) -> dict[str, ca.Function]:
        import casadi  # noqa: F401  (libcasadi must be loaded before the extension)

        from .. import _pincas

        m = self.pin_model
        joints = []
        for jid in range(1, m.njoints):
            jm = m.joints[jid]
            ja = _pincas.JointArrays()
            ja.name = m.names[jid]
            short = jm.shortname()
            ja.kind = {"JointModelRevoluteUnaligned": "RU", "JointModelPrismaticUnaligned": "PU"}.get(
                short, short.replace("JointModel", ""))
            ja.parent = int(m.parents[jid])
            ja.placement = m.jointPlacements[jid].homogeneous.flatten().tolist()
            ja.axis = (np.asarray(jm.extract().axis).tolist() if ja.kind in ("RU", "PU") else [0.0, 0.0, 0.0])
            Y = m.inertias[jid]
            ja.mass, ja.lever, ja.inertia = float(Y.mass), Y.lever.tolist(), Y.inertia.flatten().tolist()
            ja.armature = float(m.armature[jm.idx_v])
            joints.append(ja)
        frames = []
        for f in m.frames:
            if f.type == pin.OP_FRAME:
                fa = _pincas.FrameArrays()
                fa.name, fa.parent_joint = f.name, int(f.parentJoint)
                fa.placement = f.placement.homogeneous.flatten().tolist()
                frames.append(fa)
        out = _pincas.build_functions(joints, frames, list(map(float, self.spec.gravity)))
        return {k: ca.Function.deserialize(v) for k, v in out.items()}

    @functools.cached_property
    def _sym(self):
        """Symbols and the coordinate map in SX: q, v, a, tau, W and q_full, v_full, Ġv, G."""
        n, nb = self.n_q, len(self.body_names)
        q, v, a, tau = (ca.SX.sym(s, n) for s in ("q", "v", "a", "tau"))
        W = ca.SX.sym("wrench", 6, nb)
        qf = self.full_coordinates(q)
        G = ca.jacobian(qf, q)
        vf = ca.mtimes(G, v)
        Gdot_v = ca.mtimes(ca.jacobian(vf, q), v)
        njoint = self.pin_model.njoints - 1
        S = np.zeros((nb, njoint))  # body wrench columns summed onto their pinocchio joint
        for b, jid in enumerate(self._body_joint):
            if jid > 0:
                S[b, jid - 1] = 1.0
        return dict(q=q, v=v, a=a, tau=tau, W=W, qf=qf, vf=vf, G=G, Gdot_v=Gdot_v, Wj=ca.mtimes(W, S))

    def _function(self, name, inputs, outputs, in_names, out_names) -> ca.Function:
        if name not in self._functions_cache:
            s = self._sym
            self._functions_cache[name] = ca.Function(function_name(name), [s[k] for k in inputs], outputs(s), in_names, out_names)
        return self._functions_cache[name]

    # ------------------------------------------------------------------ dynamics
    @property
    def inverse_dynamics(self) -> ca.Function:
        """(q, v, a, wrench) → tau = M(q) a + C(q, v) - G(q) - Σ J_bᵀ W_b (N m or N per coordinate)."""
        def out(s):
            af = ca.mtimes(s["G"], s["a"]) + s["Gdot_v"]
            return [ca.mtimes(s["G"].T, self._raw["rnea"](s["qf"], s["vf"], af, s["Wj"]))]
        return self._function("inverse_dynamics", "qvaW", out, ["q", "v", "a", "wrench"], ["tau"])

    @property
    def bias_forces(self) -> ca.Function:
        """(q, v) → C(q, v) - G(q): inverse dynamics at zero acceleration and no external force."""
        def out(s):
            return [ca.mtimes(s["G"].T, self._raw["rnea"](s["qf"], s["vf"], s["Gdot_v"], 0))]
        return self._function("bias_forces", "qv", out, ["q", "v"], ["bias"])

    @property
    def gravity_forces(self) -> ca.Function:
        """q → -G(q), the generalized gravity term of inverse dynamics (N m or N)."""
        return self._function("gravity_forces", "q", lambda s: [ca.mtimes(s["G"].T, self._raw["gravity"](s["qf"]))],
                              ["q"], ["gravity"])

    @property
    def mass_matrix(self) -> ca.Function:
        """q → M(q) = Gᵀ M_full(g(q)) G (symmetric, kg m² / kg)."""
        return self._function("mass_matrix", "q",
                              lambda s: [ca.mtimes([s["G"].T, self._raw["crba"](s["qf"]), s["G"]])],
                              ["q"], ["M"])

    @property
    def forward_dynamics(self) -> ca.Function:
        """(q, v, tau, wrench) → a solving M a = tau - C + G + Σ J_bᵀ W_b.

        Pinocchio's ABA when the coordinate map is a permutation; otherwise a linear solve with
        the projected mass matrix (coupled joints).
        """
        if "forward_dynamics" in self._functions_cache:
            return self._functions_cache["forward_dynamics"]
        s = self._sym
        if not self.is_coupled:
            P = np.array(ca.DM(s["G"]))  # q_full = P q
            a = ca.mtimes(P.T, self._raw["aba"](s["qf"], s["vf"], ca.mtimes(P, s["tau"]), s["Wj"]))
            f = ca.Function("forward_dynamics", [s["q"], s["v"], s["tau"], s["W"]], [a],
                            ["q", "v", "tau", "wrench"], ["a"])
        else:
            q, v, tau = (ca.MX.sym(k, self.n_q) for k in ("q", "v", "tau"))
            W = ca.MX.sym("wrench", 6, len(self.body_names))
            h = self.inverse_dynamics(q, v, ca.MX.zeros(self.n_q), W)
            a = ca.solve(self.mass_matrix(q), tau - h)
            f = ca.Function("forward_dynamics", [q, v, tau, W], [a], ["q", "v", "tau", "wrench"], ["a"])
        self._functions_cache["forward_dynamics"] = f
        return f

    def mass_sensitivity(self, body: str) -> ca.Function:
        """(q, v, a) → ∂tau/∂s (n_q): the change of inverse dynamics per unit of a scale s of the
        body's mass and inertia (centre of mass fixed), by Pinocchio's joint-torque regressor:
        ``tau(s) = tau(1) + (s − 1) · Gᵀ Y_j(q, v, a) π_b``, exact (tau is linear in π)."""
        name = f"mass_sensitivity_{body}"
        if name not in self._functions_cache:
            b = self.body_names.index(body) if body in self.body_names else None
            if b is None:
                raise KeyError(f"unknown body '{body}'")
            jid = self._body_joint[b]
            if jid == 0:
                raise KeyError(f"body '{body}' is welded to ground: its mass does not enter the dynamics")
            spec_b = self.spec.bodies[b]
            inertia = pin.Inertia(spec_b.mass, np.array(spec_b.com), np.array(spec_b.inertia))
            pi = pin.SE3(self._body_pose[body]).act(inertia).toDynamicParameters()
            s = self._sym
            af = ca.mtimes(s["G"], s["a"]) + s["Gdot_v"]
            Y = self._raw["regressor"](s["qf"], s["vf"], af)[:, 10 * (jid - 1):10 * jid]
            out = ca.mtimes(s["G"].T, ca.mtimes(Y, ca.DM(pi)))
            self._functions_cache[name] = ca.Function(function_name(name), [s["q"], s["v"], s["a"]], [out],
                                                      ["q", "v", "a"], ["dtau_ds"])
        return self._functions_cache[name]

    # ------------------------------------------------------------------ kinematics
    def _frame_index(self, name: str) -> int:
        try:
            return self.frame_names.index(name)
        except ValueError:
            raise KeyError(f"unknown body or point '{name}'" + suggest(name, self.frame_names)) from None

    def frame_position(self, name: str) -> ca.Function:
        """q → position (3, m, ground) of a body frame origin or named point."""
        k = self._frame_index(name)
        return self._function(f"position_{name}", "q", lambda s: [self._raw["frames"](s["qf"], 0)[0][:, k]],
                              ["q"], ["position"])

    def frame_rotation(self, name: str) -> ca.Function:
        """q → rotation matrix (3x3) of a body or point frame in ground."""
        k = self._frame_index(name)
        return self._function(f"rotation_{name}", "q",
                              lambda s: [self._raw["frames"](s["qf"], 0)[1][:, 3 * k:3 * k + 3]], ["q"], ["rotation"])

    def frame_velocity(self, name: str) -> ca.Function:
        """(q, v) → (linear velocity of the frame origin (m/s), angular velocity (rad/s)), ground axes."""
        k = self._frame_index(name)

        def out(s):
            _, _, vl, w = self._raw["frames"](s["qf"], s["vf"])
            return [vl[:, k], w[:, k]]
        return self._function(f"velocity_{name}", "qv", out, ["q", "v"], ["linear", "angular"])

    def frame_jacobian(self, name: str) -> ca.Function:
        """q → J (6 × n_q): [linear; angular] frame velocity = J v, ground axes (LOCAL_WORLD_ALIGNED)."""
        k = self._frame_index(name)
        nf = self.pin_model.nv
        return self._function(f"jacobian_{name}", "q",
                              lambda s: [ca.mtimes(self._raw["jacobians"](s["qf"])[:, k * nf:(k + 1) * nf], s["G"])],
                              ["q"], ["J"])

    def body_point_position(self, body: str) -> ca.Function:
        """(q, r) → position (m, ground) of the point with body-frame coordinates r (m)."""
        name = f"point_on_{body}"
        if name not in self._functions_cache:
            q, r = self._sym["q"], ca.SX.sym("r", 3)
            p = self.frame_position(body)(q) + ca.mtimes(self.frame_rotation(body)(q), r)
            self._functions_cache[name] = ca.Function(function_name(name), [q, r], [p], ["q", "r"], ["position"])
        return self._functions_cache[name]

    @property
    def center_of_mass(self) -> ca.Function:
        """(q, v) → (whole-body centre of mass position (m), velocity (m/s)), ground.

        Bodies welded to ground count too: Pinocchio keeps them in the world body's inertia,
        which its centre-of-mass routine leaves out, so they are added back here.
        """
        Y0 = self.pin_model.inertias[0]
        m0, c0, total = float(Y0.mass), ca.DM(np.asarray(Y0.lever)), self.spec.total_mass

        def out(s):
            c, vc = self._raw["com"](s["qf"], s["vf"])
            if m0 == 0.0:
                return [c, vc]
            return [(c * (total - m0) + m0 * c0) / total, vc * (total - m0) / total]
        return self._function("center_of_mass", "qv", out, ["q", "v"], ["position", "velocity"])

    @property
    def energy(self) -> ca.Function:
        """(q, v) → (kinetic energy (J), potential energy in gravity (J), zero at the ground origin;
        bodies welded to ground included)."""
        Y0 = self.pin_model.inertias[0]
        pe0 = -float(Y0.mass) * float(np.dot(self.spec.gravity, np.asarray(Y0.lever)))

        def out(s):
            ke, pe = self._raw["energy"](s["qf"], s["vf"])
            return [ke, pe + pe0]
        return self._function("energy", "qv", out, ["q", "v"], ["kinetic", "potential"])

    # ------------------------------------------------------------------ numbers
    @property
    def default_q(self) -> np.ndarray:
        return np.array([c.default for c in self.coordinates], dtype=float)
