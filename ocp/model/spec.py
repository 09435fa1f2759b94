"""Model description as plain, validated data (no CasADi, no Pinocchio).

A :class:`ModelSpec` is what a ``model.yaml`` file (see ``docs/model_yaml.md``) or an OpenSim
``.osim`` file is read into. :mod:`ocp.model.skeleton` turns it into a Pinocchio model and
symbolic CasADi Functions. SI units throughout: m, kg, s, rad, N.

Frames follow OpenSim's conventions: a joint connects a *parent frame* (an offset of the parent
body frame) to a *child frame* (an offset of the child body frame); offsets are given as a
translation (m) and a body-fixed X-Y-Z Euler rotation (rad), as in OpenSim's
``PhysicalOffsetFrame``. Gravity defaults to OpenSim's ``[0, -9.80665, 0]`` (y up).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Joint types and the elementary motions they expand to, in the order they are applied
#: (child frame relative to parent frame). Each entry is (kind, axis, coordinate slot); "P" is a
#: translation along the axis, "R" a rotation about the axis (axes in the moving frame, so
#: rotations are body-fixed). Coordinate slots index the joint's coordinate list, in OpenSim's
#: order for that joint type.
_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
JOINT_MOTIONS: dict[str, tuple[tuple[str, tuple[float, float, float] | None, int], ...]] = {
    "revolute": (("R", None, 0),),
    "prismatic": (("P", None, 0),),
    # OpenSim PlanarJoint: coordinates (rz, tx, ty); translations in the parent frame, then rz.
    "planar": (("P", _X, 1), ("P", _Y, 2), ("R", _Z, 0)),
    # OpenSim FreeJoint: coordinates (rx, ry, rz, tx, ty, tz); body-fixed X-Y-Z Euler angles.
    "free": (("P", _X, 3), ("P", _Y, 4), ("P", _Z, 5), ("R", _X, 0), ("R", _Y, 1), ("R", _Z, 2)),
    # OpenSim BallJoint coordinates: body-fixed X-Y-Z Euler angles (rx, ry, rz).
    "ball": (("R", _X, 0), ("R", _Y, 1), ("R", _Z, 2)),
    # OpenSim UniversalJoint: rotation about x, then about the new y.
    "universal": (("R", _X, 0), ("R", _Y, 1)),
    "weld": (),
    # "custom": motions come from JointSpec.transforms.
    "custom": (),
}
JOINT_COORDINATE_COUNT = {"revolute": 1, "prismatic": 1, "planar": 3, "free": 6, "ball": 3,
                          "universal": 2, "weld": 0}


@dataclass(frozen=True)
class Offset:
    """A frame fixed on a body: translation (m) and body-fixed X-Y-Z Euler rotation (rad)."""

    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def matrix(self) -> np.ndarray:
        """4x4 homogeneous transform of this frame in its body frame."""
        T = np.eye(4)
        T[:3, :3] = euler_xyz(self.rotation)
        T[:3, 3] = self.translation
        return T


def euler_xyz(angles) -> np.ndarray:
    """Rotation matrix of body-fixed X-Y-Z Euler angles (rad): Rx(a) @ Ry(b) @ Rz(c)."""
    return axis_rotation(_X, angles[0]) @ axis_rotation(_Y, angles[1]) @ axis_rotation(_Z, angles[2])


def axis_rotation(axis, angle: float) -> np.ndarray:
    """Rotation matrix of `angle` (rad) about the unit vector `axis` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


@dataclass(frozen=True)
class BodySpec:
    """A rigid body: mass (kg), centre of mass (m, body frame), inertia about the centre of mass
    (kg m², body axes, full symmetric 3x3)."""

    name: str
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[tuple[float, float, float], ...]


@dataclass(frozen=True)
class CoordinateSpec:
    """A generalized coordinate (rad for rotations, m for translations)."""

    name: str
    range: tuple[float, float] = (-np.pi, np.pi)
    default: float = 0.0
    locked: bool = False
    clamped: bool = False
    motion: str = "rotational"  # "rotational" (rad) or "translational" (m)


@dataclass(frozen=True)
class TransformSpec:
    """One elementary motion of a custom joint: a rotation about / translation along `axis`
    (unit vector in the moving frame) by ``function(coordinate)``.

    `function` is an object from :mod:`ocp.model.functions` (callable on floats and CasADi
    symbols); ``coordinate`` is ``None`` for a constant function.
    """

    kind: str  # "R" or "P"
    axis: tuple[float, float, float]
    coordinate: str | None
    function: Any


@dataclass(frozen=True)
class JointSpec:
    """A joint between `parent` and `child` bodies ("ground" is the fixed world body)."""

    name: str
    type: str
    parent: str
    child: str
    parent_frame: Offset = field(default_factory=Offset)
    child_frame: Offset = field(default_factory=Offset)
    coordinates: tuple[CoordinateSpec, ...] = ()
    axis: tuple[float, float, float] | None = None  # revolute / prismatic, in the joint frame
    transforms: tuple[TransformSpec, ...] = ()  # custom joints


@dataclass(frozen=True)
class PointSpec:
    """A named point (marker) fixed on a body; `location` in m, body frame."""

    name: str
    body: str
    location: tuple[float, float, float]


@dataclass(frozen=True)
class HalfSpaceSpec:
    """A contact half-space fixed on a body; its outward normal is the frame's -x axis
    rotated as OpenSim's ContactHalfSpace (see :mod:`ocp.model.contact`)."""

    name: str
    body: str
    frame: Offset


@dataclass(frozen=True)
class ContactSphereSpec:
    """A contact sphere on a body (centre `location`, m, body frame) against a half-space.

    `parameters` holds the SmoothSphereHalfSpaceForce parameters (see
    :class:`ocp.model.contact.SmoothContactParameters`), radius included.
    """

    name: str
    body: str
    location: tuple[float, float, float]
    half_space: str
    parameters: dict[str, float]


@dataclass(frozen=True)
class ModelSpec:
    """A whole model. Bodies and joints are in tree order (every parent before its children)."""

    name: str
    bodies: tuple[BodySpec, ...]
    joints: tuple[JointSpec, ...]
    points: tuple[PointSpec, ...] = ()
    half_spaces: tuple[HalfSpaceSpec, ...] = ()
    contact_spheres: tuple[ContactSphereSpec, ...] = ()
    gravity: tuple[float, float, float] = (0.0, -9.80665, 0.0)
    source: str = ""  # file the model came from, for messages

    @property
    def coordinates(self) -> tuple[CoordinateSpec, ...]:
        """All coordinates, joint by joint in file order."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))
