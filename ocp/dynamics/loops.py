"""Kinematic loop closures as a component (implicit dynamics only).

Each loop holds frame ``point_a`` on frame ``point_b`` along the chosen ground axes with a
constraint force (algebraic variables ``/loop/<name>/force_<x|y|z>``, N) acting on
``point_a``'s body and, opposite, on ``point_b``'s. Index reduction to index 1: the closure is
a path constraint at the acceleration level (m/s²), and the position and velocity closures
are held at the initial point, so the loop stays closed up to the discretization error
(output ``loop/<name>/gap``, m). Position- or velocity-only closures let the implicit
accelerations oscillate between grid points under Hermite–Simpson and the constraint force do
spurious work.
"""
from __future__ import annotations

import casadi as ca

from ..errors import InputError, suggest
from .component import Base, Declaration, Equations, Outputs, System, Variable


class LoopClosures(Base):
    name = "loops"

    def __init__(self, skeleton, loops):
        self.skeleton = skeleton
        self.loops = list(loops)
        for lp in self.loops:
            for key in ("point_a", "point_b"):
                frame = getattr(lp, key)
                if frame not in skeleton.frame_names:
                    raise InputError(f"{lp.where}.{key}", f"unknown body or point '{frame}'" +
                                     suggest(frame, skeleton.frame_names))
        self._gaps = None

    def declare(self) -> Declaration:
        return Declaration(algebraics=tuple(Variable(f"/loop/{lp.name}/force_{'xyz'[d]}")
                                            for lp in self.loops for d in lp.directions))

    def forces(self, s: System) -> None:
        """Constraint forces as body wrenches; the (position, velocity, acceleration) gaps."""
        from ..model.skeleton import point_force_wrench

        sk, z, k = self.skeleton, s.own(self, "algebraics"), 0
        frame_body = {**{b: b for b in sk.body_names}, **{p.name: p.body for p in sk.spec.points},
                      **{c.name: c.body for c in sk.spec.contact_spheres},
                      **{h.name: h.body for h in sk.spec.half_spaces}}
        q, v, a = s.q, s.v, s.z[:sk.n_q]
        self._gaps = []
        for lp in self.loops:
            force = ca.SX.zeros(3)
            for d in lp.directions:
                force[d] = z[k]
                k += 1
            pa, pb = sk.frame_position(lp.point_a)(q), sk.frame_position(lp.point_b)(q)
            for frame, point, sign in ((lp.point_a, pa, 1.0), (lp.point_b, pb, -1.0)):
                body = frame_body[frame]
                if body in sk.body_names:
                    s.W[:, sk.body_names.index(body)] += sign * point_force_wrench(point, force)
            dv = sk.frame_velocity(lp.point_a)(q, v)[0] - sk.frame_velocity(lp.point_b)(q, v)[0]
            da = ca.mtimes(ca.jacobian(dv, q), v) + ca.mtimes(ca.jacobian(dv, v), a)
            self._gaps.append(tuple(ca.vertcat(*[g[d] for d in lp.directions]) for g in (pa - pb, dv, da)))

    def equations(self, s: System) -> Equations:
        eq = Equations()
        for lp, (pos, vel, acc) in zip(self.loops, self._gaps):
            alpha = lp.baumgarte
            closure = acc + 2 * alpha * vel + alpha ** 2 * pos if alpha else acc
            eq.path.append((f"loop {lp.name} acceleration closure", f"loop_{lp.name}_acc", closure, 0.0, 0.0))
            eq.initial.append((f"loop {lp.name} closure", f"loop_{lp.name}_pv", ca.vertcat(pos, vel), 0.0, 0.0))
        return eq

    def outputs(self, s: System) -> Outputs:
        return {f"loop/{lp.name}/gap": (lambda k=k: self._gaps[k][0]) for k, lp in enumerate(self.loops)}
