"""Read OpenSim 4.x ``.osim`` model files into :class:`~ocp.model.spec.ModelSpec`.

Read: ground, bodies, joints with their coordinates, gravity, markers, smooth sphere–half-space
contacts, muscles (``DeGrooteFregly2016Muscle``, ``Millard2012EquilibriumMuscle``,
``Thelen2003Muscle``, mapped onto De Groote parameters as in ``docs/muscles.md``) with their
``GeometryPath`` (``PathPoint``, ``ConditionalPathPoint``, ``MovingPathPoint``; ``PathWrap`` over
``WrapCylinder``, ``WrapSphere``, ``WrapEllipsoid``, ``WrapTorus`` in the frames'
``WrapObjectSet``), and ``CoordinateActuator`` s. Everything else in the file (other actuators and
forces, constraints, controllers, other wrap object types, probes, prescribed coordinate motion)
is ignored and listed in **one** :func:`warnings.warn` per file (category
:class:`UnsupportedOsimWarning`). Problems that would change the kinematics, the mass
properties or a muscle (unknown joint types, unresolvable frames, bad numbers, a joint graph that
is not a tree rooted at ground, a muscle on a missing body, coordinate or wrap object,
non-positive forces or lengths) raise :class:`ocp.errors.InputError` naming the file and the
element, e.g. ``models/opensim/arm26.osim: /jointset/r_elbow/SpatialTransform/rotation1/axis``.

Safe parsing
------------
``.osim`` files are XML. If the optional package ``defusedxml`` is importable it parses the
file (with DTDs, entities and external references forbidden). Otherwise the standard library
parser is used after a guard that rejects any file with a document type declaration
(``<!DOCTYPE``, where ``<!ENTITY`` declarations live; OpenSim never writes one), found by an
expat pre-scan of the prolog in the file's own encoding (so a UTF-16 file cannot hide it), which
rules out entity-expansion ("billion laughs") and external entity attacks; the standard library
parser does not fetch external resources itself.

OpenSim semantics (verified numerically against opensim 4.6 in tests/unit/test_osim.py)
------------------------------------------------------------------------------------------
Frames
    A joint connects its parent frame to its child frame (``socket_parent_frame`` /
    ``socket_child_frame``), usually ``PhysicalOffsetFrame`` s in the joint's ``<frames>``:
    a translation and a body-fixed X-Y-Z rotation (``orientation``) relative to
    ``socket_parent`` (a body, ground or another offset frame). Socket paths are absolute
    (``/bodyset/pelvis``) or relative to the component owning the socket (``ground_offset``
    for a joint, ``../../../bodyset/pelvis`` for a joint's offset frame).
PinJoint
    One coordinate: rotation about the common z axis of the joint frames.
SliderJoint
    One coordinate: translation along the common x axis.
PlanarJoint
    Coordinates (rz, tx, ty): translation (tx, ty) along the parent joint frame's x, y axes,
    then rotation rz about z.
BallJoint, GimbalJoint
    Coordinates (rx, ry, rz): body-fixed X-Y-Z Euler angles, R = Rx(rx) Ry(ry) Rz(rz).
UniversalJoint
    Coordinates (rx, ry): rotation about x, then about the new y.
FreeJoint
    Coordinates (rx, ry, rz, tx, ty, tz): translation in the parent joint frame and body-fixed
    X-Y-Z Euler angles.
WeldJoint
    No coordinate.
CustomJoint
    ``SpatialTransform`` with ``rotation1..3`` and ``translation1..3`` (``TransformAxis``:
    ``coordinates``, ``axis``, function of the coordinate). Simbody's ``FunctionBased``
    mobilizer gives the child joint frame M in the parent joint frame F as::

        R_FM = R(a1, f1) R(a2, f2) R(a3, f3)        (a_i = axis_i / |axis_i|)
        p_FM = f4 a4 + f5 a5 + f6 a6                 (expressed in F)

    i.e. the three rotations are *body-fixed* (each about its axis in the frame produced by
    the previous rotations, axes taken numerically as written), applied in the order
    rotation1, rotation2, rotation3, and the translations are along the axes as written *in
    the parent frame F*, i.e. applied before the rotations. As a chain of elementary motions
    (:class:`~ocp.model.spec.TransformSpec`, axes in the moving frame) this is
    ``P(a4) P(a5) P(a6) R(a1) R(a2) R(a3)``, which is what is stored. Axes with a ``Constant``
    function are kept as constant transforms (coordinate ``None``) unless the constant is 0, in
    which case they are dropped. A missing function is ``LinearFunction 1 0`` for an axis with a
    coordinate and ``Constant 0`` without (as in OpenSim).

    The joint's coordinates are those of the transform axes in their order of first
    appearance (OpenSim reorders the ``<coordinates>`` list this way), followed by any coordinate
    listed in ``<coordinates>`` that drives no axis. A coordinate is "rotational" when it drives
    a rotation axis with a linear function of slope ±1, "translational" when it drives a
    translation axis so, and otherwise (OpenSim's ``Coupled``) "rotational" if it appears on any
    rotation axis, else "translational".

Speeds
    Positions agree with OpenSim for every joint type, and for all joints except BallJoint and
    FreeJoint OpenSim's coordinate speeds are the coordinates' time derivatives, as in sinew.
    For **BallJoint and FreeJoint, OpenSim's speeds of the three rotational coordinates are the
    angular velocity of the child joint frame relative to the parent joint frame, expressed in
    the parent frame** (Simbody's Ball/Free mobilizers), not the Euler angle rates sinew uses:
    ``w = E(q) q̇`` with ``E = [x, Rx(rx) y, Rx(rx) Ry(ry) z]``. OpenSim speeds, accelerations
    and generalized forces of those coordinates must be converted (``τ_sinew = Eᵀ τ_OpenSim``);
    the Euler angles themselves are the same.

Coordinates keep OpenSim's defaults when a property is absent: default value 0, range
[-10, 10], not clamped, not locked. Bodies and joints are stored in depth-first tree order from
ground (children in file order), so ``spec.coordinates`` may be ordered differently from
OpenSim's ``CoordinateSet`` (match them by name). Contact spheres are named after their
``SmoothSphereHalfSpaceForce``; markers become :class:`~ocp.model.spec.PointSpec` s.
"""
from __future__ import annotations

import math
import warnings
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, suggest
from .functions import (
    OSIM_FUNCTION_TAGS,
    Constant,
    Linear,
    find_osim_function,
    function_from_osim,
)
from .load import CONTACT_PARAMETERS, GROUND, check_moved_mass, check_unique_names, inertia_matrix
from .load_muscles import CHECK_MESSAGES, MUSCLE_CHECKS, value_ok
from .spec import (
    BodySpec,
    ContactSphereSpec,
    CoordinateActuatorSpec,
    CoordinateSpec,
    CouplerSpec,
    HalfSpaceSpec,
    JointSpec,
    ModelSpec,
    MuscleSpec,
    Offset,
    PathPointSpec,
    PathWrapSpec,
    PointSpec,
    TransformSpec,
    WRAP_METHODS,
    WrapSpec,
    depth_first_order,
)

__all__ = ["UnsupportedOsimWarning", "load_osim"]


