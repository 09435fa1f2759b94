"""Read ``model.yaml`` files into :class:`~ocp.model.spec.ModelSpec` (schema: docs/model_yaml.md).

Every problem found in the file is raised as :class:`ocp.errors.InputError` naming the file and
the key (``models/leg/model.yaml: bodies.thigh.mass``) and saying what was expected.
"""
from __future__ import annotations

import difflib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..yamlio import Reader, describe, read_yaml, unknown_name
from .load_muscles import read_muscles, read_wrap_objects
from .spec import (
    JOINT_COORDINATE_COUNT,
    JOINT_MOTIONS,
    BodySpec,
    ContactSphereSpec,
    CoordinateSpec,
    CouplerSpec,
    HalfSpaceSpec,
    JointSpec,
    ModelSpec,
    Offset,
    PointSpec,
    TransformSpec,
    depth_first_order,
)

GROUND = "ground"
CONTACT_PARAMETERS = ("radius", "stiffness", "dissipation", "static_friction", "dynamic_friction",
                      "viscous_friction", "transition_velocity", "constant_contact_force",
                      "hertz_smoothing", "hunt_crossley_smoothing")


def validate_inertia(I: np.ndarray, where: str, mass: float) -> None:
    """Raise InputError unless I is symmetric positive (semi)definite and obeys the triangle inequality."""
    scale = max(float(np.abs(I).max()), 1e-300)
    if not np.allclose(I, I.T, atol=1e-12 * scale):
        raise InputError(where, "inertia matrix is not symmetric")
    eig = np.linalg.eigvalsh(I)
    if mass > 0 and eig.min() <= 0:
        raise InputError(where, f"inertia is not positive definite (principal moments {eig.tolist()} kg m^2)")
    if mass == 0 and eig.min() < 0:
        raise InputError(where, f"inertia has a negative principal moment ({eig.tolist()} kg m^2)")
    e1, e2, e3 = sorted(eig)
    if e1 + e2 < e3 * (1 - 1e-9) - 1e-15:
        raise InputError(where, f"principal moments {[e1, e2, e3]} kg m^2 violate the triangle inequality "
                                "I1 + I2 >= I3 (no rigid body has them)")


def check_moved_mass(bodies, joints, where) -> None:
    """Raise InputError (at ``where(body)``) when a joint with coordinates moves only massless
    bodies: its coordinates would have a singular mass matrix. Massless bodies welded to others
    (or carrying mass further down the tree) are fine. The joints form a tree (checked before)."""
    mass = {b.name: b.mass for b in bodies}
    children: dict[str, list[str]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j.child)
    carried: dict[str, float] = {}

    def subtree(body: str) -> float:
        if body not in carried:
            stack, order = [body], []
            while stack:  # iterative: deep chains do not hit the recursion limit
                node = stack.pop()
                order.append(node)
                stack.extend(c for c in children.get(node, []) if c not in carried)
            for node in reversed(order):
                carried[node] = mass.get(node, 0.0) + sum(carried[c] for c in children.get(node, []))
        return carried[body]

    for j in joints:
        if j.coordinates and subtree(j.child) <= 0:
            raise InputError(where(j.child), f"body '{j.child}' has zero mass and carries no body with mass, but "
                                             f"joint '{j.name}' moves it (coordinates "
                                             f"{', '.join(c.name for c in j.coordinates)}): the mass matrix would be "
                                             "singular; give it a positive mass, or weld it")


