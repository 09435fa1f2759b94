"""Smooth sphere–half-space contact (the model's contact spheres) as a component: body wrenches
from :func:`ocp.model.contact.contact_forces_function`, and the outputs
``contact/<sphere>/force`` and ``contact_force`` (3, N, on the spheres, ground axes).

A sphere's radius (m), stiffness (N/m²), friction coefficients, dissipation (s/m; where the
model's is > 0) and centre coordinates in its body frame (m) may be NLP parameters:
``contact/<sphere>/radius``, ``contact/<sphere>/location/y``, … (:data:`ocp.model.contact.SYMBOLIC_CONTACT`).
"""
from __future__ import annotations

import functools

import casadi as ca

from .component import Base, Declaration, Outputs, System


class GroundContact(Base):
    name = "contact"

    def __init__(self, skeleton):
        self.skeleton = skeleton
        self._forces = None  # (System, its results)

    @functools.cached_property
    def _targets(self) -> dict[str, tuple[tuple[int, str], float]]:
        """{``contact/<sphere>/<quantity>``: ((sphere index, quantity), nominal value)}."""
        from ..model.contact import SYMBOLIC_CONTACT, SmoothContactParameters

        out = {}
        for i, sp in enumerate(self.skeleton.spec.contact_spheres):
            params = SmoothContactParameters(**sp.parameters)
            for key in SYMBOLIC_CONTACT:
                if key.startswith("location/"):
                    value = sp.location["xyz".index(key[-1])]
                elif key == "dissipation" and params.dissipation <= 0:
                    continue  # the zero-dissipation force has no dissipation term to vary
                else:
                    value = getattr(params, key)
                out[f"contact/{sp.name}/{key}"] = ((i, key), float(value))
        return out

    @functools.cached_property
    def function(self) -> ca.Function:
        """The nominal contact forces, ``(q, v) -> (force, point, wrench)``
        (:func:`ocp.model.contact.contact_forces_function`)."""
        from ..model.contact import contact_forces_function
        return contact_forces_function(self.skeleton)

    def declare(self) -> Declaration:
        return Declaration(parameter_targets={t: value for t, (_, value) in self._targets.items()})

    def _evaluate(self, s: System):
        """(forces 3 × n_spheres, points, wrench) at the grid point, with the quantities the
        problem made NLP parameters as symbols."""
        from ..model.contact import contact_forces_function

        if self._forces is None or self._forces[0] is not s:
            bound = s.bound({t: where for t, (where, _) in self._targets.items()})
            if bound:
                f = contact_forces_function(self.skeleton, parameters=[where for where, _ in bound])
                self._forces = s, f(s.q, s.v, ca.vertcat(*[p for _, p in bound]))
            else:
                self._forces = s, self.function(s.q, s.v)
        return self._forces[1]

    def forces(self, s: System) -> None:
        s.W = s.W + self._evaluate(s)[2]

    def outputs(self, s: System) -> Outputs:
        spheres = [sp.name for sp in self.skeleton.spec.contact_spheres]
        out: Outputs = {"contact_force": lambda: ca.sum2(self._evaluate(s)[0])}
        for k, name in enumerate(spheres):
            out[f"contact/{name}/force"] = lambda k=k: self._evaluate(s)[0][:, k]
        return out