class UnsupportedOsimWarning(UserWarning):
    """Parts of an ``.osim`` file that sinew does not read (muscles, actuators, constraints…)."""


#: OpenSim joint element → (ModelSpec type, motion kinds of its coordinates, axis).
_JOINTS: dict[str, tuple[str, tuple[str, ...], tuple[float, float, float] | None]] = {
    "PinJoint": ("revolute", ("rotational",), (0.0, 0.0, 1.0)),
    "SliderJoint": ("prismatic", ("translational",), (1.0, 0.0, 0.0)),
    "PlanarJoint": ("planar", ("rotational", "translational", "translational"), None),
    "WeldJoint": ("weld", (), None),
    "FreeJoint": ("free", ("rotational",) * 3 + ("translational",) * 3, None),
    "BallJoint": ("ball", ("rotational",) * 3, None),
    "GimbalJoint": ("custom", ("rotational",) * 3, None),  # body-fixed XYZ, as a chain
    "UniversalJoint": ("universal", ("rotational",) * 2, None),
    "CustomJoint": ("custom", (), None),
}
_TRANSFORM_AXES = ("rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3")
_DEFAULT_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)) * 2
_FRAME_TAGS = ("Ground", "Body", "PhysicalOffsetFrame")
_COORDINATE_DEFAULT_RANGE = (-10.0, 10.0)  # OpenSim's Coordinate default
_CONTACT_UNITS = {"radius": "m", "stiffness": "N/m^2", "dissipation": "s/m", "transition_velocity": "m/s",
                  "constant_contact_force": "N"}
#: Top-level sets whose objects are all ignored (everything in them is listed in the warning).
_IGNORED_SETS = ("ConstraintSet", "ControllerSet", "ProbeSet")
#: Elements inside ForceSet / components that are read (the rest is listed in the warning).
_READ_COMPONENTS = ("SmoothSphereHalfSpaceForce", "PhysicalOffsetFrame", "Marker", "ContactSphere",
                    "ContactHalfSpace", *_JOINTS, "Body")
#: Muscle classes that are read (mapped onto De Groote et al. 2016 parameters, see docs/muscles.md).
_MUSCLES = ("DeGrooteFregly2016Muscle", "Millard2012EquilibriumMuscle", "Thelen2003Muscle")
#: Wrap object elements → WrapSpec type.
_WRAP_TYPES = {"WrapCylinder": "cylinder", "WrapSphere": "sphere", "WrapEllipsoid": "ellipsoid", "WrapTorus": "torus"}
_READ_COMPONENTS = _READ_COMPONENTS + _MUSCLES + ("CoordinateActuator",)


# ---------------------------------------------------------------------------------------------
# XML parsing
# ---------------------------------------------------------------------------------------------
def _parse(path: Path):
    """The root element of `path`, parsed safely (see the module docstring)."""
    if not path.is_file():
        raise InputError(str(path), "file not found" if not path.exists() else "not a file")
    data = path.read_bytes()
    try:
        import defusedxml.ElementTree as DET  # type: ignore[import-not-found]
        from defusedxml import DefusedXmlException  # type: ignore[import-not-found]
    except ImportError:
        DET = None
    if DET is not None:
        try:
            root = DET.fromstring(data, forbid_dtd=True, forbid_entities=True, forbid_external=True)
            _check_depth(path, root)
            return root
        except DefusedXmlException as exc:
            raise InputError(str(path), f"refusing to parse XML with DTD or entity declarations ({exc})") from None
        except DET.ParseError as exc:
            raise _syntax_error(path, exc) from None
    import xml.etree.ElementTree as ET

    try:
        doctype = _has_doctype(data)
    except (LookupError, ValueError) as exc:  # unknown or unsupported encoding in the XML declaration
        raise InputError(str(path), f"cannot decode the XML: {exc}") from None
    if doctype:
        raise InputError(str(path), "refusing to parse XML with a <!DOCTYPE> or <!ENTITY> declaration "
                                    "(OpenSim never writes them; they allow entity-expansion attacks)")
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise _syntax_error(path, exc) from None
    except (LookupError, ValueError) as exc:
        raise InputError(str(path), f"cannot decode the XML: {exc}") from None
    _check_depth(path, root)
    return root


#: Deepest element nesting read (OpenSim files nest about 13 levels; the readers recurse into them).
MAX_XML_DEPTH = 100


def _check_depth(path: Path, root) -> None:
    stack = [(root, 1)]
    while stack:
        element, depth = stack.pop()
        if depth > MAX_XML_DEPTH:
            raise InputError(str(path), f"XML elements nested more than {MAX_XML_DEPTH} levels deep (<{element.tag}>); "
                                        "OpenSim files nest about 13")
        stack.extend((child, depth + 1) for child in element)


class _Prolog(Exception):
    """Raised by the pre-scan of :func:`_has_doctype`: a document type declaration, or the root
    element (the end of the prolog)."""


def _has_doctype(data: bytes) -> bool:
    """Whether the XML prolog of `data` holds a document type declaration (the only place entities
    can be declared). expat reads the prolog in the file's own encoding (a byte search would miss
    a UTF-16 ``<!DOCTYPE``) and stops at the root element; syntax errors are left to the parse."""
    import xml.parsers.expat

    def found(*_):
        raise _Prolog(True)

    def root(*_):
        raise _Prolog(False)

    parser = xml.parsers.expat.ParserCreate()
    parser.StartDoctypeDeclHandler = found
    parser.EntityDeclHandler = found
    parser.StartElementHandler = root
    try:
        parser.Parse(data, True)
    except _Prolog as answer:
        return answer.args[0]
    except xml.parsers.expat.ExpatError:
        pass
    return False


def _syntax_error(path: Path, exc) -> InputError:
    line, column = getattr(exc, "position", (None, None))
    where = f"{path}:{line}:{column + 1}" if line is not None else str(path)
    return InputError(where, f"XML syntax error: {exc}")


def _children(element) -> list:
    return [c for c in element if isinstance(c.tag, str)]