def inertia_matrix(values: tuple[float, ...]) -> np.ndarray:
    """[Ixx, Iyy, Izz] or OpenSim's [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] → symmetric 3x3 (kg m²)."""
    ixx, iyy, izz, ixy, ixz, iyz = (*values, 0.0, 0.0, 0.0)[:6]
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def load_model_yaml(path: str | Path) -> ModelSpec:
    """Read and validate a ``model.yaml`` file (schema in docs/model_yaml.md)."""
    path = Path(path)
    data = read_yaml(path)
    r = Reader(str(path))
    data = r.mapping(data, "", ("name", "gravity", "bodies", "joints", "points", "contact", "couplers",
                                "wrap_objects", "muscles"), required=("bodies", "joints"))
    name = r.name(data.get("name", path.parent.name), "name")
    gravity = r.vector(data.get("gravity", [0.0, -9.80665, 0.0]), "gravity", "m/s^2")
    bodies = _bodies(r, data["bodies"], path.parent)
    joints = _joints(r, data["joints"], {b.name for b in bodies})
    order = _tree_order(r, bodies, joints)
    check_moved_mass(bodies, joints, lambda body: r.where(f"bodies.{body}.mass"))
    body_by_name = {b.name: b for b in bodies}
    joint_by_child = {j.child: j for j in joints}
    known = {GROUND, *body_by_name}
    points = _points(r, data.get("points", {}) or {}, known)
    half_spaces, spheres = _contact(r, data.get("contact", {}) or {}, known)
    coordinates = [c.name for j in joints for c in j.coordinates]
    couplers = _couplers(r, data.get("couplers", {}) or {}, coordinates)
    wraps = read_wrap_objects(r, data.get("wrap_objects", {}) or {}, known, _offset)
    muscles = read_muscles(r, data.get("muscles", {}) or {}, known, coordinates, wraps)
    spec = ModelSpec(name=name, bodies=tuple(body_by_name[b] for b in order), couplers=couplers,
                     joints=tuple(joint_by_child[b] for b in order), points=points,
                     half_spaces=half_spaces, contact_spheres=spheres, gravity=gravity,
                     source=str(path), muscles=muscles, wrap_objects=wraps)
    check_unique_names(spec)
    return spec


def _bodies(r: Reader, data: Any, folder: Path) -> list[BodySpec]:
    if not isinstance(data, Mapping) or not data:
        r.fail("bodies", f"expected a non-empty mapping of body name to properties, got {describe(data)}")
    out = []
    for name, b in data.items():
        key = f"bodies.{name}"
        r.name(name, key)
        if name == GROUND:
            r.fail(key, "'ground' is the fixed world body and cannot be declared")
        b = r.mapping(b, key, ("mass", "com", "inertia", "mesh", "density", "repair_mesh"))
        if "mesh" in b:
            for k in ("mass", "com", "inertia"):
                if k in b:
                    r.fail(f"{key}.{k}", "give either mesh + density or mass/com/inertia, not both")
            out.append(_mesh_body(r, name, b, key, folder))
            continue
        for k in ("mass", "com", "inertia"):
            if k not in b:
                r.fail(f"{key}.{k}", "missing required key (or give mesh + density)")
        mass = r.number(b["mass"], f"{key}.mass", "kg", minimum=0.0)
        com = r.vector(b["com"], f"{key}.com", "m")
        I = inertia_matrix(r.vector(b["inertia"], f"{key}.inertia", "kg m^2", (3, 6)))
        validate_inertia(I, r.where(f"{key}.inertia"), mass)
        out.append(BodySpec(name, mass, com, tuple(map(tuple, I))))
    return out


def _mesh_body(r: Reader, name: str, b: Mapping, key: str, folder: Path) -> BodySpec:
    from .mass_properties import (
        mesh_mass_properties,  # trimesh is imported only when needed
    )

    if "density" not in b:
        r.fail(f"{key}.density", "missing required key (kg/m^3) for a mesh body")
    density = r.number(b["density"], f"{key}.density", "kg/m^3", positive=True)
    repair = r.boolean(b.get("repair_mesh", False), f"{key}.repair_mesh")
    mesh = folder / r.name(b["mesh"], f"{key}.mesh")
    props = mesh_mass_properties(mesh, density, repair=repair, where=r.where(f"{key}.mesh"))
    I = np.asarray(props.inertia, dtype=float)
    validate_inertia(I, r.where(f"{key}.mesh"), props.mass)
    return BodySpec(name, float(props.mass), tuple(map(float, props.com)), tuple(map(tuple, I)))


def _offset(r: Reader, value: Any, key: str) -> Offset:
    if value is None:
        return Offset()
    value = r.mapping(value, key, ("translation", "rotation"))
    return Offset(r.vector(value.get("translation", [0, 0, 0]), f"{key}.translation", "m"),
                  r.vector(value.get("rotation", [0, 0, 0]), f"{key}.rotation", "rad (body-fixed XYZ)"))


