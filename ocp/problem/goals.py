"""Goals (objective terms or endpoint constraints) and constraints, built from the spec.

A goal contributes ``weight * value`` to the objective, where the value is an integral over
the phase of a per-grid-point ``integrand(x, z, u, p)`` and/or an ``endpoint`` term of the
initial/final point and the final time. With ``mode: constraint`` an endpoint goal's value is
bounded instead (``bounds: [lo, hi]``). The objective breakdown per named goal is kept.

Goal types (``type:``): ``effort`` (∫ Σ|u|^exponent dt over controls matching ``controls``;
by default actuator controls and muscle excitations, not tendon-force derivatives),
``final_time`` (t_f, s), ``endpoint`` (an output at ``at: initial|final``; ``sense:
minimize|maximize``), ``integral`` (∫ output^exponent dt).
Constraint types: ``path`` (an output within ``bounds`` at every grid point), ``endpoint``
(an output at ``at`` within ``bounds``), ``equal`` (``pairs`` of outputs equal at every grid
point, e.g. left = right).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

import casadi as ca

from ..errors import InputError
from .spec import ConstraintSpec, GoalSpec


@dataclass(frozen=True)
class Goal:
    """A named objective term: ``weight * (∫ integrand dt + endpoint)``, or a constraint on it."""

    name: str
    weight: float
    where: str
    integrand: ca.Function | None = None  # (x, z, u, p) -> scalar
    endpoint: Callable | None = None      # (point0, pointf, t0, tf) -> scalar; point = output evaluator
    mode: str = "cost"
    bounds: tuple[float, float] | None = None
    #: per-point data for the integrand: times (s, n_points) -> (n_data × n_points); the
    #: integrand then takes it as a fifth input (x, z, u, p, data)
    reference: Callable | None = None
    #: the whole goal value is divided by this endpoint quantity (e.g. the CoM displacement)
    divide_by: Callable | None = None
    #: a term of all grid values at once: (X, Z, U, times) -> scalar (e.g. control rates)
    on_grid: Callable | None = None


@dataclass(frozen=True)
class Constraint:
    name: str
    where: str
    output: ca.Function  # (x, z, u, p) -> vector
    bounds: tuple[float, float]
    at: str  # "path" | "initial" | "final"


def _output(model, name: str, where: str) -> ca.Function:
    if not isinstance(name, str):
        raise InputError(f"{where}.output", f"expected an output name, got {name!r}")
    try:
        return model.output(name)
    except KeyError as exc:
        raise InputError(f"{where}.output", str(exc).strip("'\"")) from None


def make_goal(spec: GoalSpec, model, base_dir: str = ".", fixed_time: bool = True) -> Goal:
    p, w = spec.params, spec.where
    mode = p.get("mode", "cost")
    if mode not in ("cost", "constraint"):
        raise InputError(f"{w}.mode", f"expected cost or constraint, got {mode!r}")
    bounds = tuple(p["bounds"]) if "bounds" in p else None
    if mode == "constraint" and bounds is None:
        raise InputError(f"{w}.bounds", "a goal in constraint mode needs bounds: [lower, upper]")
    if spec.type == "periodicity":
        return _periodicity(spec, model)
    if spec.type == "average_speed":
        out = _output(model, p["output"], w)
        target = float(p["target"])
        b = bounds if bounds is not None else (target, target)
        mode = p.get("mode", "constraint")
        return Goal(spec.name, spec.weight, w, mode=mode, bounds=b,
                    endpoint=lambda p0, pf, t0, tf: (pf(out) - p0(out)) / (tf - t0) - (0 if mode == "constraint"
                                                                                        else target))
    if spec.type == "effort":
        exponent = p.get("exponent", 2)
        if not isinstance(exponent, (int, float)) or isinstance(exponent, bool) or exponent < 1:
            raise InputError(f"{w}.exponent", f"expected a number >= 1, got {exponent!r}")
        # like Moco's MocoControlGoal: actuator controls and excitations, not the tendon-force
        # derivatives of implicit tendons (unless asked for by an explicit pattern)
        idx = _matching_controls(model, p, w, skip_derivatives="controls" not in p)
        x, z, u, pp = _point_symbols(model)
        sel = ca.vertcat(*[u[i] for i in idx])
        val = ca.sumsqr(sel) if exponent == 2 else ca.sum1((sel ** 2 + 1e-12) ** (exponent / 2))
        f = ca.Function(f"effort_{spec.name}", [x, z, u, pp], [val])
        divide = None
        if p.get("divide_by_displacement", False):  # Moco's divide_by_displacement: |Δ CoM|
            com = model.output("com_position")
            divide = lambda p0, pf, t0, tf: ca.norm_2(pf(com) - p0(com))  # noqa: E731
        return Goal(spec.name, spec.weight, w, integrand=f, divide_by=divide)
    if spec.type == "final_time":
        return Goal(spec.name, spec.weight, w, endpoint=lambda p0, pf, t0, tf: tf - t0, mode=mode, bounds=bounds)
    if spec.type == "endpoint":
        out = _output(model, p["output"], w)
        if out.size1_out(0) != 1:
            raise InputError(f"{w}.output", f"'{p['output']}' has {out.size1_out(0)} components; pick one with [i]")
        at = p.get("at", "final")
        if at not in ("initial", "final"):
            raise InputError(f"{w}.at", f"expected initial or final, got {at!r}")
        sense = p.get("sense", "minimize")
        if sense not in ("minimize", "maximize"):
            raise InputError(f"{w}.sense", f"expected minimize or maximize, got {sense!r}")
        sign = -1.0 if sense == "maximize" and mode == "cost" else 1.0
        return Goal(spec.name, spec.weight, w, mode=mode, bounds=bounds,
                    endpoint=lambda p0, pf, t0, tf: sign * (p0 if at == "initial" else pf)(out))
    if spec.type == "integral":
        out = _output(model, p["output"], w)
        exponent = p.get("exponent", 1)
        x, z, u, pp = _point_symbols(model)
        val = ca.sum1(out(x, z, u, pp) ** exponent)
        return Goal(spec.name, spec.weight, w, integrand=ca.Function(f"integral_{spec.name}", [x, z, u, pp], [val]))
    if spec.type == "state_tracking":
        return _state_tracking(spec, model, base_dir, fixed_time)
    if spec.type == "contact_tracking":
        return _contact_tracking(spec, model, base_dir, fixed_time)
    if spec.type == "control_rate":
        idx = _matching_controls(model, p, w)

        def rates(X, Z, U, times, idx=idx):
            dU = U[idx, 1:] - U[idx, :-1]
            dt = times[1:] - times[:-1]
            return ca.sum2(ca.sum1(dU ** 2) / dt)  # Σ (Δu/Δt)² Δt
        return Goal(spec.name, spec.weight, w, on_grid=rates)
    raise InputError(f"{w}.type", f"goal type {spec.type!r} is not implemented yet")


def _matching_controls(model, params, where: str, skip_derivatives: bool = False) -> list[int]:
    """Indices of the controls matching ``params["controls"]`` (a regex over full names or their
    last part; default all), optionally without implicit tendon-force derivatives."""
    pattern = params.get("controls", ".*")
    idx = [i for i, n in enumerate(model.control_names)
           if (re.fullmatch(pattern, n) or re.fullmatch(pattern, n.split("/")[-1]))
           and not (skip_derivatives and n.endswith("/tendon_force_derivative"))]
    if not idx:
        raise InputError(f"{where}.controls", f"pattern {pattern!r} matches no control; controls: "
                                              f"{', '.join(model.control_names) or 'none'}")
    return idx


def _read_table(spec: GoalSpec, base_dir: str, fixed_time: bool):
    from pathlib import Path

    from ..io.sto import read_sto

    p, w = spec.params, spec.where
    if not fixed_time:
        raise InputError(f"{w}", f"{spec.type.replace('_', ' ')} needs a fixed final time (time.final a number)")
    path = Path(p["file"]) if Path(p["file"]).is_absolute() else Path(base_dir) / p["file"]
    try:
        return (path, *read_sto(path))
    except InputError as exc:
        raise InputError(f"{w}.file", f"{exc}") from None


def _reference(spec: GoalSpec, time, data):
    """Cubic spline of (optionally low-pass filtered) table rows, checked to cover the phase."""
    import numpy as np
    from scipy.interpolate import CubicSpline

    if "lowpass_hz" in spec.params:
        from scipy.signal import butter, filtfilt

        fs = 1.0 / np.mean(np.diff(time))
        b, a = butter(4, float(spec.params["lowpass_hz"]) / (0.5 * fs))
        data = filtfilt(b, a, data, axis=1)
    spline = CubicSpline(time, data, axis=1)

    def reference(times):
        if times[0] < time[0] - 1e-9 or times[-1] > time[-1] + 1e-9:
            raise InputError(f"{spec.where}.file", f"the table covers [{time[0]}, {time[-1]}] s, the problem "
                                                   f"[{times[0]}, {times[-1]}] s")
        return spline(times)
    return reference


def _point_symbols(model):
    return [ca.SX.sym(k, n) for k, n in (("x", len(model.state_names)), ("z", len(model.algebraic_names)),
                                         ("u", len(model.control_names)), ("p", len(model.parameter_names)))]


def _contact_tracking(spec: GoalSpec, model, base_dir: str, fixed_time: bool) -> Goal:
    import numpy as np

    p, w = spec.params, spec.where
    path, time, cols, _ = _read_table(spec, base_dir, fixed_time)
    groups = p["groups"]
    if not isinstance(groups, dict) or not groups:
        raise InputError(f"{w}.groups", "expected a mapping {column prefix: [contact sphere names]}")
    args = _point_symbols(model)
    rows, forces = [], []
    for prefix, spheres in groups.items():
        missing = [f"{prefix}{c}" for c in "xyz" if f"{prefix}{c}" not in cols]
        if missing:
            raise InputError(f"{w}.groups.{prefix}", f"{path} has no column {', '.join(missing)}")
        if not isinstance(spheres, list) or not spheres:
            raise InputError(f"{w}.groups.{prefix}", "expected a list of contact sphere names")
        total = 0
        for sphere in spheres:
            total = total + _output(model, f"contact/{sphere}/force", f"{w}.groups.{prefix}")(*args)
        forces.append(total)
        rows += [cols[f"{prefix}{c}"] for c in "xyz"]
    data = np.array(rows)
    scale = np.ones(len(rows))
    if p.get("normalize", False):
        scale = np.maximum(np.abs(data).max(axis=1), 1e-12)
    r = ca.SX.sym("r", len(rows))
    err = (ca.vertcat(*forces) - r) / ca.DM(scale)
    f = ca.Function(f"contact_tracking_{spec.name}", [*args, r], [ca.sumsqr(err)])
    return Goal(spec.name, spec.weight, w, integrand=f, reference=_reference(spec, time, data))


def _state_tracking(spec: GoalSpec, model, base_dir: str, fixed_time: bool) -> Goal:
    import numpy as np

    from ..io.sto import variable_columns

    p, w = spec.params, spec.where
    path, time, cols, header = _read_table(spec, base_dir, fixed_time)
    found = variable_columns(model.state_names, cols, header, model.skeleton.spec)
    weights = p.get("weights")
    if weights is not None and not isinstance(weights, dict):
        raise InputError(f"{w}.weights", "expected a mapping {variable regex: weight}")
    tracked, wts = [], []
    for name in model.state_names:
        if name not in found:
            continue
        weight = 1.0
        if weights is not None:
            hits = [float(v) for k, v in weights.items() if re.fullmatch(k, name)]
            weight = hits[-1] if hits else 0.0
        if weight:
            tracked.append(name)
            wts.append(weight)
    if not tracked:
        raise InputError(f"{w}.file", f"no column of {path} matches a state of the problem (expected sinew names, "
                                      "OpenSim state paths or coordinate names)")
    data = np.array([found[n] for n in tracked])
    idx = [model.state_names.index(n) for n in tracked]
    x, z, u, pp = _point_symbols(model)
    r = ca.SX.sym("r", len(tracked))
    err = ca.vertcat(*[x[i] for i in idx]) - r
    f = ca.Function(f"tracking_{spec.name}", [x, z, u, pp, r], [ca.dot(ca.DM(wts), err ** 2)])
    return Goal(spec.name, spec.weight, w, integrand=f, reference=_reference(spec, time, data))


def _periodicity(spec: GoalSpec, model) -> Goal:
    p, w = spec.params, spec.where
    names = [*model.state_names, *model.control_names]
    pairs: list[tuple[str, str, float]] = []  # (final variable, initial variable, sign)
    for pattern in p.get("same", []) or []:
        hits = [n for n in names if re.fullmatch(pattern, n)]
        if not hits:
            raise InputError(f"{w}.same", f"pattern {pattern!r} matches no state or control")
        pairs += [(n, n, 1.0) for n in hits]
    for pattern in p.get("negate", []) or []:
        hits = [n for n in names if re.fullmatch(pattern, n)]
        if not hits:
            raise InputError(f"{w}.negate", f"pattern {pattern!r} matches no state or control")
        pairs += [(n, n, -1.0) for n in hits]
    for i, pair in enumerate(p.get("swap", []) or []):
        if not (isinstance(pair, (list, tuple)) and len(pair) == 2 and all(n in names for n in pair)):
            raise InputError(f"{w}.swap[{i}]", f"expected a pair of variable names, got {pair!r}")
        pairs += [(pair[0], pair[1], 1.0), (pair[1], pair[0], 1.0)]
    if not pairs:
        raise InputError(w, "a periodicity goal needs same, swap or negate entries")
    outs = {n: model.output(n) for pair in pairs for n in pair[:2]}
    mode = p.get("mode", "constraint")

    def residual(p0, pf, t0, tf):
        r = ca.vertcat(*[pf(outs[a]) - sign * p0(outs[b]) for a, b, sign in pairs])
        return r if mode == "constraint" else ca.sumsqr(r)
    return Goal(spec.name, spec.weight, w, endpoint=residual, mode=mode,
                bounds=tuple(p["bounds"]) if "bounds" in p else (0.0, 0.0))


def make_constraint(spec: ConstraintSpec, model) -> Constraint:
    if spec.type == "equal":  # pairs of outputs equal at every grid point (e.g. left = right)
        pairs = spec.params["pairs"]
        if not isinstance(pairs, list) or not pairs:
            raise InputError(f"{spec.where}.pairs", "expected a list of [output, output] pairs")
        diffs = []
        args = _point_symbols(model)
        for i, pair in enumerate(pairs):
            if not (isinstance(pair, (list, tuple)) and len(pair) == 2):
                raise InputError(f"{spec.where}.pairs[{i}]", f"expected [output, output], got {pair!r}")
            a, b = (_output(model, n, f"{spec.where}.pairs[{i}]") for n in pair)
            diffs.append(a(*args) - b(*args))
        f = ca.Function(f"equal_{spec.name}", args, [ca.vertcat(*diffs)])
        return Constraint(spec.name, spec.where, f, (0.0, 0.0), "path")
    out = _output(model, spec.params["output"], spec.where)
    at = "path" if spec.type == "path" else spec.params["at"]
    return Constraint(spec.name, spec.where, out, tuple(spec.params["bounds"]), at)