# ---------------------------------------------------------------------------------------------
# Reader
# ---------------------------------------------------------------------------------------------
class _Osim:
    """One .osim file: typed access to elements with ``file: /component/path`` error messages."""

    def __init__(self, path: Path):
        self.path = path
        root = _parse(path)
        if root.tag == "OpenSimDocument":
            model = root.find("Model")
            if model is None:
                raise InputError(str(path), "<OpenSimDocument> holds no <Model>")
            version = root.get("Version", "")
            if version.isdigit() and int(version) < 30000:
                self.old_format(version)
        elif root.tag == "Model":
            model = root
        else:
            raise InputError(str(path), f"not an OpenSim model file: root element is <{root.tag}>, "
                                        "expected <OpenSimDocument> or <Model>")
        self.model = model
        self.paths: dict[int, str] = {}  # id(element) → component path (named elements)
        self.xml_paths: dict[int, str] = {}  # id(element) → path for messages (all elements)
        self.components: dict[str, Any] = {}  # component path → element
        self._index(model, "", "")
        self.ignored: Counter = Counter()
        self.ignored_names: dict[str, list[str]] = {}

    def old_format(self, version: str = ""):
        raise InputError(str(self.path), f"OpenSim 3.x model file{f' (Version {version})' if version else ''}: "
                                         "joints nested in bodies are not read; convert it to the 4.x format "
                                         "with OpenSim 4 (e.g. `opensim.Model(path).printToXML(new_path)`)")

    def _index(self, element, path: str, xml_path: str) -> None:
        for child in _children(element):
            if child.tag == "defaults":  # prototypes of default property values, not components
                continue
            name = child.get("name")
            child_path = f"{path}/{name}" if name is not None else path
            if name is not None:
                self.paths[id(child)] = child_path
                self.components.setdefault(child_path, child)
            child_xml = child_path if name is not None else f"{xml_path}/{child.tag}"
            self.xml_paths[id(child)] = child_xml
            self._index(child, child_path, child_xml)
        if not path and element.find("Ground") is not None and element.find("Ground").get("name") is None:
            self.components.setdefault(f"/{GROUND}", element.find("Ground"))  # OpenSim's default name

    # -- locations and errors
    def where(self, element=None, *tags: str) -> str:
        base = self.xml_paths.get(id(element), f"<{element.tag}>") if element is not None else ""
        return f"{self.path}: {'/'.join([base or '', *tags]).rstrip('/') or '/'}"

    def fail(self, element, tags: tuple[str, ...] | str, message: str):
        tags = (tags,) if isinstance(tags, str) else tags
        raise InputError(self.where(element, *tags), message)

    def ignore(self, category: str, name: str | None) -> None:
        self.ignored[category] += 1
        if name:
            self.ignored_names.setdefault(category, []).append(name)

    # -- typed values
    def text(self, element, tag: str) -> str | None:
        child = element.find(tag)
        return None if child is None else (child.text or "").strip()

    def numbers(self, element, tag: str, n: int | None, default: tuple[float, ...] | None = None,
                unit: str = "") -> tuple[float, ...]:
        text = self.text(element, tag)
        if text is None:
            if default is None:
                self.fail(element, tag, "missing required element")
            return default
        try:
            values = tuple(float(w) for w in text.split())
        except ValueError:
            self.fail(element, tag, f"expected {n or 'some'} number(s){f' in {unit}' if unit else ''}, got {text!r}")
        if n is not None and len(values) != n:
            self.fail(element, tag,
                      f"expected {n} number(s){f' in {unit}' if unit else ''}, got {len(values)}: {text!r}")
        if not all(math.isfinite(v) for v in values):
            self.fail(element, tag, f"expected finite numbers, got {text!r}")
        return values

    def number(self, element, tag: str, default: float | None = None, unit: str = "") -> float:
        return self.numbers(element, tag, 1, None if default is None else (default,), unit)[0]

    def boolean(self, element, tag: str, default: bool) -> bool:
        text = self.text(element, tag)
        if text is None or text == "":
            return default
        if text.lower() in ("true", "1"):
            return True
        if text.lower() in ("false", "0"):
            return False
        self.fail(element, tag, f"expected true or false, got {text!r}")

    # -- frames
    def resolve(self, reference: str, owner, tag: str):
        """The component element a socket path names (absolute, or relative to `owner`)."""
        if reference is None or reference == "":
            self.fail(owner, tag, "missing socket path")
        if reference.startswith("/"):
            parts: list[str] = []
        else:
            parts = [p for p in self.paths.get(id(owner), "").split("/") if p]
        for piece in reference.split("/"):
            if piece in ("", "."):
                continue
            if piece == "..":
                if parts:
                    parts.pop()
                continue
            parts.append(piece)
        found = self.components.get("/" + "/".join(parts))
        if found is None and "/" not in reference:  # legacy: a bare name
            matches = [e for p, e in self.components.items() if p.rsplit("/", 1)[-1] == reference
                       and e.tag in _FRAME_TAGS]
            if len(matches) == 1:
                found = matches[0]
        if found is None:
            self.fail(owner, tag, f"no component at path {reference!r}")
        return found

    def frame(self, reference: str, owner, tag: str, _seen: tuple = ()) -> tuple[str, np.ndarray, Offset]:
        """(body name, 4x4 pose of the frame in the body frame, the same as an Offset)."""
        element = self.resolve(reference, owner, tag)
        if element.tag == "Ground":
            return GROUND, np.eye(4), Offset()
        if element.tag == "Body":
            return element.get("name"), np.eye(4), Offset()
        if element.tag != "PhysicalOffsetFrame":
            self.fail(owner, tag, f"{reference!r} is a <{element.tag}>, expected a Body, Ground or "
                                  "PhysicalOffsetFrame")
        if id(element) in _seen:
            self.fail(element, "socket_parent", "offset frames refer to each other in a cycle")
        if len(_seen) >= MAX_XML_DEPTH:
            self.fail(element, "socket_parent", f"a chain of more than {MAX_XML_DEPTH} offset frames")
        own = Offset(self.numbers(element, "translation", 3, (0.0, 0.0, 0.0), "m"),
                     self.numbers(element, "orientation", 3, (0.0, 0.0, 0.0), "rad"))
        body, pose, parent_offset = self.frame(self.text(element, "socket_parent"), element, "socket_parent",
                                               _seen + (id(element),))
        if parent_offset == Offset():
            return body, own.matrix(), own
        pose = pose @ own.matrix()
        return body, pose, offset_from_matrix(pose)


def offset_from_matrix(T: np.ndarray) -> Offset:
    """The Offset (translation, body-fixed XYZ angles) of a 4x4 homogeneous transform."""
    R = T[:3, :3]
    b = math.asin(max(-1.0, min(1.0, R[0, 2])))
    if abs(R[0, 2]) < 1.0 - 1e-12:
        a = math.atan2(-R[1, 2], R[2, 2])
        c = math.atan2(-R[0, 1], R[0, 0])
    else:  # gimbal lock: only a ± c is defined; put it all in a
        a = math.atan2(R[2, 1], R[1, 1])
        c = 0.0
    return Offset(tuple(float(v) for v in T[:3, 3]), (a, b, c))


# ---------------------------------------------------------------------------------------------
# Bodies, coordinates, joints
# ---------------------------------------------------------------------------------------------
def _bodies(r: _Osim) -> list[BodySpec]:
    objects = r.model.find("BodySet/objects")
    components = r.model.find("components")
    elements = _children(objects) if objects is not None else []
    elements += [c for c in _children(components) if c.tag == "Body"] if components is not None else []
    out = []
    for element in elements:
        if element.tag != "Body":
            r.fail(element, (), f"unsupported body type <{element.tag}>")
        name = element.get("name")
        if not name:
            r.fail(element, (), "body without a name")
        if name == GROUND:
            r.fail(element, (), "a body cannot be named 'ground' (that is the fixed world frame)")
        if element.find("Joint") is not None:
            r.old_format()
        mass = r.number(element, "mass", unit="kg")
        if mass < 0:
            r.fail(element, "mass", f"expected a mass >= 0 kg, got {mass}")
        com = r.numbers(element, "mass_center", 3, (0.0, 0.0, 0.0), "m")
        I = inertia_matrix(r.numbers(element, "inertia", 6, (0.0,) * 6, "kg m^2 (Ixx Iyy Izz Ixy Ixz Iyz)"))
        _check_inertia(r, element, I)
        out.append(BodySpec(name, mass, com, tuple(map(tuple, I))))
        # wrap objects: read by _wrap_objects
    if not out:
        r.fail(None, "bodyset", "the model has no bodies")
    return out