def _unit_axis(r: Reader, value: Any, key: str) -> tuple[float, float, float]:
    axis = np.array(r.vector(value, key, "(unit vector)"))
    norm = np.linalg.norm(axis)
    if norm < 1e-12:
        r.fail(key, "axis must be a nonzero vector")
    return tuple(axis / norm)


def _coordinates(r: Reader, value: Any, key: str, translational: list[bool]) -> tuple[CoordinateSpec, ...]:
    if not isinstance(value, list):
        r.fail(key, f"expected a list of coordinates (names or mappings), got {describe(value)}")
    out = []
    for i, c in enumerate(value):
        ck = f"{key}[{i}]"
        trans = translational[i] if i < len(translational) else False
        unit = "m" if trans else "rad"
        if isinstance(c, str):
            c = {"name": c}
        c = r.mapping(c, ck, ("name", "range", "default", "locked", "clamped"), required=("name",))
        lo_hi = r.vector(c.get("range", [-np.pi, np.pi] if not trans else [-1.0, 1.0]), f"{ck}.range", unit, 2)
        if lo_hi[0] > lo_hi[1]:
            r.fail(f"{ck}.range", f"lower bound {lo_hi[0]} exceeds upper bound {lo_hi[1]} {unit}")
        out.append(CoordinateSpec(
            name=r.name(c["name"], f"{ck}.name"), range=lo_hi,
            default=r.number(c.get("default", 0.0), f"{ck}.default", unit),
            locked=r.boolean(c.get("locked", False), f"{ck}.locked"),
            clamped=r.boolean(c.get("clamped", False), f"{ck}.clamped"),
            motion="translational" if trans else "rotational"))
    return tuple(out)


def _joints(r: Reader, data: Any, bodies: set[str]) -> list[JointSpec]:
    if not isinstance(data, Mapping) or not data:
        r.fail("joints", f"expected a non-empty mapping of joint name to properties, got {describe(data)}")
    types = tuple(JOINT_MOTIONS)
    out = []
    for name, j in data.items():
        key = f"joints.{name}"
        r.name(name, key)
        j = r.mapping(j, key, ("type", "parent", "child", "parent_frame", "child_frame", "axis",
                               "coordinates", "transforms"), required=("type", "parent", "child"))
        jtype = j["type"]
        if jtype not in types:
            near = difflib.get_close_matches(str(jtype), types, n=1)
            hint = f"did you mean '{near[0]}'? " if near else ""
            r.fail(f"{key}.type", f"unknown joint type {jtype!r}; {hint}valid types: {', '.join(types)}")
        parent = r.name(j["parent"], f"{key}.parent")
        child = r.name(j["child"], f"{key}.child")
        if parent != GROUND and parent not in bodies:
            unknown_name(r, f"{key}.parent", parent, "body", [GROUND, *bodies])
        if child not in bodies:
            unknown_name(r, f"{key}.child", child, "body", sorted(bodies))
        axis = transforms = None
        if jtype in ("revolute", "prismatic"):
            if "axis" not in j:
                r.fail(f"{key}.axis", f"a {jtype} joint needs an axis (unit vector in the joint frame)")
            axis = _unit_axis(r, j["axis"], f"{key}.axis")
        elif "axis" in j:
            r.fail(f"{key}.axis", f"only revolute and prismatic joints take an axis, not {jtype}")
        coords_raw = j.get("coordinates", [])
        if jtype == "custom":
            from .functions import function_from_spec

            if "transforms" not in j:
                r.fail(f"{key}.transforms", "a custom joint needs a list of transforms")
            tr_raw = j["transforms"]
            if not isinstance(tr_raw, list):
                r.fail(f"{key}.transforms", f"expected a list of transforms, got {describe(tr_raw)}")
            transforms = []
            for i, t in enumerate(tr_raw):
                tk = f"{key}.transforms[{i}]"
                t = r.mapping(t, tk, ("type", "axis", "coordinate", "function"), required=("type", "axis"))
                if t["type"] not in ("rotation", "translation"):
                    r.fail(f"{tk}.type", f"expected 'rotation' or 'translation', got {describe(t['type'])}")
                coordinate = t.get("coordinate")
                if coordinate is not None:
                    coordinate = r.name(coordinate, f"{tk}.coordinate")
                fn_spec = t.get("function", {"type": "linear", "slope": 1.0, "intercept": 0.0})
                fn = function_from_spec(fn_spec, r.where(f"{tk}.function"))
                if coordinate is None and fn_spec.get("type") != "constant":
                    r.fail(f"{tk}.coordinate", "missing: only a constant function needs no coordinate")
                transforms.append(TransformSpec("R" if t["type"] == "rotation" else "P",
                                                _unit_axis(r, t["axis"], f"{tk}.axis"), coordinate, fn))
            translational = []  # decided below from the transforms each coordinate drives
            names = [c if isinstance(c, str) else c.get("name") if isinstance(c, Mapping) else None
                     for c in coords_raw] \
                if isinstance(coords_raw, list) else []
            for n in names:
                kinds = {t.kind for t in transforms if t.coordinate == n}
                translational.append(kinds == {"P"})
            coords = _coordinates(r, coords_raw, f"{key}.coordinates", translational)
            declared = {c.name for c in coords}
            for i, t in enumerate(transforms):
                if t.coordinate is not None and t.coordinate not in declared:
                    unknown_name(r, f"{key}.transforms[{i}].coordinate", t.coordinate, "coordinate of this joint",
                             sorted(declared))
        else:
            n = JOINT_COORDINATE_COUNT[jtype]
            if "transforms" in j:
                r.fail(f"{key}.transforms", f"only custom joints take transforms, not {jtype}")
            slots = JOINT_MOTIONS[jtype]
            translational = [False] * n
            for kind, _, slot in slots:
                translational[slot] = kind == "P"
            if jtype == "prismatic":
                translational = [True]
            coords = _coordinates(r, coords_raw, f"{key}.coordinates", translational)
            if len(coords) != n:
                r.fail(f"{key}.coordinates", f"a {jtype} joint has {n} coordinate(s), got {len(coords)}")
        out.append(JointSpec(name=name, type=jtype, parent=parent, child=child,
                             parent_frame=_offset(r, j.get("parent_frame"), f"{key}.parent_frame"),
                             child_frame=_offset(r, j.get("child_frame"), f"{key}.child_frame"),
                             coordinates=coords, axis=axis, transforms=tuple(transforms or ())))
    return out


