"""The ``muscles:`` and ``wrap_objects:`` sections of a model.yaml (docs/model_yaml.md).

They give the same :class:`~ocp.model.spec.MuscleSpec` and :class:`~ocp.model.spec.WrapSpec`
that the ``.osim`` import builds (``ocp/model/osim.py``), under the same property names (SI
units), so a muscle's properties have one home: its MuscleSpec.

```yaml
wrap_objects:
  elbow_cyl: {body: upper, type: cylinder, radius: 0.02, length: 0.1,
              frame: {translation: [0, -0.4, 0], rotation: [0, 0, 0]}, quadrant: "-x"}
muscles:
  flexor:
    max_isometric_force: 500.0       # N
    optimal_fiber_length: 0.10       # m
    tendon_slack_length: 0.20        # m
    pennation_angle_at_optimal: 0.1  # rad; every MuscleSpec property may be given
    path:                            # in path order: fixed points, or conditional with coordinate and range
      - {body: upper, location: [0.02, -0.1, 0]}
      - {body: lower, location: [0.02, -0.05, 0], coordinate: q2, range: [-1.0, 2.0]}
    wraps: [{wrap_object: elbow_cyl, range: [0, 1]}]   # range: 0-based path point indices (optional)
```
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ..errors import suggest
from ..yamlio import Reader, describe
from .spec import QUADRANTS, WRAP_METHODS, MuscleSpec, PathPointSpec, PathWrapSpec, WrapSpec

#: wrap object types and the dimensions each needs (m)
WRAP_DIMENSIONS = {"cylinder": ("radius", "length"), "sphere": ("radius",), "ellipsoid": ("dimensions",),
                   "torus": ("inner_radius", "outer_radius")}
#: muscle properties (MuscleSpec fields besides name, type, path) and their units
PROPERTY_UNITS = {"max_isometric_force": "N", "optimal_fiber_length": "m", "tendon_slack_length": "m",
                  "pennation_angle_at_optimal": "rad", "max_contraction_velocity": "optimal fibre lengths/s",
                  "tendon_strain_at_one_norm_force": "(-)", "passive_fiber_strain_at_one_norm_force": "(-)",
                  "active_force_width_scale": "(-)", "fiber_damping": "(-)", "activation_time_constant": "s",
                  "deactivation_time_constant": "s", "activation_dynamics_smoothing": "(-)",
                  "default_activation": "(-)", "min_control": "(-)", "max_control": "(-)"}
FLAGS = ("ignore_passive_fiber_force", "ignore_tendon_compliance")
REQUIRED = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length")
#: the admissible values of each muscle property (also checked by the .osim import)
MUSCLE_CHECKS = {"max_isometric_force": "pos", "optimal_fiber_length": "pos", "tendon_slack_length": "pos",
                 "pennation_angle_at_optimal": "angle", "max_contraction_velocity": "pos",
                 "tendon_strain_at_one_norm_force": "pos", "passive_fiber_strain_at_one_norm_force": "pos",
                 "active_force_width_scale": "ge1", "fiber_damping": "nonneg", "activation_time_constant": "pos",
                 "deactivation_time_constant": "pos", "activation_dynamics_smoothing": "pos",
                 "default_activation": "pos"}
CHECK_MESSAGES = {"pos": "a positive number", "nonneg": "a number >= 0", "ge1": "a number >= 1",
                  "angle": "an angle in [0, pi/2) rad"}


def value_ok(value: float, kind: str) -> bool:
    """Whether a muscle property's value is admissible (`kind` from :data:`MUSCLE_CHECKS`)."""
    return {"pos": value > 0, "nonneg": value >= 0, "ge1": value >= 1, "angle": 0 <= value < math.pi / 2}[kind]


def read_wrap_objects(r: Reader, data: Any, bodies: set[str], offset) -> tuple[WrapSpec, ...]:
    """``wrap_objects: {name: {body, type, <dimensions>, frame, quadrant, active}}``."""
    if not isinstance(data, Mapping):
        r.fail("wrap_objects", f"expected a mapping of wrap object name to its settings, got {describe(data)}")
    out = []
    for name, w in data.items():
        key = f"wrap_objects.{name}"
        if not isinstance(w, Mapping) or w.get("type") not in WRAP_DIMENSIONS:
            r.fail(f"{key}.type", f"expected one of {', '.join(WRAP_DIMENSIONS)}, got "
                                  f"{describe(w.get('type') if isinstance(w, Mapping) else w)}")
        dims = WRAP_DIMENSIONS[w["type"]]
        w = r.mapping(w, key, ("body", "type", "frame", "quadrant", "active", *dims), required=("body", *dims))
        body = r.name(w["body"], f"{key}.body")
        if body not in bodies:
            r.fail(f"{key}.body", f"unknown body '{body}'" + suggest(body, sorted(bodies)))
        values = {}
        for d in dims:
            values[d] = (r.vector(w[d], f"{key}.{d}", "m") if d == "dimensions"
                         else r.number(w[d], f"{key}.{d}", "m", positive=True))
        if "dimensions" in values and min(values["dimensions"]) <= 0:
            r.fail(f"{key}.dimensions", f"expected three positive semi-axes (m), got {list(values['dimensions'])}")
        if w["type"] == "torus" and values["inner_radius"] >= values["outer_radius"]:
            r.fail(f"{key}.inner_radius", "the inner radius must be smaller than the outer radius")
        quadrant = w.get("quadrant", "all")
        if quadrant not in QUADRANTS:
            r.fail(f"{key}.quadrant", f"expected one of {', '.join(QUADRANTS)}, got {describe(quadrant)}")
        out.append(WrapSpec(name=r.name(name, key), body=body, type=w["type"], frame=offset(r, w.get("frame"),
                                                                                           f"{key}.frame"),
                            quadrant=quadrant, active=r.boolean(w.get("active", True), f"{key}.active"), **values))
    return tuple(out)


