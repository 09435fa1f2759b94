"""Numbers about a model for people and for cross-checks (``sinew model``).

State files (JSON) are ``{"coordinates": {name: value}, "speeds": {...}, "accelerations": {...}}``
in SI units (rad, m, rad/s, m/s, rad/s², m/s²) or a list of such objects. Missing coordinates
take their default value, missing speeds and accelerations are zero. Models with muscles also
accept ``"activations": {muscle: a}`` (-, in [0, 1]; missing muscles 0), used for the tendon
forces at fibre–tendon equilibrium (:func:`evaluate_muscles`).
"""
from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, suggest
from .skeleton import Skeleton

STATE_KEYS = ("coordinates", "speeds", "accelerations", "activations")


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
    lines += muscle_summary_lines(spec)
    return "\n".join(lines)


def muscle_summary_lines(spec) -> list[str]:
    """Summary lines of a model's muscles (name, type, F0, path points, wraps) and actuators."""
    if not spec.muscles:
        lines = ["  muscles: none"]
    else:
        lines = [f"  {len(spec.muscles)} muscles (F0 in N; path points; wrap objects):"]
        for m in spec.muscles:
            kinds = [p.kind for p in m.path_points]
            extra = ", ".join(f"{kinds.count(k)} {k}" for k in ("conditional", "moving") if k in kinds)
            wraps = ", ".join(w.wrap_object for w in m.wraps) or "-"
            lines.append(f"    {m.name:<18} {m.type:<30} F0 {m.max_isometric_force:9.2f}  "
                         f"{len(m.path_points)} points{f' ({extra})' if extra else ''}  wraps: {wraps}")
    for a in getattr(spec, "actuators", ()):
        lines.append(f"  coordinate actuator {a.name}: {a.coordinate}, optimal force {a.optimal_force:g}, "
                     f"control [{a.min_control:g}, {a.max_control:g}]")
    return lines


def muscle_summary(spec) -> list[dict[str, Any]]:
    """JSON-ready muscle list for ``sinew model MODEL --json``."""
    return [{"name": m.name, "type": m.type, "max_isometric_force": m.max_isometric_force,
             "optimal_fiber_length": m.optimal_fiber_length, "tendon_slack_length": m.tendon_slack_length,
             "path_points": len(m.path_points), "wraps": [w.wrap_object for w in m.wraps]} for m in spec.muscles]


def evaluate_muscles(sk: Skeleton, state: Mapping[str, np.ndarray], paths=None) -> dict[str, Any]:
    """JSON-ready muscle quantities at one state (empty for a model without muscles).

    ``muscle_tendon_lengths`` {muscle: m}, ``muscle_tendon_speeds`` {muscle: m/s, lengthening
    positive}, ``moment_arms`` {muscle: {coordinate: m (or - for a translational coordinate)}},
    and ``tendon_forces`` {muscle: N} at fibre–tendon equilibrium (dF~T/dt = 0) for the state's
    activations (default 0); a muscle with ``ignore_tendon_compliance`` has a rigid tendon. A
    muscle without an equilibrium in F~T ∈ [0, 5] gets ``null``.
    """
    spec = sk.spec
    if not spec.muscles:
        return {}
    from .muscles import MuscleSet
    from .paths import MusclePaths, muscle_parameters

    paths = paths if paths is not None else MusclePaths(sk)
    q, v = state["q"], state["v"]
    a = np.asarray(state.get("activations", np.zeros(paths.n_muscles)), dtype=float)
    lengths = np.array(paths.lengths(q)).ravel()
    speeds = np.array(paths.speeds(q, v)).ravel()
    arms = np.array(paths.moment_arms(q))
    muscles = MuscleSet(muscle_parameters(paths.muscles, where=f"{spec.source}: muscles"))
    forces = np.full(paths.n_muscles, np.nan)
    rigid = np.array([m.ignore_tendon_compliance for m in paths.muscles])
    if rigid.any():
        out = muscles.rigid_force(a, lengths, speeds)
        forces[rigid] = np.array(out[0]).ravel()[rigid]
    if (~rigid).any():
        try:
            forces[~rigid] = (muscles.params.max_isometric_force * muscles.equilibrium_norm_tendon_force(
                a, lengths, speeds))[~rigid]
        except ValueError:  # some muscle has no root: solve one by one
            for i in np.flatnonzero(~rigid):
                one = MuscleSet(muscles.params.subset([paths.names[i]]))
                try:
                    forces[i] = float(one.params.max_isometric_force[0]
                                      * one.equilibrium_norm_tendon_force(a[i], lengths[i], speeds[i])[0])
                except ValueError:
                    pass
    return {
        "muscle_order": list(paths.names),
        "muscle_tendon_lengths": dict(zip(paths.names, lengths.tolist())),
        "muscle_tendon_speeds": dict(zip(paths.names, speeds.tolist())),
        "moment_arms": {m: dict(zip(paths.coordinate_names, arms[i].tolist())) for i, m in enumerate(paths.names)},
        "tendon_forces": {m: (None if np.isnan(f) else float(f)) for m, f in zip(paths.names, forces)},
    }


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
            raise InputError(f"{where} {k}", f"unknown key '{k}'" + suggest(str(k), STATE_KEYS, "valid keys"))
    out = {}
    for key, sym, base in (("coordinates", "q", sk.default_q), ("speeds", "v", np.zeros(sk.n_q)),
                           ("accelerations", "a", np.zeros(sk.n_q))):
        values = np.array(base, dtype=float)
        given = item.get(key, {})
        if not isinstance(given, Mapping):
            raise InputError(f"{where} {key}", "expected an object {coordinate name: number}")
        for name, value in given.items():
            if name not in sk.coordinate_names:
                raise InputError(f"{where} {key}.{name}", "unknown coordinate" +
                                 suggest(name, sk.coordinate_names, "coordinates"))
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{where} {key}.{name}", f"expected a number (SI units), got {value!r}")
            values[sk.coordinate_names.index(name)] = float(value)
        out[sym] = values
    muscles = [m.name for m in sk.spec.muscles]
    given = item.get("activations", {})
    if given and not muscles:
        raise InputError(f"{where} activations", "the model has no muscles")
    if not isinstance(given, Mapping):
        raise InputError(f"{where} activations", "expected an object {muscle name: activation}")
    activations = np.zeros(len(muscles))
    for name, value in given.items():
        if name not in muscles:
            raise InputError(f"{where} activations.{name}", "unknown muscle" + suggest(name, muscles, "muscles"))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 1:
            raise InputError(f"{where} activations.{name}", f"expected a number in [0, 1], got {value!r}")
        activations[muscles.index(name)] = float(value)
    out["activations"] = activations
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