def _tree_order(r: Reader, bodies: list[BodySpec], joints: list[JointSpec]) -> list[str]:
    """Bodies in depth-first order from ground; errors for bodies with 0 or 2+ joints and cycles."""
    parent_of: dict[str, str] = {}
    for j in joints:
        if j.child in parent_of:
            r.fail(f"joints.{j.name}.child", f"body '{j.child}' already has a parent joint; "
                                             "each body is the child of exactly one joint (tree)")
        parent_of[j.child] = j.parent
    for b in bodies:
        if b.name not in parent_of:
            r.fail(f"bodies.{b.name}", "body is not the child of any joint (add a joint, e.g. a weld to ground)")
    grounded = {GROUND}  # bodies known to lead down to ground: each body is walked once
    for b in bodies:  # cycle detection: walk up to ground
        seen, node = [b.name], b.name
        on_path = {b.name}
        while node not in grounded:
            node = parent_of[node]
            if node in on_path:
                cycle = " -> ".join(seen[seen.index(node):] + [node])
                joint = next(j.name for j in joints if j.child == b.name)
                r.fail(f"joints.{joint}", f"the joints form a cycle ({cycle}); they must form a tree rooted at ground")
            seen.append(node)
            on_path.add(node)
        grounded.update(seen)
    order = depth_first_order(joints, GROUND)
    return order


def _points(r: Reader, data: Any, known: set[str]) -> tuple[PointSpec, ...]:
    if not isinstance(data, Mapping):
        r.fail("points", f"expected a mapping of point name to {{body, location}}, got {describe(data)}")
    out = []
    for name, p in data.items():
        key = f"points.{name}"
        p = r.mapping(p, key, ("body", "location"), required=("body", "location"))
        body = r.name(p["body"], f"{key}.body")
        if body not in known:
            unknown_name(r, f"{key}.body", body, "body", sorted(known))
        out.append(PointSpec(r.name(name, key), body, r.vector(p["location"], f"{key}.location", "m")))
    return tuple(out)


