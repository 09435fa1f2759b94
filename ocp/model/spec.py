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
class CouplerSpec:
    """A dependent coordinate: ``dependent = scale * function(independent)`` (OpenSim's
    CoordinateCouplerConstraint). The dependent coordinate is then not a generalized
    coordinate of the skeleton: the motions it drives are functions of the independent one."""

    name: str
    dependent: str
    independent: str
    function: Any
    scale: float = 1.0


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
    muscles: tuple[MuscleSpec, ...] = ()
    wrap_objects: tuple[WrapSpec, ...] = ()
    actuators: tuple[CoordinateActuatorSpec, ...] = ()  # OpenSim CoordinateActuators
    couplers: tuple[CouplerSpec, ...] = ()  # dependent coordinates (CoordinateCouplerConstraint)

    @property
    def coordinates(self) -> tuple[CoordinateSpec, ...]:
        """All coordinates, joint by joint in file order."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))


# ---------------------------------------------------------------------------------------------
# Muscles, muscle paths, wrap objects and coordinate actuators
# ---------------------------------------------------------------------------------------------
#: Kinds of path points (OpenSim PathPoint, ConditionalPathPoint, MovingPathPoint).
PATH_POINT_KINDS = ("fixed", "conditional", "moving")
#: Wrap-object sides (``WrapSpec.quadrant``) and ellipsoid wrapping methods (``PathWrapSpec.method``).
QUADRANTS = ("all", "x", "-x", "y", "-y", "z", "-z")
WRAP_METHODS = ("hybrid", "midpoint", "axial")
#: Wrap object types (OpenSim WrapCylinder, WrapSphere, WrapEllipsoid, WrapTorus).
WRAP_TYPES = ("cylinder", "sphere", "ellipsoid", "torus")
#: Wrap quadrants as OpenSim spells them canonically ("all" = no restriction).
WRAP_QUADRANTS = ("all", "x", "-x", "y", "-y", "z", "-z")


@dataclass(frozen=True)
class PathPointSpec:
    """A point of a muscle path, on `body` (OpenSim ``PathPoint`` and its subclasses).

    kind ``"fixed"``
        ``location`` (m) in the body frame.
    kind ``"conditional"``
        As fixed, but part of the path only while ``coordinate`` is within ``range``
        (rad or m; OpenSim ``ConditionalPathPoint``, inclusive with a 1e-5 tolerance).
    kind ``"moving"``
        Location in the body frame ``frame @ (x(q_x), y(q_y), z(q_z))``: each component is a
        function (:mod:`ocp.model.functions`) of its own coordinate (``x_coordinate`` …;
        ``None`` means the function is evaluated at 0, as OpenSim does) and ``frame`` is the
        pose of the point's parent frame in the body frame (identity unless the point sits on
        an offset frame). OpenSim's ``MovingPathPoint`` ignores ``location``; it is kept
        for reference only.
    """

    name: str
    body: str
    location: tuple[float, float, float]
    kind: str = "fixed"
    coordinate: str | None = None  # conditional
    range: tuple[float, float] | None = None  # conditional
    x_location: Any = None  # moving: ScalarFunction objects
    y_location: Any = None
    z_location: Any = None
    x_coordinate: str | None = None
    y_coordinate: str | None = None
    z_coordinate: str | None = None
    frame: Offset = field(default_factory=Offset)  # moving: parent frame in the body frame

    @property
    def coordinates(self) -> tuple[str, ...]:
        """Coordinates this point depends on (besides the body's pose)."""
        names = [self.coordinate] if self.kind == "conditional" else \
            [self.x_coordinate, self.y_coordinate, self.z_coordinate] if self.kind == "moving" else []
        return tuple(dict.fromkeys(n for n in names if n))


@dataclass(frozen=True)
class WrapSpec:
    """A wrap object fixed on `body` (OpenSim ``WrapCylinder``/``WrapSphere``/``WrapEllipsoid``/
    ``WrapTorus`` in a frame's ``WrapObjectSet``).

    Its frame is ``frame`` (translation (m) and body-fixed X-Y-Z rotation (rad), OpenSim's
    ``translation`` and ``xyz_body_rotation``, composed with the pose of an offset frame holding
    the wrap object if any) in the body frame. Dimensions in m: ``radius`` (cylinder, sphere),
    ``length`` (cylinder, along its z axis), ``dimensions`` (ellipsoid semi-axes along x, y, z),
    ``inner_radius`` / ``outer_radius`` (torus). ``quadrant`` restricts wrapping to one side
    (``"x"``, ``"-y"`` …, or ``"all"``).
    """

    name: str
    body: str
    type: str
    frame: Offset = field(default_factory=Offset)
    radius: float | None = None
    length: float | None = None
    dimensions: tuple[float, float, float] | None = None
    inner_radius: float | None = None
    outer_radius: float | None = None
    quadrant: str = "all"
    active: bool = True

    @property
    def translation(self) -> tuple[float, float, float]:
        return self.frame.translation

    @property
    def rotation(self) -> tuple[float, float, float]:
        return self.frame.rotation


@dataclass(frozen=True)
class PathWrapSpec:
    """A wrap object used by a muscle path (OpenSim ``PathWrap``).

    ``range`` is OpenSim's 1-based ``(start, end)`` pair of path point indices limiting the
    segments the wrap may apply to, converted to **0-based** indices into the muscle's
    ``path_points``; ``None`` means the whole path (OpenSim ``-1 -1``). ``method`` is the
    ellipsoid wrapping method (``"hybrid"``, ``"midpoint"`` or ``"axial"``).
    """

    wrap_object: str
    range: tuple[int, int] | None = None
    method: str = "hybrid"
    name: str = ""


@dataclass(frozen=True)
class MuscleSpec:
    """A muscle–tendon unit with its path (De Groote et al. 2016 parameters).

    ``type`` is the OpenSim class the muscle was read from (``DeGrooteFregly2016Muscle``,
    ``Millard2012EquilibriumMuscle``, ``Thelen2003Muscle``); the parameters are mapped onto
    those of :class:`ocp.model.muscles.MuscleParameters` (names and units as there; the
    mapping is in ``docs/muscles.md``). ``path_points`` are in path order; ``wraps`` in the
    order of the path's wrap set.
    """

    name: str
    type: str
    max_isometric_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    path_points: tuple[PathPointSpec, ...]
    wraps: tuple[PathWrapSpec, ...] = ()
    pennation_angle_at_optimal: float = 0.0
    max_contraction_velocity: float = 10.0
    tendon_strain_at_one_norm_force: float = 0.049
    passive_fiber_strain_at_one_norm_force: float = 0.6
    active_force_width_scale: float = 1.0
    fiber_damping: float = 0.0
    activation_time_constant: float = 0.015
    deactivation_time_constant: float = 0.060
    activation_dynamics_smoothing: float = 0.1
    ignore_passive_fiber_force: bool = False
    ignore_tendon_compliance: bool = False
    default_activation: float = 0.5
    min_control: float = 0.0
    max_control: float = 1.0

    #: Properties passed on to :class:`ocp.model.muscles.MuscleParameters`.
    PARAMETER_NAMES = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                       "pennation_angle_at_optimal", "max_contraction_velocity",
                       "tendon_strain_at_one_norm_force", "passive_fiber_strain_at_one_norm_force",
                       "active_force_width_scale", "fiber_damping", "activation_time_constant",
                       "deactivation_time_constant", "activation_dynamics_smoothing",
                       "ignore_passive_fiber_force", "default_activation", "min_control", "max_control")

    def parameter_record(self) -> dict[str, Any]:
        """``{"name": ..., property: value}`` for ``MuscleParameters.from_records``."""
        return {"name": self.name, **{k: getattr(self, k) for k in self.PARAMETER_NAMES}}


@dataclass(frozen=True)
class CoordinateActuatorSpec:
    """An ideal generalized-force actuator on `coordinate` (OpenSim ``CoordinateActuator``):
    force (N m or N) = ``optimal_force * control``, control in ``[min_control, max_control]``."""

    name: str
    coordinate: str
    optimal_force: float = 1.0
    min_control: float = -np.inf
    max_control: float = np.inf


def depth_first_order(joints, root: str = "ground") -> list[str]:
    """Child bodies of `joints` in depth-first order from `root` (children in joint order);
    bodies not connected to the root are left out (the callers report them)."""
    children: dict[str, list[str]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j.child)
    order: list[str] = []
    stack = list(reversed(children.get(root, [])))
    while stack:
        node = stack.pop()
        order.append(node)
        stack.extend(reversed(children.get(node, [])))
    return order