def _check_inertia(r: _Osim, element, I: np.ndarray) -> None:
    """Positive semidefinite and the triangle inequality (Simbody's test); zero is allowed."""
    scale = max(float(np.abs(I).max()), 1e-300)
    e1, e2, e3 = sorted(float(e) for e in np.linalg.eigvalsh(I))
    if e1 < -1e-12 * scale:
        r.fail(element, "inertia", f"inertia has a negative principal moment ({[e1, e2, e3]} kg m^2)")
    if e1 + e2 < e3 - 1e-9 * scale:
        r.fail(element, "inertia", f"principal moments {[e1, e2, e3]} kg m^2 violate the triangle inequality "
                                   "I1 + I2 >= I3 (no rigid body has them)")


def _coordinate(r: _Osim, element, motion: str) -> CoordinateSpec:
    lo, hi = r.numbers(element, "range", 2, _COORDINATE_DEFAULT_RANGE, "rad or m")
    if lo > hi:
        r.fail(element, "range", f"lower bound {lo} exceeds upper bound {hi}")
    if r.boolean(element, "prescribed", False) and element.find("prescribed_function") is not None \
            and _children(element.find("prescribed_function")):
        r.ignore("prescribed coordinate motions", element.get("name"))
    return CoordinateSpec(name=element.get("name"), range=(lo, hi),
                          default=r.number(element, "default_value", 0.0),
                          locked=r.boolean(element, "locked", False),
                          clamped=r.boolean(element, "clamped", False), motion=motion)


def _listed_coordinates(r: _Osim, joint) -> list:
    listed = joint.find("coordinates")
    out = []
    for c in _children(listed) if listed is not None else []:
        if c.tag != "Coordinate":
            r.fail(joint, "coordinates", f"expected <Coordinate> elements, got <{c.tag}>")
        if not c.get("name"):
            r.fail(joint, "coordinates", "coordinate without a name")
        out.append(c)
    return out


def _axis_element(r: _Osim, st, i: int):
    """(coordinate names, raw axis, function, TransformAxis element or None) of axis i."""
    name = _TRANSFORM_AXES[i]
    found = [c for c in _children(st) if c.tag == "TransformAxis" and c.get("name") == name]
    if len(found) > 1:
        r.fail(st, name, f"{len(found)} TransformAxis elements named {name!r}")
    ta = found[0] if found else None
    if ta is None:
        return [], _DEFAULT_AXES[i], Constant(0.0), None
    coords = (r.text(ta, "coordinates") or "").split()
    axis = r.numbers(ta, "axis", 3, _DEFAULT_AXES[i])
    fn_elements = [c for c in _children(ta) if c.tag not in ("coordinates", "axis")]
    where = r.where(ta)
    if len(fn_elements) > 1:
        r.fail(ta, (), f"expected one function element, found {', '.join(c.tag for c in fn_elements)}")
    if not fn_elements:
        fn = Linear(1.0, 0.0) if coords else Constant(0.0)
    else:
        fn_element = fn_elements[0]
        if fn_element.tag not in OSIM_FUNCTION_TAGS:
            r.fail(ta, fn_element.tag, f"unsupported OpenSim function <{fn_element.tag}>; supported: "
                                        f"{', '.join(OSIM_FUNCTION_TAGS)}")
        fn = function_from_osim(fn_element, f"{where}/{fn_element.tag}")
    if len(coords) > 1:
        r.fail(ta, "coordinates", f"functions of several coordinates ({', '.join(coords)}) are not supported")
    return coords, axis, fn, ta


def _custom_joint(r: _Osim, joint, gimbal: bool = False
                  ) -> tuple[tuple[CoordinateSpec, ...], tuple[TransformSpec, ...]]:
    listed = _listed_coordinates(r, joint)
    if gimbal:  # Simbody Gimbal: body-fixed X-Y-Z rotations by the 3 coordinates
        if len(listed) != 3:
            r.fail(joint, "coordinates", f"a GimbalJoint has 3 coordinates, got {len(listed)}")
        coords = tuple(_coordinate(r, c, "rotational") for c in listed)
        transforms = tuple(TransformSpec("R", axis, c.name, Linear(1.0, 0.0))
                           for axis, c in zip(_DEFAULT_AXES[:3], coords))
        return coords, transforms
    st = joint.find("SpatialTransform")
    if st is None:
        r.fail(joint, "SpatialTransform", "a CustomJoint needs a <SpatialTransform>")
    axes = [_axis_element(r, st, i) for i in range(6)]
    for start in (0, 3):  # OpenSim refuses collinear axes within the rotations / translations
        for i in range(start, start + 3):
            a = np.asarray(axes[i][1], dtype=float)
            for j in range(i + 1, start + 3):
                if np.linalg.norm(np.cross(a, axes[j][1])) < 1e-5:
                    r.fail(st, (), f"{_TRANSFORM_AXES[i]} and {_TRANSFORM_AXES[j]} have collinear axes "
                                   "(OpenSim refuses to load such a CustomJoint)")
    order: list[str] = []  # coordinates in order of first appearance (OpenSim reorders them so)
    for coords, *_ in axes:
        for c in coords:
            if c not in order:
                order.append(c)
    # Motion types, with OpenSim's rule (CustomJoint::constructCoordinates).
    motion: dict[str, str] = {}
    for name in order:
        mt = None
        for i, (coords, _, fn, _) in enumerate(axes):
            if name in coords:
                if isinstance(fn, Linear) and fn.slope in (1.0, -1.0):
                    mt = "rotational" if i < 3 else "translational"
                elif mt is None:
                    mt = "coupled"
        if mt == "coupled":
            mt = "rotational" if any(name in axes[i][0] for i in range(3)) else "translational"
        motion[name] = mt
    by_name = {c.get("name"): c for c in listed}
    coordinates = []
    for name in order:
        if name in by_name:
            coordinates.append(_coordinate(r, by_name[name], motion[name]))
        else:  # OpenSim creates a coordinate with default properties
            coordinates.append(CoordinateSpec(name, _COORDINATE_DEFAULT_RANGE, motion=motion[name]))
    for c in listed:  # listed but driving no axis: still a coordinate of the joint
        if c.get("name") not in order:
            coordinates.append(_coordinate(r, c, "rotational"))
    transforms = []
    for i in (3, 4, 5, 0, 1, 2):  # translations (parent frame) first, then body-fixed rotations
        coords, axis, fn, _ = axes[i]
        unit = tuple(float(v) for v in np.asarray(axis, dtype=float) / np.linalg.norm(axis))
        kind = "R" if i < 3 else "P"
        if isinstance(fn, Constant):
            if fn.value != 0.0:
                transforms.append(TransformSpec(kind, unit, None, fn))
            continue
        if not coords:
            r.fail(axes[i][3], (), f"a <{type(fn).__name__}> needs a coordinate (only a Constant needs none)")
        transforms.append(TransformSpec(kind, unit, coords[0], fn))
    return tuple(coordinates), tuple(transforms)


