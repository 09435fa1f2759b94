"""Smooth sphere–half-space contact (the model's contact spheres) as a component: body wrenches
from :func:`ocp.model.contact.contact_forces_function`, and the outputs
``contact/<sphere>/force`` and ``contact_force`` (3, N, on the spheres, ground axes)."""
from __future__ import annotations

import functools

import casadi as ca

from .component import Base, Outputs, System


class GroundContact(Base):
    name = "contact"

    def __init__(self, skeleton):
        self.skeleton = skeleton

    @functools.cached_property
    def function(self) -> ca.Function:
        from ..model.contact import contact_forces_function
        return contact_forces_function(self.skeleton)

    def forces(self, s: System) -> None:
        s.W = s.W + self.function(s.q, s.v)[2]

    def outputs(self, s: System) -> Outputs:
        spheres = [sp.name for sp in self.skeleton.spec.contact_spheres]
        out: Outputs = {"contact_force": lambda: ca.sum2(self.function(s.q, s.v)[0])}
        for k, name in enumerate(spheres):
            out[f"contact/{name}/force"] = lambda k=k: self.function(s.q, s.v)[0][:, k]
        return out
