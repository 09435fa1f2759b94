"""Numbers about a model for people and for cross-checks (``sinew model``).

State files (JSON) are ``{"coordinates": {name: value}, "speeds": {...}, "accelerations": {...}}``
in SI units (rad, m, rad/s, m/s, rad/s², m/s²) or a list of such objects. Missing coordinates
take their default value, missing speeds and accelerations are zero.
"""
from __future__ import annotations

import difflib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .skeleton import Skeleton

STATE_KEYS = ("coordinates", "speeds", "accelerations")


def summary_text(sk: Skeleton) -> str:
    """A human-readable summary: coordinates, bodies, total mass, points and contacts."""
    spec = sk.spec
    lines = [f"model {spec.name} ({spec.source})",
             f"  total mass {spec.total_mass:.4f} kg, gravity {list(spec.gravity)} m/s^2",
             f"  {sk.n_q} coordinates (rad or m):"]
    coupled = {cp.dependent: cp.independent for cp in spec.couplers}
    for c in spec.coordinates:
        flags = [f for f, on in (("locked", c.locked), ("clamped", c.clamped)) if on]
        if c.name in coupled:
            flags.append(f"coupled to {coupled[c.name]}, not a generalized coordinate")
        unit = "m" if c.motion == "translational" else "rad"
        lines.append(f"    {c.name:<24} range [{c.range[0]:+.4f}, {c.range[1]:+.4f}] {unit:<3} "
                     f"default {c.default:+.4f}" + (f"  ({', '.join(flags)})" if flags else ""))
    lines.append(f"  {len(spec.bodies)} bodies:")
    joint_of = {j.child: j for j in spec.joints}
    for b in spec.bodies:
        j = joint_of[b.name]
        lines.append(f"    {b.name:<24} {b.mass:9.4f} kg   joint {j.name} ({j.type}) to {j.parent}")
    if spec.points:
        lines.append(f"  {len(spec.points)} points: " + ", ".join(f"{p.name} ({p.body})" for p in spec.points))
    if spec.contact_spheres:
        lines.append(f"  {len(spec.contact_spheres)} contact spheres: " + ", ".join(
            f"{s.name} ({s.body}, r={s.parameters['radius']} m, vs {s.half_space})" for s in spec.contact_spheres))
    lines.append("  muscles: none (not yet supported)")
    return "\n".join(lines)


def read_states(path: str | Path, sk: Skeleton) -> tuple[list[dict[str, np.ndarray]], bool]:
    """Read a state file; returns ([{q, v, a}], was_list)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "file not found")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}:{exc.lineno}:{exc.colno}", f"JSON syntax error: {exc.msg}") from None
    as_list = isinstance(data, list)
    items = data if as_list else [data]
    states = [_state(item, f"{path}: [{i}]" if as_list else f"{path}:", sk) for i, item in enumerate(items)]
    return states, as_list


def _state(item: Any, where: str, sk: Skeleton) -> dict[str, np.ndarray]:
    if not isinstance(item, Mapping):
        raise InputError(where, f"expected an object with keys {', '.join(STATE_KEYS)}")
    for k in item:
        if k not in STATE_KEYS:
            near = difflib.get_close_matches(str(k), STATE_KEYS, n=1)
            raise InputError(f"{where} {k}", f"unknown key '{k}'" + (f"; did you mean '{near[0]}'?" if near else
                                                                     f"; valid keys: {', '.join(STATE_KEYS)}"))
    out = {}
    for key, sym, base in (("coordinates", "q", sk.default_q), ("speeds", "v", np.zeros(sk.n_q)),
                           ("accelerations", "a", np.zeros(sk.n_q))):
        values = np.array(base, dtype=float)
        given = item.get(key, {})
        if not isinstance(given, Mapping):
            raise InputError(f"{where} {key}", "expected an object {coordinate name: number}")
        for name, value in given.items():
            if name not in sk.coordinate_names:
                near = difflib.get_close_matches(name, sk.coordinate_names, n=1)
                raise InputError(f"{where} {key}.{name}", "unknown coordinate" + (
                    f"; did you mean '{near[0]}'?" if near else f"; coordinates: {', '.join(sk.coordinate_names)}"))
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{where} {key}.{name}", f"expected a number (SI units), got {value!r}")
            values[sk.coordinate_names.index(name)] = float(value)
        out[sym] = values
    return out


def evaluate_state(sk: Skeleton, state: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """JSON-ready quantities at one state: gravity-only inverse dynamics, mass matrix, body poses, com."""
    q, v, a = state["q"], state["v"], state["a"]
    tau = np.array(sk.inverse_dynamics(q, v, a, 0)).ravel()
    origins, rotations = {}, {}
    for b in sk.body_names:
        origins[b] = np.array(sk.frame_position(b)(q)).ravel().tolist()
        rotations[b] = np.array(sk.frame_rotation(b)(q)).ravel().tolist()  # row-major
    return {
        "total_mass": sk.spec.total_mass,
        "coordinate_order": list(sk.coordinate_names),
        "mass_matrix": np.array(sk.mass_matrix(q)).tolist(),
        "inverse_dynamics": dict(zip(sk.coordinate_names, tau.tolist())),
        "body_origins": origins,
        "body_rotations": rotations,
        "com": np.array(sk.center_of_mass(q, v)[0]).ravel().tolist(),
    }