def read_muscles(r: Reader, data: Any, bodies: set[str], coordinates: list[str],
                 wraps: tuple[WrapSpec, ...]) -> tuple[MuscleSpec, ...]:
    """``muscles: {name: {<properties>, path: [...], wraps: [...]}}`` as MuscleSpecs."""
    if not isinstance(data, Mapping):
        r.fail("muscles", f"expected a mapping of muscle name to its properties and path, got {describe(data)}")
    wrap_names = [w.name for w in wraps]
    out = []
    for name, m in data.items():
        key = f"muscles.{name}"
        m = r.mapping(m, key, ("type", "path", "wraps", *PROPERTY_UNITS, *FLAGS), required=(*REQUIRED, "path"))
        props = {}
        for prop, unit in PROPERTY_UNITS.items():
            if prop in m:
                props[prop] = r.number(m[prop], f"{key}.{prop}", unit)
                if prop in MUSCLE_CHECKS and not value_ok(props[prop], MUSCLE_CHECKS[prop]):
                    r.fail(f"{key}.{prop}", f"expected {CHECK_MESSAGES[MUSCLE_CHECKS[prop]]} in {unit}, "
                                            f"got {m[prop]}")
        if props.get("min_control", 0.0) > props.get("max_control", 1.0):
            r.fail(f"{key}.min_control", f"min_control {props.get('min_control', 0.0)} exceeds max_control "
                                         f"{props.get('max_control', 1.0)}")
        for flag in FLAGS:
            if flag in m:
                props[flag] = r.boolean(m[flag], f"{key}.{flag}")
        path = m["path"]
        if not isinstance(path, list) or len(path) < 2:
            r.fail(f"{key}.path", f"expected a list of at least two path points, got {describe(path)}")
        points = tuple(_path_point(r, p, f"{key}.path[{i}]", f"{name}-P{i + 1}", bodies, coordinates)
                       for i, p in enumerate(path))
        used = m.get("wraps", []) or []
        if not isinstance(used, list):
            r.fail(f"{key}.wraps", f"expected a list of {{wrap_object, range, method}}, got {describe(used)}")
        path_wraps = tuple(_path_wrap(r, w, f"{key}.wraps[{i}]", wrap_names, len(points)) for i, w in enumerate(used))
        out.append(MuscleSpec(name=r.name(name, key), type=r.name(m.get("type", "DeGrooteFregly2016Muscle"),
                                                                   f"{key}.type"),
                              path_points=points, wraps=path_wraps, **props))
    return tuple(out)


def _path_point(r: Reader, p: Any, key: str, name: str, bodies: set[str], coordinates: list[str]) -> PathPointSpec:
    p = r.mapping(p, key, ("name", "body", "location", "coordinate", "range"), required=("body", "location"))
    body = r.name(p["body"], f"{key}.body")
    if body not in bodies:
        r.fail(f"{key}.body", f"unknown body '{body}'" + suggest(body, sorted(bodies)))
    location = r.vector(p["location"], f"{key}.location", "m")
    if ("coordinate" in p) != ("range" in p):
        r.fail(key, "a conditional path point needs both coordinate and range")
    if "coordinate" not in p:
        return PathPointSpec(r.name(p.get("name", name), f"{key}.name"), body, location)
    coordinate = r.name(p["coordinate"], f"{key}.coordinate")
    if coordinate not in coordinates:
        r.fail(f"{key}.coordinate", f"unknown coordinate '{coordinate}'" +
               suggest(coordinate, coordinates, "coordinates"))
    lo, hi = r.vector(p["range"], f"{key}.range", "rad or m", 2)
    if lo > hi:
        r.fail(f"{key}.range", f"lower end {lo} exceeds upper end {hi}")
    return PathPointSpec(r.name(p.get("name", name), f"{key}.name"), body, location, kind="conditional",
                         coordinate=coordinate, range=(lo, hi))


def _path_wrap(r: Reader, w: Any, key: str, wrap_names: list[str], n_points: int) -> PathWrapSpec:
    w = r.mapping(w, key, ("wrap_object", "range", "method"), required=("wrap_object",))
    obj = r.name(w["wrap_object"], f"{key}.wrap_object")
    if obj not in wrap_names:
        r.fail(f"{key}.wrap_object", f"unknown wrap object '{obj}'" + suggest(obj, wrap_names, "wrap objects"))
    span = None
    if "range" in w:
        lo, hi = r.vector(w["range"], f"{key}.range", "path point indices", 2)
        if not (lo == int(lo) and hi == int(hi) and 0 <= lo < hi < n_points):
            r.fail(f"{key}.range", f"expected two increasing 0-based path point indices below {n_points}, "
                                   f"got {w['range']}")
        span = (int(lo), int(hi))
    method = w.get("method", "hybrid")
    if method not in WRAP_METHODS:
        r.fail(f"{key}.method", f"expected one of {', '.join(WRAP_METHODS)}, got {describe(method)}")
    return PathWrapSpec(obj, span, method, obj)
