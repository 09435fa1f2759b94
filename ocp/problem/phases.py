"""Multi-phase problems: consecutive phases of one model, linked by continuity.

A problem file with ``phases:`` is a sequence of single-phase problems. Every top-level key
but ``name``, ``time``, ``solver``, ``phases`` and ``continuity`` is a default for every phase
(merged key by key, as ``extends:``); each phase overrides what differs and gives its
``duration`` (s; a number, or ``[lo, hi]`` for a free duration)::

    name: hop
    model: ...
    time: {initial: 0.0}                   # s, start of the first phase
    goals: {effort: {type: effort}}        # in every phase
    phases:
      push_off: {duration: [0.2, 1.0], mesh: {intervals: 20}}
      flight:   {duration: [0.05, 0.5], dynamics: {contact: false},
                 goals: {apex: {type: endpoint, output: "com_position[1]", weight: -1}}}
    continuity: {exclude: []}              # regexes of states not linked between phases

Links: every state the two phases share (not excluded) is continuous, ``x_next(t0) =
x_prev(tf)`` (one equality per state, in physical units); optimised design parameters are
equal in every phase; NLP parameters are shared. Phase k starts when phase k−1 ends: its time
is absolute when all earlier durations are fixed; after a free-duration phase it is not known
when the NLP is built, so such phases may not track tables against time. The objective is the
sum of the phases' objectives (terms named ``<phase>/<goal>``).
"""
from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..yamlio import Reader, describe
from .spec import (
    ProblemSpec,
    SolverSpec,
    _interval,
    deep_merge,
    parse_problem,
    read_problem_data,
)

#: keys a phase may set (besides its duration); the others are shared by all phases
PHASE_KEYS = ("dynamics", "mesh", "variables", "goals", "constraints", "guess", "metrics", "references", "start")
#: goal types that need absolute, fixed times
TIMED_GOALS = ("state_tracking", "contact_tracking")


@dataclass(frozen=True)
class PhasedSpec:
    """A validated multi-phase problem: one :class:`ProblemSpec` per phase (same model)."""

    name: str
    file: str
    phase_names: tuple[str, ...]
    phases: tuple[ProblemSpec, ...]
    solver: SolverSpec
    continuity_exclude: tuple[str, ...] = ()
    resolved: dict[str, Any] = field(default_factory=dict)

    def linked(self, names_a, names_b) -> list[str]:
        """States continuous from one phase (names_a) to the next (names_b): shared, not excluded."""
        return [n for n in names_a if n in names_b and not any(re.fullmatch(x, n) for x in self.continuity_exclude)]


def load_spec(path: str | Path, overrides: Mapping[str, Any] | None = None) -> ProblemSpec | PhasedSpec:
    """A single-phase :class:`ProblemSpec` or, for a file with ``phases:``, a :class:`PhasedSpec`."""
    data = read_problem_data(path, overrides)
    if "phases" not in data:
        return parse_problem(data, str(path))
    return parse_phased(data, str(path))


def parse_phased(data: Mapping, file: str) -> PhasedSpec:
    r = Reader(file)
    top = {k: v for k, v in data.items() if k not in ("phases", "continuity", "time")}
    if top.get("start") is not None:
        r.fail("start", "a phased problem's held start belongs in its first phase (phases.<first>.start)")
    phases = data["phases"]
    if not isinstance(phases, Mapping) or not phases:
        r.fail("phases", f"expected a mapping of phase name to its settings, got {describe(phases)}")
    t = r.mapping(data.get("time", {}) or {}, "time", ("initial",))
    t_start: float | None = r.number(t.get("initial", 0.0), "time.initial", "s")
    cont = r.mapping(data.get("continuity", {}) or {}, "continuity", ("exclude",))
    exclude = cont.get("exclude", []) or []
    if not isinstance(exclude, list) or not all(isinstance(x, str) for x in exclude):
        r.fail("continuity.exclude", f"expected a list of variable names or regexes, got {describe(exclude)}")
    for x in exclude:
        try:
            re.compile(x)
        except re.error as exc:
            r.fail("continuity.exclude", f"invalid regex {x!r}: {exc}")
    problem = r.name(data.get("name", Path(file).stem), "name")
    names, specs = [], []
    for name, phase in phases.items():
        key = f"phases.{name}"
        r.name(name, key)
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", str(name)):
            r.fail(key, "a phase name is a letter followed by letters, digits or underscores")
        phase = r.mapping(phase, key, ("duration", *PHASE_KEYS), required=("duration",))
        lo, hi = _interval(r, phase["duration"], f"{key}.duration", "s")
        if lo <= 0:
            r.fail(f"{key}.duration", f"expected a positive duration in s, got {phase['duration']}")
        if "start" in phase and names:
            r.fail(f"{key}.start", "only the first phase may have a held start (the others continue the one before)")
        merged = deep_merge(top, {k: v for k, v in phase.items() if k != "duration"})
        merged["name"] = f"{problem}.{name}"
        relative = t_start is None
        t0 = 0.0 if relative else t_start
        merged["time"] = {"initial": t0, "final": t0 + lo if lo == hi else [t0 + lo, t0 + hi]}
        spec = parse_problem(merged, file, prefix=key)
        if spec.mesh.refine_from:
            r.fail(f"{key}.mesh.refine_from", "mesh continuation is not available for phased problems "
                                              "(solve a coarse run and pass it with --guess)")
        if spec.guess.get("starts"):
            r.fail(f"{key}.guess.starts", "multiple starts are not available for phased problems")
        if relative:
            for g in spec.goals:
                if g.type in TIMED_GOALS:
                    raise InputError(g.where, f"{g.type} needs absolute times, but an earlier phase has a free "
                                              "duration (give the earlier phases fixed durations)")
        names.append(str(name))
        specs.append(spec)
        t_start = None if relative or lo != hi else t0 + lo
    return PhasedSpec(name=problem, file=file, phase_names=tuple(names),
                      phases=tuple(specs), solver=specs[0].solver, continuity_exclude=tuple(exclude),
                      resolved=copy.deepcopy(dict(data)))


__all__ = ["PHASE_KEYS", "PhasedSpec", "load_spec", "parse_phased"]