def _joints(r: _Osim, body_names: set[str]) -> list[JointSpec]:
    elements = []
    jointset = r.model.find("JointSet/objects")
    elements += _children(jointset) if jointset is not None else []
    components = r.model.find("components")
    elements += [c for c in _children(components) if c.tag in _JOINTS] if components is not None else []
    out = []
    for joint in elements:
        if joint.tag not in _JOINTS:
            r.fail(joint, (), f"unsupported joint type <{joint.tag}>; supported: {', '.join(_JOINTS)}")
        name = joint.get("name")
        if not name:
            r.fail(joint, (), "joint without a name")
        jtype, motions, axis = _JOINTS[joint.tag]
        parent, _, parent_frame = r.frame(r.text(joint, "socket_parent_frame"), joint, "socket_parent_frame")
        child, _, child_frame = r.frame(r.text(joint, "socket_child_frame"), joint, "socket_child_frame")
        if child == GROUND:
            r.fail(joint, "socket_child_frame", "ground as a joint's child (a reversed joint) is not supported; "
                                                "swap the joint's parent and child frames")
        if parent == child:
            r.fail(joint, "socket_child_frame", f"the joint connects body '{child}' to itself")
        transforms: tuple[TransformSpec, ...] = ()
        if joint.tag == "CustomJoint" or joint.tag == "GimbalJoint":
            coords, transforms = _custom_joint(r, joint, gimbal=joint.tag == "GimbalJoint")
        else:
            listed = _listed_coordinates(r, joint)
            if len(listed) != len(motions):
                r.fail(joint, "coordinates", f"a {joint.tag} has {len(motions)} coordinate(s), got {len(listed)}")
            coords = tuple(_coordinate(r, c, m) for c, m in zip(listed, motions))
        out.append(JointSpec(name=name, type=jtype, parent=parent, child=child, parent_frame=parent_frame,
                             child_frame=child_frame, coordinates=coords, axis=axis, transforms=transforms))
    return out


def _tree_order(r: _Osim, bodies: list[BodySpec], joints: list[JointSpec]) -> list[str]:
    """Bodies in depth-first order from ground (children in file order)."""
    parent_of: dict[str, JointSpec] = {}
    for j in joints:
        if j.child in parent_of:
            r.fail(None, f"jointset/{j.name}", f"body '{j.child}' is already the child of joint "
                                               f"'{parent_of[j.child].name}'; closed loops are not supported "
                                               "(each body must be the child of exactly one joint)")
        parent_of[j.child] = j
    for b in bodies:
        if b.name not in parent_of:
            r.fail(None, f"bodyset/{b.name}", "body is not the child of any joint (OpenSim would add a free "
                                              "joint to ground; add one, e.g. a FreeJoint or WeldJoint)")
    known = {GROUND, *(b.name for b in bodies)}
    for j in joints:
        for side, body in (("socket_parent_frame", j.parent), ("socket_child_frame", j.child)):
            if body not in known:
                r.fail(None, f"jointset/{j.name}/{side}", f"frame is on unknown body '{body}'")
    order = depth_first_order(joints, GROUND)
    missing = [b.name for b in bodies if b.name not in set(order)]
    if missing:
        chain, node = [missing[0]], missing[0]
        while node in parent_of and parent_of[node].parent not in chain:
            node = parent_of[node].parent
            chain.append(node)
        r.fail(None, f"jointset/{parent_of[missing[0]].name}",
               f"bodies {', '.join(missing)} are not connected to ground (joints form a cycle: "
               f"{' -> '.join(chain)}; reversed joints are not supported)")
    return order


# ---------------------------------------------------------------------------------------------
# Markers and contact
# ---------------------------------------------------------------------------------------------
def _point_in_body(r: _Osim, element, frame_tag: str) -> tuple[str, tuple[float, float, float]]:
    body, pose, _ = r.frame(r.text(element, frame_tag), element, frame_tag)
    location = np.array(r.numbers(element, "location", 3, (0.0, 0.0, 0.0), "m"))
    if np.array_equal(pose, np.eye(4)):
        return body, tuple(float(v) for v in location)
    return body, tuple(float(v) for v in pose[:3, :3] @ location + pose[:3, 3])


def _markers(r: _Osim) -> tuple[PointSpec, ...]:
    out = []
    for marker in r.model.iter("Marker"):
        if id(marker) not in r.paths:  # inside <defaults>
            continue
        body, location = _point_in_body(r, marker, "socket_parent_frame")
        out.append(PointSpec(marker.get("name"), body, location))
    return tuple(out)


def _contact(r: _Osim) -> tuple[tuple[HalfSpaceSpec, ...], tuple[ContactSphereSpec, ...]]:
    geometry = [g for g in r.components.values()
                if g.tag.startswith("Contact") and g.find("socket_frame") is not None]
    half_spaces = {}
    for g in geometry:
        if g.tag == "ContactHalfSpace":
            body, pose, offset = r.frame(r.text(g, "socket_frame"), g, "socket_frame")
            own = Offset(r.numbers(g, "location", 3, (0.0, 0.0, 0.0), "m"),
                         r.numbers(g, "orientation", 3, (0.0, 0.0, 0.0), "rad"))
            frame = own if offset == Offset() else offset_from_matrix(pose @ own.matrix())
            half_spaces[id(g)] = HalfSpaceSpec(g.get("name"), body, frame)
    spheres, used = [], set()
    for force in [c for c in r.components.values() if c.tag == "SmoothSphereHalfSpaceForce"]:
        if force.find("socket_sphere") is None:
            r.ignore("SmoothSphereHalfSpaceForce in the OpenSim 4.0 layout (no socket_sphere)", force.get("name"))
            continue
        sphere = r.resolve(r.text(force, "socket_sphere"), force, "socket_sphere")
        plane = r.resolve(r.text(force, "socket_half_space"), force, "socket_half_space")
        if sphere.tag != "ContactSphere":
            r.fail(force, "socket_sphere", f"expected a ContactSphere, got <{sphere.tag}>")
        if plane.tag != "ContactHalfSpace":
            r.fail(force, "socket_half_space", f"expected a ContactHalfSpace, got <{plane.tag}>")
        if id(plane) not in half_spaces:
            r.fail(force, "socket_half_space", "the ContactHalfSpace has no socket_frame")
        used.add(id(sphere))
        body, location = _point_in_body(r, sphere, "socket_frame")
        params = {"radius": r.number(sphere, "radius", unit="m")}
        for key in CONTACT_PARAMETERS[1:]:
            if force.find(key) is not None:
                params[key] = r.number(force, key, unit=_CONTACT_UNITS.get(key, ""))
        for key, value in params.items():
            element, tag = (sphere, "radius") if key == "radius" else (force, key)
            positive = key in ("radius", "stiffness", "transition_velocity")
            if value < 0 or (positive and value == 0):
                r.fail(element, tag, f"expected a {'positive' if positive else 'nonnegative'} number, got {value}")
        spheres.append(ContactSphereSpec(force.get("name"), body, location, half_spaces[id(plane)].name, params))
    for g in geometry:
        if g.tag == "ContactSphere" and id(g) not in used:
            r.ignore("ContactSphere not used by a SmoothSphereHalfSpaceForce", g.get("name"))
        elif g.tag not in ("ContactSphere", "ContactHalfSpace"):
            r.ignore(g.tag, g.get("name"))
    return tuple(half_spaces.values()), tuple(spheres)


