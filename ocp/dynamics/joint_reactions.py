"""Joint reaction loads as outputs (a component with no variables; docs/joint_loads.md).

``joint_reaction/<joint>/force`` (3, N, on the child side, ground axes), ``.../moment`` (3,
N m, about the joint centre), ``.../force_bw`` (3, body weights) and ``.../magnitude_bw``
(smooth norm ``sqrt(|F_bw|² + eps²)``, body weights): the load the parent exerts on the subtree
below the joint (:func:`ocp.model.joint_loads.joint_reaction_function`: muscles as forces along
their exact paths, contact and loop forces as external wrenches; nominal body masses).
"""
from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from .component import Base, Outputs, System

#: the quantities per joint, and the smoothing (body weights) of ``magnitude_bw``
JOINT_REACTION_OUTPUTS = ("force", "moment", "force_bw", "magnitude_bw")
JOINT_REACTION_EPS = 1e-3


class JointReactions(Base):
    name = "joint_reactions"

    def __init__(self, skeleton, muscles=None, skeleton_component=None):
        self.skeleton = skeleton
        self.muscles = muscles              # a Muscles component, or None
        self.skeleton_component = skeleton_component
        self._cache: dict[str, tuple] = {}

    @functools.cached_property
    def _paths(self):
        """The exact MusclePaths (also when the lengths are polynomial), or None."""
        from ..model.paths import MusclePaths

        if self.muscles is None:
            return None
        paths = self.muscles.paths
        return paths if isinstance(paths, MusclePaths) else MusclePaths(
            self.skeleton, [m for m in self.skeleton.spec.muscles if m.name in self.muscles.names])

    def _reaction(self, s: System, joint: str) -> tuple:
        from ..model.joint_loads import joint_reaction_function

        if self.skeleton_component is not None and self.skeleton_component.mass_parameters:
            raise KeyError("joint reactions are not available with body mass parameters")
        if self.muscles is not None and self.muscles.point_parameters:
            raise KeyError("joint reactions are not available with path point parameters")
        if joint not in self._cache:
            tension = self.muscles.values["tendon_force"] if self.muscles is not None else ca.SX(0, 1)
            f = joint_reaction_function(self.skeleton, self._paths, [joint], name=f"joint_reaction_{joint}")
            self._cache[joint] = tuple(f(s.q, s.v, s.a, tension, s.W))
        return self._cache[joint]

    def _quantity(self, s: System, joint: str, kind: str):
        force, moment = self._reaction(s, joint)
        spec = self.skeleton.spec
        force_bw = force / (spec.total_mass * float(np.linalg.norm(spec.gravity)))
        return {"force": force, "moment": moment, "force_bw": force_bw,
                "magnitude_bw": ca.sqrt(ca.sumsqr(force_bw) + JOINT_REACTION_EPS**2)}[kind]

    def outputs(self, s: System) -> Outputs:
        return {f"joint_reaction/{j.name}/{k}": (lambda j=j.name, k=k: self._quantity(s, j, k))
                for j in self.skeleton.spec.joints for k in JOINT_REACTION_OUTPUTS}
