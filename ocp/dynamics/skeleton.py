"""The skeleton as a component: coordinates and speeds, accelerations, the equations of motion.

States ``/q/<c>`` (rad or m; default bounds: the coordinate's range) and ``/qdot/<c>``; in
*implicit* mode the accelerations ``/qddot/<c>`` are algebraic variables and the residual is
inverse dynamics minus the applied forces (N m or N); in *explicit* mode the accelerations are
forward dynamics of the applied forces. Body masses ``body/<b>/mass`` (kg) may be NLP
parameters (implicit mode; the inertia scales with the mass, the centre of mass stays).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .component import Base, Declaration, Equations, Outputs, System, Variable


class SkeletonComponent(Base):
    name = "skeleton"

    def __init__(self, skeleton, mode: str = "implicit"):
        self.skeleton = skeleton
        self.mode = mode
        #: (parameter index, body) of the body masses that are parameters (set by the assembly)
        self.mass_parameters: list[tuple[int, str]] = []

    def declare(self) -> Declaration:
        sk = self.skeleton
        coords = sk.coordinate_names
        states = ([Variable(f"/q/{c.name}", tuple(c.range)) for c in sk.coordinates]
                  + [Variable(f"/qdot/{c}") for c in coords])
        algebraics = tuple(Variable(f"/qddot/{c}") for c in coords) if self.mode == "implicit" else ()
        masses = {f"body/{b.name}/mass": b.mass for b, jid in zip(sk.spec.bodies, sk._body_joint) if jid and b.mass > 0}
        return Declaration(states=tuple(states), algebraics=algebraics, parameter_targets=masses)

    def positions_and_speeds(self, s: System):
        """``q`` and ``q̇``: the first and second half of the component's states."""
        n = self.skeleton.n_q
        x = s.own(self, "states")
        return x[:n], x[n:2 * n]

    def accelerations(self, s: System):
        """The accelerations: the algebraic variables (implicit) or forward dynamics of the forces
        accumulated in ``s.tau`` and ``s.W`` (explicit)."""
        if self.mode == "implicit":
            return s.own(self, "algebraics")
        return self.skeleton.forward_dynamics(s.q, s.v, s.tau, s.W)

    def equations(self, s: System) -> Equations:
        eq = Equations(xdot=[s.v, s.a])
        if self.mode == "implicit":
            sk = self.skeleton
            tau_id = sk.inverse_dynamics(s.q, s.v, s.a, s.W)
            for _, body in self.mass_parameters:  # exact: inverse dynamics is linear in the masses
                m0 = sk.spec.bodies[sk.body_names.index(body)].mass
                tau_id = tau_id + (s.parameter(f"body/{body}/mass") / m0 - 1.0) * sk.mass_sensitivity(body)(s.q, s.v, s.a)
            eq.residuals.append(([f"equation of motion of '{c}'" for c in sk.coordinate_names], tau_id - s.tau))
        return eq

    def _com(self, s: System):
        sk = self.skeleton
        c, vc = sk.center_of_mass(s.q, s.v)
        if self.mass_parameters:  # re-weight the bodies whose masses are parameters
            total, mc, mv = sk.spec.total_mass, c * sk.spec.total_mass, vc * sk.spec.total_mass
            for _, body in self.mass_parameters:
                b = sk.spec.bodies[sk.body_names.index(body)]
                cb = sk.body_point_position(body)(s.q, ca.DM(b.com))
                vb = ca.mtimes(ca.jacobian(cb, s.q), s.v)
                dm = s.parameter(f"body/{body}/mass") - b.mass
                total, mc, mv = total + dm, mc + dm * cb, mv + dm * vb
            c, vc = mc / total, mv / total
        return c, vc

    def _apex(self, s: System):
        """Ballistic apex: height + (upward speed)²/(2g); assumes upward speed ≥ 0."""
        sk = self.skeleton
        g = np.asarray(sk.spec.gravity, dtype=float)
        up = -g / np.linalg.norm(g)
        c, vc = sk.center_of_mass(s.q, s.v)
        return ca.dot(ca.DM(up), c) + ca.dot(ca.DM(up), vc) ** 2 / (2 * np.linalg.norm(g))

    def outputs(self, s: System) -> Outputs:
        sk = self.skeleton
        out: Outputs = {"com_position": lambda: self._com(s)[0], "com_velocity": lambda: self._com(s)[1],
                        "com_apex_height": lambda: self._apex(s), "generalized_force": lambda: s.tau,
                        "acceleration": lambda: s.a}
        for f in sk.frame_names:
            out[f"{f}/position"] = lambda f=f: sk.frame_position(f)(s.q)
            out[f"{f}/velocity"] = lambda f=f: sk.frame_velocity(f)(s.q, s.v)[0]
        return out