# ---------------------------------------------------------------------------------------------
# Wrap objects, muscles and their paths, coordinate actuators
# ---------------------------------------------------------------------------------------------
_QUADRANTS = {"all": "all", "unassigned": "all", "": "all", "x": "x", "+x": "x", "-x": "-x", "y": "y", "+y": "y",
              "-y": "-y", "z": "z", "+z": "z", "-z": "-z"}
#: Per muscle class: OpenSim defaults of the properties mapped onto sinew's (De Groote) muscle, and
#: where they come from (a property of the muscle, or "Curve/property" of a curve object inside it).
_MUSCLE_MAP: dict[str, dict[str, tuple[str, float]]] = {
    "DeGrooteFregly2016Muscle": {
        "tendon_strain_at_one_norm_force": ("tendon_strain_at_one_norm_force", 0.049),
        "passive_fiber_strain_at_one_norm_force": ("passive_fiber_strain_at_one_norm_force", 0.6),
        "active_force_width_scale": ("active_force_width_scale", 1.0),
        "fiber_damping": ("fiber_damping", 0.0),
        "activation_time_constant": ("activation_time_constant", 0.015),
        "deactivation_time_constant": ("deactivation_time_constant", 0.060),
        "activation_dynamics_smoothing": ("activation_dynamics_smoothing", 0.1),
        "default_activation": ("default_activation", 0.5),
    },
    "Millard2012EquilibriumMuscle": {
        "tendon_strain_at_one_norm_force": ("TendonForceLengthCurve/strain_at_one_norm_force", 0.049),
        "passive_fiber_strain_at_one_norm_force": ("FiberForceLengthCurve/strain_at_one_norm_force", 0.7),
        "fiber_damping": ("fiber_damping", 0.1),
        "activation_time_constant": ("activation_time_constant", 0.010),
        "deactivation_time_constant": ("deactivation_time_constant", 0.040),
        "default_activation": ("default_activation", 0.05),
    },
    "Thelen2003Muscle": {
        "tendon_strain_at_one_norm_force": ("FmaxTendonStrain", 0.04),
        "passive_fiber_strain_at_one_norm_force": ("FmaxMuscleStrain", 0.6),
        "activation_time_constant": ("activation_time_constant", 0.015),
        "deactivation_time_constant": ("deactivation_time_constant", 0.050),
        "default_activation": ("default_activation", 0.05),
    },
}
#: (property, OpenSim Muscle default, check) common to all muscle classes.
_MUSCLE_COMMON = (("max_isometric_force", 1000.0, "pos", "N"), ("optimal_fiber_length", 0.1, "pos", "m"),
                  ("tendon_slack_length", 0.2, "pos", "m"), ("pennation_angle_at_optimal", 0.0, "angle", "rad"),
                  ("max_contraction_velocity", 10.0, "pos", "optimal fiber lengths/s"))


def _check_value(r: _Osim, element, tag: str, value: float, kind: str) -> float:
    if not value_ok(value, kind):
        r.fail(element, tag, f"expected {CHECK_MESSAGES[kind]}, got {value}")
    return value


def _positive(r: _Osim, element, tag: str, default: float, unit: str = "m") -> float:
    return _check_value(r, element, tag, r.number(element, tag, default, unit), "pos")


def _wrap_objects(r: _Osim) -> tuple[WrapSpec, ...]:
    """Wrap objects in the WrapObjectSets of bodies, ground and offset frames."""
    out: list[WrapSpec] = []
    holders = [e for e in r.components.values() if e.tag in _FRAME_TAGS]
    for holder in holders:
        objects = holder.find("WrapObjectSet/objects")
        if objects is None:
            continue
        path = r.paths.get(id(holder), f"/{GROUND}")
        body, pose, _ = r.frame(path, holder, "WrapObjectSet")
        for w in _children(objects):
            if w.tag not in _WRAP_TYPES:
                r.ignore(w.tag, w.get("name"))
                continue
            name = w.get("name")
            if not name:
                r.fail(w, (), "wrap object without a name")
            own = Offset(r.numbers(w, "translation", 3, (0.0, 0.0, 0.0), "m"),
                         r.numbers(w, "xyz_body_rotation", 3, (0.0, 0.0, 0.0), "rad"))
            frame = own if np.array_equal(pose, np.eye(4)) else offset_from_matrix(pose @ own.matrix())
            quadrant = (r.text(w, "quadrant") or "all").strip()
            if quadrant.lower() not in _QUADRANTS and quadrant not in _QUADRANTS:
                r.fail(w, "quadrant", f"unknown quadrant {quadrant!r}; expected all, x, -x, y, -y, z or -z")
            kind = _WRAP_TYPES[w.tag]
            values: dict[str, Any] = {}
            if kind == "cylinder":
                values["radius"] = _positive(r, w, "radius", 1.0)
                values["length"] = _positive(r, w, "length", 1.0)
            elif kind == "sphere":
                values["radius"] = _positive(r, w, "radius", 0.05)
            elif kind == "ellipsoid":
                dims = r.numbers(w, "dimensions", 3, (0.05, 0.05, 0.05), "m")
                if min(dims) <= 0:
                    r.fail(w, "dimensions", f"expected three positive semi-axes (m), got {list(dims)}")
                values["dimensions"] = tuple(dims)
            else:
                values["inner_radius"] = _positive(r, w, "inner_radius", 0.01)
                values["outer_radius"] = _positive(r, w, "outer_radius", 0.05)
                if values["inner_radius"] >= values["outer_radius"]:
                    r.fail(w, "inner_radius", f"inner radius {values['inner_radius']} m is not smaller than the "
                                              f"outer radius {values['outer_radius']} m")
            out.append(WrapSpec(name=name, body=body, type=kind, frame=frame,
                                quadrant=_QUADRANTS.get(quadrant, _QUADRANTS.get(quadrant.lower())),
                                active=r.boolean(w, "active", True), **values))
    return tuple(out)


def _coordinate_reference(r: _Osim, element, tags: tuple[str, ...], coordinates: set[str],
                          required: bool) -> str | None:
    """The coordinate named by the first present tag (a socket path or a bare name)."""
    for tag in tags:
        text = r.text(element, tag)
        if text:
            name = text.rstrip("/").rsplit("/", 1)[-1]
            if name not in coordinates:
                r.fail(element, tag, f"unknown coordinate {text!r}" + suggest(name, sorted(coordinates)))
            return name
    if required:
        r.fail(element, tags[0], "missing coordinate")
    return None


