"""Time-dependent data in the dynamics: a clock, prescribed kinematics and external loads.

- :class:`Clock`: the state ``/time`` (s) with ``d/dt time = 1``, starting at the problem's
  initial time. Components that read data over time (``System.time``) need it.
- :class:`PrescribedSkeleton`: the skeleton moving as a motion prescribes (MocoInverse's
  problem). ``q``, ``q̇`` and ``q̈`` are cubic B-spline interpolants (CasADi) of the processed
  kinematics (:func:`ocp.model.kinematics.read_kinematics`) at the clock's time. There are no
  skeleton states; the residual is inverse dynamics minus the applied forces, so the muscles
  (and reserves) must make the motion's joint moments.
- :class:`ExternalLoadsComponent`: an OpenSim ExternalLoads file's forces, points and torques
  (linear interpolants of its table at the clock's time) as body wrenches; points and vectors
  expressed in a body move with it.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .component import Base, Declaration, Equations, Outputs, System, Variable
from .skeleton import SkeletonComponent


class Clock(Base):
    """The state ``/time`` (s): ``d/dt time = 1`` from ``start`` (the problem's initial time)."""

    name = "clock"

    def __init__(self, start: float, bounds: tuple[float, float]):
        self.start, self.bounds = float(start), tuple(bounds)

    def declare(self) -> Declaration:
        return Declaration(states=(Variable("/time", self.bounds, 0.5 * (self.bounds[0] + self.bounds[1])),))

    def equations(self, s: System) -> Equations:
        t = s.own(self, "states")
        return Equations(xdot=[ca.SX.ones(1)], initial=[("the clock starts at the initial time", "clock_start",
                                                          t - self.start, 0.0, 0.0)])


def _interpolant(name: str, time: np.ndarray, values: np.ndarray, kind: str = "bspline") -> ca.Function:
    """A CasADi interpolant of the rows `values` (N × m) at `time` (N,): t -> m-vector."""
    return ca.interpolant(name, kind, [np.asarray(time, dtype=float)], np.asarray(values, dtype=float).ravel())


class PrescribedSkeleton(SkeletonComponent):
    """The skeleton moving as prescribed (module docstring); no states of its own."""

    def __init__(self, skeleton, kinematics):
        super().__init__(skeleton, "implicit")
        self.kinematics = kinematics
        k = kinematics
        self._q = _interpolant("prescribed_q", k.time, k.q)
        self._v = _interpolant("prescribed_qdot", k.time, k.qdot)
        self._a = _interpolant("prescribed_qddot", k.time, k.qddot)

    def declare(self) -> Declaration:
        return Declaration()

    def kinematics_at(self, times):
        """The prescribed :class:`~ocp.model.kinematics.Kinematics` at `times` (s), as the
        problem sees them (the interpolants' values)."""
        from ..model.kinematics import Kinematics

        t = np.asarray(times, dtype=float)
        q, v, a = (np.asarray(f.map(len(t))(t.reshape(1, -1))).T for f in (self._q, self._v, self._a))
        return Kinematics(t, tuple(self.skeleton.coordinate_names), q, v, a, self.kinematics.source)

    def positions_and_speeds(self, s: System):
        if s.time is None:
            raise ValueError("prescribed kinematics need the clock component (state /time)")
        return self._q(s.time), self._v(s.time)

    def accelerations(self, s: System):
        return self._a(s.time)

    def equations(self, s: System) -> Equations:
        sk = self.skeleton
        tau_id = sk.inverse_dynamics(s.q, s.v, s.a, s.W)
        return Equations(residuals=[([f"equation of motion of '{c}'" for c in sk.coordinate_names], tau_id - s.tau)])

    def outputs(self, s: System) -> Outputs:
        out = super().outputs(s)
        sk = self.skeleton
        for i, c in enumerate(sk.coordinate_names):
            out[f"/q/{c}"] = lambda i=i: s.q[i]
            out[f"/qdot/{c}"] = lambda i=i: s.v[i]
            out[f"/qddot/{c}"] = lambda i=i: s.a[i]
        return out


class ExternalLoadsComponent(Base):
    """The forces of an :class:`~ocp.model.external_loads.ExternalLoads` as body wrenches at the
    clock's time; outputs ``external_load/<force>/force`` (3, N, ground axes)."""

    name = "external_loads"

    def __init__(self, skeleton, loads):
        self.skeleton, self.loads = skeleton, loads
        self._fn = {}
        for f in loads.forces:
            for prefix in (f.force_identifier, f.point_identifier, f.torque_identifier):
                if prefix and prefix not in self._fn:
                    values = np.column_stack([loads.columns[prefix + a] for a in "xyz"])
                    self._fn[prefix] = _interpolant(f"load_{len(self._fn)}", loads.time, values, "linear")
        self._forces: dict[str, ca.SX] = {}

    def _vector(self, prefix: str, t):
        return self._fn[prefix](t) if prefix else ca.SX.zeros(3)

    def forces(self, s: System) -> None:
        if s.time is None:
            raise ValueError("external loads need the clock component (state /time)")
        sk = self.skeleton
        for f in self.loads.forces:
            F, T = self._vector(f.force_identifier, s.time), self._vector(f.torque_identifier, s.time)
            if f.force_expressed_in != "ground":
                R = sk.frame_rotation(f.force_expressed_in)(s.q)
                F, T = ca.mtimes(R, F), ca.mtimes(R, T)
            if not f.point_identifier:
                P = sk.frame_position(f.body)(s.q)
            elif f.point_expressed_in == "ground":
                P = self._vector(f.point_identifier, s.time)
            else:
                P = sk.body_point_position(f.point_expressed_in)(s.q, self._vector(f.point_identifier, s.time))
            k = sk.body_names.index(f.body)
            s.W[:3, k] = s.W[:3, k] + F
            s.W[3:, k] = s.W[3:, k] + ca.cross(P, F) + T
            self._forces[f.name] = F

    def outputs(self, s: System) -> Outputs:
        return {f"external_load/{name}/force": (lambda name=name: self._forces[name]) for name in
                [f.name for f in self.loads.forces]}


__all__ = ["Clock", "ExternalLoadsComponent", "PrescribedSkeleton"]
