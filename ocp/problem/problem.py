"""Problem: a dynamics model, time bounds, variable infos, goals and constraints.

:func:`build_problem` turns a validated :class:`~ocp.problem.spec.ProblemSpec` into a
:class:`Problem`; :func:`ocp.transcription.transcribe` makes the NLP.
"""
from __future__ import annotations

import dataclasses
import re
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, suggest
from .goals import Constraint, Goal, goal_parameters, make_constraint, make_goal
from .spec import ProblemSpec


@dataclass(frozen=True)
class VariableInfo:
    """Bounds (lo, hi), optional initial/final bounds, and the scale of one variable (SI units)."""

    name: str
    bounds: tuple[float, float]
    initial: tuple[float, float] | None = None
    final: tuple[float, float] | None = None
    scale: float = 1.0


@dataclass(frozen=True)
class Problem:
    spec: ProblemSpec
    model: object  # ocp.dynamics.Dynamics
    infos: dict[str, VariableInfo]
    goals: tuple[Goal, ...]
    constraints: tuple[Constraint, ...]
    #: the held start's pre-solve (ocp/problem/start.py), or None
    start: object = None

    @property
    def name(self) -> str:
        return self.spec.name


def build_problem(spec: ProblemSpec) -> Problem:
    """Model, variable infos, goals and constraints from a problem spec."""
    from ..model import load_model
    from ..model.skeleton import Skeleton
    from ..dynamics import MusculoskeletalDynamics

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # .osim parts not used by torque-driven problems
        model_spec = load_model(spec.model)
    actuators = list(spec.actuators)
    if spec.muscles is not None and spec.muscles.model_actuators:  # e.g. 2D_gait's lumbar actuator
        from .spec import ActuatorSpec
        given = {a.coordinate for a in actuators}
        actuators += [ActuatorSpec(a.coordinate, a.optimal_force, (max(a.min_control, -1e3), min(a.max_control, 1e3)))
                      for a in model_spec.actuators if a.coordinate not in given]
    skeleton = Skeleton(model_spec)
    fit_ranges = {}  # polynomial muscle paths are fitted over the problem's coordinate bounds
    for c in skeleton.coordinate_names:
        for v in spec.variables:
            if isinstance(v.bounds, tuple) and re.fullmatch(v.pattern, f"/q/{c}") and np.all(np.isfinite(v.bounds)):
                fit_ranges[c] = v.bounds
    options = dataclasses.replace(spec.dynamics, actuators=tuple(actuators))
    model = MusculoskeletalDynamics(skeleton, options, where=f"{spec.file}: ", fit_ranges=fit_ranges)
    infos = variable_infos(spec, model)
    from pathlib import Path

    base = str(Path(spec.file).parent)
    keyed = goal_parameters(spec.goals, spec.parameters)
    goals = tuple(make_goal(g, model, base, not spec.free_final_time, keyed.get(g.name)) for g in spec.goals)
    constraints = tuple(make_constraint(c, model) for c in spec.constraints)
    problem = Problem(spec, model, infos, goals, constraints)
    if spec.start is not None:
        from .start import HeldStart, with_held_initial

        held = HeldStart(problem, spec.start, tuple(make_constraint(c, model) for c in spec.start.constraints))
        point = held.solve(nominal_parameters(model))  # a pose that cannot be held fails here, as input
        infos = with_held_initial(infos, point, [*model.state_names, *model.control_names])
        problem = dataclasses.replace(problem, infos=infos, start=held)
    return problem


def nominal_parameters(model) -> np.ndarray:
    """The model's parameter vector at the parameters' values (design variables: their guesses,
    else their bounds' midpoints), SI units."""
    out = []
    for par in getattr(model, "parameters", ()):
        if not par.optimized:
            out.append(par.value)
        else:
            out.append(par.guess if par.guess is not None else 0.5 * (par.bounds[0] + par.bounds[1]))
    return np.array(out, dtype=float)


def _default_scale(lo: float, hi: float) -> float:
    m = max(abs(lo), abs(hi))
    return float(m) if np.isfinite(m) and m > 0 else 1.0


def variable_infos(spec: ProblemSpec, model) -> dict[str, VariableInfo]:
    names = [*model.state_names, *model.control_names, *model.algebraic_names]
    settings = {n: {"bounds": model.default_bounds(n), "initial": None, "final": None, "scale": None} for n in names}
    for v in spec.variables:
        matched = [n for n in names if re.fullmatch(v.pattern, n)]
        if not matched:
            raise InputError(v.where, "matches no variable" + suggest(v.pattern, names, "variables"))
        for n in matched:
            s = settings[n]
            if v.bounds == "from_model":
                s["bounds"] = model.default_bounds(n)
            elif v.bounds == "unconstrained":
                s["bounds"] = (-np.inf, np.inf)
            elif v.bounds is not None:
                s["bounds"] = v.bounds
            for k in ("initial", "final", "scale"):
                if getattr(v, k) is not None:
                    s[k] = getattr(v, k)
            for k in ("initial", "final"):
                if s[k] is not None and (s[k][0] < s["bounds"][0] - 1e-12 or s[k][1] > s["bounds"][1] + 1e-12):
                    raise InputError(v.where, f"{k} value {list(s[k])} of '{n}' lies outside its bounds "
                                              f"{list(s['bounds'])}")
    return {n: VariableInfo(n, tuple(map(float, s["bounds"])), s["initial"], s["final"],
                            s["scale"] if s["scale"] is not None else _default_scale(*s["bounds"]))
            for n, s in settings.items()}