def _path_point(r: _Osim, p, coordinates: set[str]) -> PathPointSpec:
    name = p.get("name") or ""
    if p.tag == "PathPoint":
        body, location = _point_in_body(r, p, "socket_parent_frame")
        return PathPointSpec(name, body, location)
    if p.tag == "ConditionalPathPoint":
        body, location = _point_in_body(r, p, "socket_parent_frame")
        lo, hi = r.numbers(p, "range", 2, (0.0, 0.0), "rad or m")
        if lo > hi:
            r.fail(p, "range", f"lower bound {lo} exceeds upper bound {hi}")
        coordinate = _coordinate_reference(r, p, ("socket_coordinate", "coordinate"), coordinates, True)
        return PathPointSpec(name, body, location, kind="conditional", coordinate=coordinate, range=(lo, hi))
    # MovingPathPoint
    body, _, frame = r.frame(r.text(p, "socket_parent_frame"), p, "socket_parent_frame")
    location = tuple(float(v) for v in r.numbers(p, "location", 3, (0.0, 0.0, 0.0), "m"))
    fields: dict[str, Any] = {}
    for axis in "xyz":
        holder = p.find(f"{axis}_location")
        if holder is None or not _children(holder):
            fn = Constant(0.0)
        else:
            fn = function_from_osim(find_osim_function(holder, r.where(holder)), r.where(holder))
        coordinate = _coordinate_reference(r, p, (f"socket_{axis}_coordinate", f"{axis}_coordinate"), coordinates,
                                           False)
        if coordinate is None and not isinstance(fn, Constant):
            r.fail(p, f"socket_{axis}_coordinate",
                   f"a <{type(fn).__name__}> {axis}_location needs a coordinate (only a Constant needs none)")
        fields[f"{axis}_location"] = fn
        fields[f"{axis}_coordinate"] = coordinate
    return PathPointSpec(name, body, location, kind="moving", frame=frame, **fields)


def _geometry_path(r: _Osim, muscle, coordinates: set[str], wraps: dict[str, WrapSpec]
                   ) -> tuple[tuple[PathPointSpec, ...], tuple[PathWrapSpec, ...]]:
    path = muscle.find("GeometryPath")
    if path is None:
        holder = muscle.find("path")
        path = holder.find("GeometryPath") if holder is not None else None
        if holder is not None and path is None:
            kinds = ", ".join(c.tag for c in _children(holder)) or "nothing"
            r.fail(holder, (), f"unsupported path type ({kinds}); only GeometryPath is read")
    if path is None:
        r.fail(muscle, "GeometryPath", "a muscle needs a <GeometryPath>")
    points_el = path.find("PathPointSet/objects")
    points = []
    for p in _children(points_el) if points_el is not None else []:
        if p.tag not in ("PathPoint", "ConditionalPathPoint", "MovingPathPoint"):
            r.fail(p, (), f"unsupported path point type <{p.tag}>; supported: PathPoint, ConditionalPathPoint, "
                          "MovingPathPoint")
        points.append(_path_point(r, p, coordinates))
    if len(points) < 2:
        r.fail(path, "PathPointSet", f"a muscle path needs at least 2 path points, got {len(points)}")
    if sum(p.kind != "conditional" for p in points) < 2:
        r.fail(path, "PathPointSet", "a muscle path needs at least 2 path points that are not ConditionalPathPoints")
    wraps_el = path.find("PathWrapSet/objects")
    path_wraps = []
    n = len(points)
    for w in _children(wraps_el) if wraps_el is not None else []:
        if w.tag != "PathWrap":
            r.fail(w, (), f"expected <PathWrap>, got <{w.tag}>")
        name = r.text(w, "wrap_object") or ""
        if name not in wraps:
            ignored = [k for k in r.ignored_names.values() if name in k]
            if ignored:  # the wrap object is of an unsupported type (already listed in the warning)
                r.ignore("PathWraps over unsupported wrap objects", name)
                continue
            r.fail(w, "wrap_object", f"no wrap object named {name!r}" +
                   (f"; wrap objects: {', '.join(sorted(wraps))}" if wraps else " (the model has none)"))
        method = (r.text(w, "method") or "hybrid").strip().lower()
        if method not in WRAP_METHODS:
            r.fail(w, "method", f"unknown wrap method {method!r}; expected one of {', '.join(WRAP_METHODS)}")
        raw = r.numbers(w, "range", 2, (-1.0, -1.0))
        if any(v != int(v) for v in raw):
            r.fail(w, "range", f"expected two integer path point numbers, got {list(raw)}")
        start = 0 if raw[0] < 1 else int(raw[0]) - 1
        end = n - 1 if raw[1] < 1 else int(raw[1]) - 1
        if start > n - 1 or end > n - 1 or start >= end:
            r.fail(w, "range", f"range {int(raw[0])} {int(raw[1])} does not select a path segment of the "
                               f"{n} path points (1-based; -1 = first / last)")
        span = None if (raw[0] < 1 and raw[1] < 1) else (start, end)
        path_wraps.append(PathWrapSpec(name, span, method, w.get("name") or ""))
    return tuple(points), tuple(path_wraps)


def _muscle(r: _Osim, m, coordinates: set[str], wraps: dict[str, WrapSpec]) -> MuscleSpec:
    name = m.get("name")
    if not name:
        r.fail(m, (), "muscle without a name")
    values: dict[str, Any] = {}
    for key, default, kind, unit in _MUSCLE_COMMON:
        values[key] = _check_value(r, m, key, r.number(m, key, default, unit), kind)
    for key, (source, default) in _MUSCLE_MAP[m.tag].items():
        owner, _, tag = source.rpartition("/")
        element = m.find(owner) if owner else m
        value = default if element is None else r.number(element, tag, default)
        values[key] = _check_value(r, element if element is not None else m, tag, value, MUSCLE_CHECKS[key])
    if m.tag == "DeGrooteFregly2016Muscle":
        values["ignore_passive_fiber_force"] = r.boolean(m, "ignore_passive_fiber_force", False)
    values["ignore_tendon_compliance"] = r.boolean(m, "ignore_tendon_compliance", False)
    lo, hi = r.number(m, "min_control", 0.0), r.number(m, "max_control", 1.0)
    if lo > hi:
        r.fail(m, "min_control", f"min_control {lo} exceeds max_control {hi}")
    points, path_wraps = _geometry_path(r, m, coordinates, wraps)
    return MuscleSpec(name=name, type=m.tag, path_points=points, wraps=path_wraps, min_control=lo, max_control=hi,
                      **values)


def _coordinate_actuator(r: _Osim, a, coordinates: set[str]) -> CoordinateActuatorSpec:
    name = a.get("name")
    if not name:
        r.fail(a, (), "actuator without a name")
    coordinate = _coordinate_reference(r, a, ("coordinate", "socket_coordinate"), coordinates, True)
    force = r.number(a, "optimal_force", 1.0, "N m or N")
    if force <= 0:
        r.fail(a, "optimal_force", f"expected a positive number, got {force}")
    text = {k: (r.text(a, k) or "").strip().lower() for k in ("min_control", "max_control")}
    bounds = []
    for key, inf in (("min_control", -math.inf), ("max_control", math.inf)):
        if text[key] in ("", "-inf", "inf", "+inf", "infinity", "-infinity", "nan"):
            bounds.append(-math.inf if text[key].startswith("-") else (inf if text[key] == "" else math.inf))
        else:
            bounds.append(r.number(a, key))
    if bounds[0] > bounds[1]:
        r.fail(a, "min_control", f"min_control {bounds[0]} exceeds max_control {bounds[1]}")
    return CoordinateActuatorSpec(name, coordinate, force, bounds[0], bounds[1])