def _contact(r: Reader, data: Any, known: set[str]):
    data = r.mapping(data, "contact", ("half_spaces", "spheres"))
    for k in ("half_spaces", "spheres"):
        if not isinstance(data.get(k) or {}, Mapping):
            r.fail(f"contact.{k}", f"expected a mapping of name to settings, got {describe(data[k])}")
    half_spaces = []
    for name, h in (data.get("half_spaces") or {}).items():
        key = f"contact.half_spaces.{name}"
        h = r.mapping(h, key, ("body", "translation", "rotation"), required=("body",))
        body = r.name(h["body"], f"{key}.body")
        if body not in known:
            unknown_name(r, f"{key}.body", body, "body", sorted(known))
        frame = _offset(r, {k: v for k, v in h.items() if k != "body"}, key)
        half_spaces.append(HalfSpaceSpec(r.name(name, key), body, frame))
    hs_names = {h.name for h in half_spaces}
    spheres = []
    for name, s in (data.get("spheres") or {}).items():
        key = f"contact.spheres.{name}"
        s = r.mapping(s, key, ("body", "location", "half_space", *CONTACT_PARAMETERS),
                      required=("body", "location", "radius", "half_space"))
        body = r.name(s["body"], f"{key}.body")
        if body not in known:
            unknown_name(r, f"{key}.body", body, "body", sorted(known))
        hs = r.name(s["half_space"], f"{key}.half_space")
        if hs not in hs_names:
            unknown_name(r, f"{key}.half_space", hs, "half-space", sorted(hs_names))
        units = {"radius": "m", "stiffness": "N/m^2", "dissipation": "s/m", "transition_velocity": "m/s",
                 "constant_contact_force": "N"}
        params = {k: r.number(s[k], f"{key}.{k}", units.get(k, "(dimensionless)"),
                              positive=k in ("radius", "stiffness", "transition_velocity"), minimum=0.0)
                  for k in CONTACT_PARAMETERS if k in s}
        spheres.append(ContactSphereSpec(r.name(name, key), body, r.vector(s["location"], f"{key}.location", "m"),
                                         hs, params))
    return tuple(half_spaces), tuple(spheres)


def _couplers(r: Reader, data: Any, coordinates: list[str]) -> tuple[CouplerSpec, ...]:
    from .functions import function_from_spec

    if not isinstance(data, Mapping):
        r.fail("couplers", f"expected a mapping of coupler name to settings, got {describe(data)}")
    out, dependents = [], set()
    for name, c in data.items():
        key = f"couplers.{name}"
        c = r.mapping(c, key, ("dependent", "independent", "function", "scale"),
                      required=("dependent", "independent", "function"))
        dep, ind = r.name(c["dependent"], f"{key}.dependent"), r.name(c["independent"], f"{key}.independent")
        for k, v in (("dependent", dep), ("independent", ind)):
            if v not in coordinates:
                unknown_name(r, f"{key}.{k}", v, "coordinate", coordinates)
        if dep == ind or ind in dependents or dep in dependents:
            r.fail(key, "a coordinate can be the dependent of one coupler only, and not independent of another")
        dependents.add(dep)
        out.append(CouplerSpec(name, dep, ind, function_from_spec(c["function"], r.where(f"{key}.function")),
                               r.number(c.get("scale", 1.0), f"{key}.scale", "(-)")))
    return tuple(out)


def check_unique_names(spec: ModelSpec) -> None:
    """Names are unique within joints and within coordinates; bodies, points, half-spaces and
    contact spheres are all frames and share one name space."""
    groups = [[("joints", j.name) for j in spec.joints], [("coordinates", c.name) for c in spec.coordinates],
              [("bodies", b.name) for b in spec.bodies] + [("points", p.name) for p in spec.points]
              + [("contact.half_spaces", h.name) for h in spec.half_spaces]
              + [("contact.spheres", s.name) for s in spec.contact_spheres]]
    for entries in groups:
        seen: dict[str, str] = {}
        for group, n in entries:
            if n in seen:
                raise InputError(f"{spec.source}: {group}.{n}", f"duplicate name '{n}' (also in {seen[n]})")
            seen[n] = group
