"""Joint reaction forces and moments from Newton–Euler on the subtree below a joint.

For a joint J with child body C, let S be the bodies at and below C (bodies welded to C
included). The joint reaction is the force and moment the parent side exerts on S through J
(OpenSim's JointReaction convention "on child, expressed in ground"), with the muscles as
forces along their paths (docs/joint_loads.md)::

    F_J = Σ_{i∈S} m_i (a_i − g) − F_ext(S) − F_muscle(S)
    M_J = Σ_{i∈S} [(x_i − c) × m_i (a_i − g) + I_i α_i + ω_i × I_i ω_i] − M_ext(S) − M_muscle(S)

``x_i``, ``a_i``: body i's centre of mass and its acceleration (``J a + ∂(J v)/∂q v`` by AD);
``ω_i``, ``α_i``: its angular velocity and acceleration, ``I_i`` its inertia about the centre
of mass in ground axes; ``c`` the joint centre (origin of J's child frame, where OpenSim
applies the reaction); ``F_ext``, ``M_ext`` the external body wrenches on S (contact, loop
closures) with moments about ``c``; ``F_muscle``, ``M_muscle`` the muscle tensions acting on S:
every path segment with one end in S and one outside pulls its inside end toward the outside
end with the tension. Forces in N, moments in N m, ground axes.
"""
from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from ..errors import suggest
from .skeleton import Skeleton, function_name
from .spec import depth_first_order

__all__ = ["joint_reaction_function", "subtree_bodies"]


def subtree_bodies(spec, joint: str) -> tuple[str, ...]:
    """Bodies at and below the child of `joint` (welded bodies included), in spec order."""
    joints = {j.name: j for j in spec.joints}
    if joint not in joints:
        raise KeyError(f"unknown joint '{joint}'" + suggest(joint, joints))
    child = joints[joint].child
    found = {child, *depth_first_order(spec.joints, root=child)}
    return tuple(b.name for b in spec.bodies if b.name in found)


def _muscle_loads(paths, segments, tension, inside, centre):
    """(force, moment about `centre`) of all muscle tensions on the bodies `inside` (ground, N, N m);
    `segments` is ``paths.segments(q)``.

    Straight segments exactly; a segment over one wrap object as the blend (weight w) of the
    straight path and the wrapped path P → T1 ⌒ T2 → S, whose tangent points pull on the wrap
    object's body. Several wraps on a segment crossing the boundary: NotImplementedError.
    """
    force, moment = ca.SX.zeros(3), ca.SX.zeros(3)

    def pull(at, toward, body, scale):
        nonlocal force, moment
        if body in inside:
            d = toward - at
            f = scale * d / ca.norm_2(d)
            force, moment = force + f, moment + ca.cross(at - centre, f)

    for k, muscle_segments in enumerate(segments):
        name = paths.names[k]
        for seg in muscle_segments:
            (P, S), (bp, bs) = seg["points"], seg["bodies"]
            bodies = {bp, bs, *(wrap.body for _, wrap, _ in seg["wraps"])}
            if len({b in inside for b in bodies}) == 1:
                continue  # entirely inside or outside: internal, or not on S
            t = tension[k] * seg["weight"]
            if not seg["wraps"]:
                pull(P, S, bp, t)
                pull(S, P, bs, t)
                continue
            if len(seg["wraps"]) > 1:
                raise NotImplementedError(f"muscle '{name}': a path segment over several wrap objects "
                                          "crosses the joint; joint reactions support one wrap per segment")
            _, wrap, frame = seg["wraps"][0]
            _, w, T1, T2 = paths.wrapped_segment(wrap, frame, P, S)
            pull(P, S, bp, t * (1 - w))
            pull(S, P, bs, t * (1 - w))
            pull(P, T1, bp, t * w)
            pull(T1, P, wrap.body, t * w)
            pull(T2, S, wrap.body, t * w)
            pull(S, T2, bs, t * w)
    return force, moment


def joint_reaction_function(skeleton: Skeleton, paths=None, joints: Sequence[str] | None = None,
                            name: str = "joint_reactions") -> ca.Function:
    """Reaction forces and moments at `joints` (default: all joints of the model).

    Parameters
    ----------
    skeleton : Skeleton
    paths : MusclePaths, optional
        Exact muscle path geometry (a :class:`~ocp.model.paths.MusclePaths`; its muscles are
        the rows of ``tendon_force``). None: no muscles.
    joints : sequence of str, optional
        Joint names of the model (``hip_r``, ``knee_r`` …).

    Returns
    -------
    casadi.Function
        ``name(q, v, a, tendon_force, wrench) -> (force, moment)``: coordinates (rad, m), their
        speeds and accelerations (n_q each), tendon forces (n_muscles, N), external body wrenches
        (6 × n_bodies, ground axes, about the ground origin, as ``Skeleton.inverse_dynamics``;
        e.g. the contact wrench of :func:`~ocp.model.contact.contact_forces_function`) →
        force (3 × n_joints, N) and moment about each joint centre (3 × n_joints, N m) that
        the parent exerts on the subtree through the joint, ground axes (see module docstring).
    """
    spec = skeleton.spec
    joints = [j.name for j in spec.joints] if joints is None else list(joints)
    n, nb = skeleton.n_q, len(skeleton.body_names)
    n_muscles = 0 if paths is None else paths.n_muscles
    q, v, a = (ca.SX.sym(s, n) for s in ("q", "v", "a"))
    tension = ca.SX.sym("tendon_force", n_muscles)
    W = ca.SX.sym("wrench", 6, nb)
    g = ca.DM(np.asarray(spec.gravity, dtype=float))

    # per body: mass × (a_com − g) (N), centre of mass (m), rate of angular momentum about it (N m)
    terms = {}
    for b in spec.bodies:
        x = skeleton.body_point_position(b.name)(q, ca.DM(b.com))
        xd = ca.jtimes(x, q, v)
        acc = ca.jtimes(xd, q, v) + ca.jtimes(xd, v, a)
        w = skeleton.frame_velocity(b.name)(q, v)[1]
        alpha = ca.jtimes(w, q, v) + ca.jtimes(w, v, a)
        R = skeleton.frame_rotation(b.name)(q)
        inertia = ca.mtimes([R, ca.DM(np.asarray(b.inertia, dtype=float)), R.T])
        Iw = ca.mtimes(inertia, w)
        terms[b.name] = (b.mass * (acc - g), x, ca.mtimes(inertia, alpha) + ca.cross(w, Iw))

    segments = paths.segments(q) if paths is not None else None
    forces, moments = [], []
    for jn in joints:
        joint = next(j for j in spec.joints if j.name == jn)
        below = subtree_bodies(spec, jn)
        inside = set(below)
        c = skeleton.body_point_position(joint.child)(q, ca.DM(joint.child_frame.translation))
        F, M = ca.SX.zeros(3), ca.SX.zeros(3)
        for body in below:
            ma, x, dh = terms[body]
            k = skeleton.body_names.index(body)
            f_ext, m_ext = W[:3, k], W[3:, k] - ca.cross(c, W[:3, k])
            F += ma - f_ext
            M += ca.cross(x - c, ma) + dh - m_ext
        if paths is not None:
            f_mus, m_mus = _muscle_loads(paths, segments, tension, inside, c)
            F, M = F - f_mus, M - m_mus
        forces.append(F)
        moments.append(M)
    return ca.Function(function_name(name), [q, v, a, tension, W],
                       [ca.cse(ca.horzcat(*forces)), ca.cse(ca.horzcat(*moments))],
                       ["q", "v", "a", "tendon_force", "wrench"], ["force", "moment"])