def _forces(r: _Osim, coordinates: set[str], wrap_objects: tuple[WrapSpec, ...]
            ) -> tuple[tuple[MuscleSpec, ...], tuple[CoordinateActuatorSpec, ...]]:
    wraps: dict[str, WrapSpec] = {}
    for w in wrap_objects:
        if w.name in wraps:
            r.fail(None, f"bodyset/{w.body}/WrapObjectSet/{w.name}",
                   f"duplicate wrap object name '{w.name}' (also on body '{wraps[w.name].body}')")
        wraps[w.name] = w
    elements = []
    forces = r.model.find("ForceSet/objects")
    elements += _children(forces) if forces is not None else []
    components = r.model.find("components")
    elements += _children(components) if components is not None else []
    muscles, actuators = [], []
    for e in elements:
        if e.tag in _MUSCLES:
            muscles.append(_muscle(r, e, coordinates, wraps))
        elif e.tag == "CoordinateActuator":
            actuators.append(_coordinate_actuator(r, e, coordinates))
    for group in (muscles, actuators):
        seen = set()
        for x in group:
            if x.name in seen:
                r.fail(None, f"forceset/{x.name}", f"duplicate force name '{x.name}'")
            seen.add(x.name)
    return tuple(muscles), tuple(actuators)


# ---------------------------------------------------------------------------------------------
# Constraints
# ---------------------------------------------------------------------------------------------
def _couplers(r: _Osim, coordinates: set[str]) -> tuple[CouplerSpec, ...]:
    """Enforced CoordinateCouplerConstraints with one independent coordinate, read as exact
    coordinate maps ``dependent = scale * f(independent)`` (docs/coupled_joints.md)."""
    objects = r.model.find("ConstraintSet/objects")
    out = []
    for c in _children(objects) if objects is not None else []:
        if c.tag != "CoordinateCouplerConstraint" or not r.boolean(c, "isEnforced", True):
            continue
        name = c.get("name") or "coupler"
        independent = (r.text(c, "independent_coordinate_names") or "").split()
        dependent = (r.text(c, "dependent_coordinate_name") or "").strip()
        if len(independent) != 1:
            r.fail(c, "independent_coordinate_names", f"a coupler with {len(independent)} independent coordinates "
                                                     "is not supported (one is)")
        for tag, coord in (("independent_coordinate_names", independent[0]), ("dependent_coordinate_name", dependent)):
            if coord not in coordinates:
                r.fail(c, tag, f"unknown coordinate '{coord}'")
        fn_parent = c.find("coupled_coordinates_function")
        if fn_parent is None:
            r.fail(c, "coupled_coordinates_function", "missing the coupling function")
        fn = function_from_osim(find_osim_function(fn_parent, r.where(c, "coupled_coordinates_function")),
                                r.where(c, "coupled_coordinates_function"))
        out.append(CouplerSpec(name, dependent, independent[0], fn, r.number(c, "scale_factor", 1.0)))
    return tuple(out)


# ---------------------------------------------------------------------------------------------
# Unsupported parts
# ---------------------------------------------------------------------------------------------
def _collect_ignored(r: _Osim) -> None:
    for set_tag in ("ForceSet", *_IGNORED_SETS, "ComponentSet"):
        objects = r.model.find(f"{set_tag}/objects")
        for element in _children(objects) if objects is not None else []:
            if set_tag in ("ForceSet", "ComponentSet") and element.tag in _READ_COMPONENTS:
                continue
            if element.tag == "CoordinateCouplerConstraint" and r.boolean(element, "isEnforced", True):
                continue  # read by _couplers
            r.ignore(element.tag, element.get("name"))
    components = r.model.find("components")
    for element in _children(components) if components is not None else []:
        handled_by_contact = element.tag.startswith("Contact") and element.find("socket_frame") is not None
        if element.tag not in _READ_COMPONENTS and not handled_by_contact:
            r.ignore(element.tag, element.get("name"))


def _warn_ignored(r: _Osim) -> None:
    if not r.ignored:
        return
    muscles = {k: n for k, n in r.ignored.items() if k.endswith("Muscle")}
    parts = []
    if muscles:
        total = sum(muscles.values())
        kinds = ", ".join(f"{n} {k}" if len(muscles) > 1 else k for k, n in muscles.items())
        parts.append(f"{total} muscle{'s' if total > 1 else ''} ({kinds})")
    for k, n in r.ignored.items():
        if k in muscles:
            continue
        names = r.ignored_names.get(k, [])
        shown = ", ".join(names[:3]) + (", …" if len(names) > 3 else "")
        parts.append(f"{n} {k}" + (f" ({shown})" if shown else ""))
    warnings.warn(f"{r.path}: ignored (not supported yet): {'; '.join(parts)}", UnsupportedOsimWarning,
                  stacklevel=3)


# ---------------------------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------------------------
def load_osim(path: str | Path) -> ModelSpec:
    """Read the skeleton of an OpenSim 4.x ``.osim`` model (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The ``.osim`` file.

    Returns
    -------
    ModelSpec
        Bodies and joints in depth-first tree order from ground; markers as points; each
        ``SmoothSphereHalfSpaceForce`` as a contact sphere (named after the force) against its
        half-space.

    Raises
    ------
    InputError
        Unreadable or unsafe XML, unsupported joint types or functions, unresolvable frames,
        invalid numbers, or joints that do not form a tree rooted at ground.

    Warns
    -----
    UnsupportedOsimWarning
        Once per file, listing the ignored elements (muscles, actuators, constraints, …).
    """
    path = Path(path)
    r = _Osim(path)
    gravity = r.numbers(r.model, "gravity", 3, (0.0, -9.80665, 0.0), "m/s^2")
    bodies = _bodies(r)
    joints = _joints(r, {b.name for b in bodies})
    order = _tree_order(r, bodies, joints)
    check_moved_mass(bodies, joints, lambda body: r.where(None, f"bodyset/{body}/mass"))
    body_by_name = {b.name: b for b in bodies}
    joint_by_child = {j.child: j for j in joints}
    points = _markers(r)
    half_spaces, spheres = _contact(r)
    wrap_objects = _wrap_objects(r)
    coordinate_names = {c.name for j in joints for c in j.coordinates}
    muscles, actuators = _forces(r, coordinate_names, wrap_objects)
    couplers = _couplers(r, coordinate_names)
    _collect_ignored(r)
    name = r.model.get("name") or path.stem
    name = name[:-5] if name.lower().endswith(".osim") else name
    spec = ModelSpec(name=name, bodies=tuple(body_by_name[b] for b in order),
                     joints=tuple(joint_by_child[b] for b in order), points=points,
                     half_spaces=half_spaces, contact_spheres=spheres, gravity=gravity, source=str(path),
                     muscles=muscles, wrap_objects=wrap_objects, actuators=actuators, couplers=couplers)
    check_unique_names(spec)
    _warn_ignored(r)
    return spec
