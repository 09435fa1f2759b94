"""Static optimisation problem files (``kind: static``; docs/static_vs_dynamic.md).

::

    kind: static
    name: walk_static
    model: ../../models/opensim/gait10dof18musc.osim
    motion:
      coordinates: ../../models/opensim/data/subject01_walk_IK.mot   # .mot/.sto; degrees if the header says so
      # solution: ../../results/gait/predict_2d/<run>   # or a sinew run directory (instead of coordinates)
      lowpass_hz: 6                 # Hz, zero-phase low-pass of the coordinates (omit: none)
      time: [0.6, 1.9]              # s, frames: the table's rows inside this window
      external_loads: ../../models/opensim/data/subject01_walk_grf.xml   # OpenSim ExternalLoads (optional)
    muscles: {include: ".*"}        # regex over the model's muscles
    reserves: {".*": 1.0}           # coordinate regex: optimal force (N m or N per unit control)
    static:
      criterion: polynomial         # polynomial: min Σ w (x)^p | minmax: min max_i x_i (bound formulation)
      quantity: activation          # x = activation a, or stress F/F0
      exponent: 2                   # p >= 1 (polynomial)
      physiology: false             # false: F = a F0; true: rigid tendon, force–length–velocity and passive force
      passive: true                 # with physiology: the passive fibre force too (OpenSim's tool omits it)
      activation_bounds: [0.01, 1.0]
      weights: {}                   # muscle regex: weight w (default 1)
    solver: {tolerance: 1.0e-10, max_iterations: 1000, print_level: 0}

The objective adds Σ e² of the reserve controls ``e`` (torque = optimal force × e), as
OpenSim's StaticOptimization does for p = 2.
"""
from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..problem.keys import Key, read_keys
from ..yamlio import Reader, beside, describe

TOP_KEYS = ("kind", "name", "model", "motion", "muscles", "reserves", "static", "solver")

MOTION_KEYS = {"coordinates": Key("string", doc=".mot/.sto table, relative to the problem file"),
               "solution": Key("string", doc="a sinew run directory: its motion, contact forces and muscle forces"),
               "lowpass_hz": Key("number", "Hz", minimum=0.0, doc="low-pass cut-off of the coordinates"),
               "time": Key("interval", "s", doc="[start, end] of the analysed frames"),
               "external_loads": Key("string", doc="OpenSim ExternalLoads .xml, relative to the problem file")}
STATIC_KEYS = {"criterion": Key("choice", default="polynomial", choices=("polynomial", "minmax")),
               "quantity": Key("choice", default="activation", choices=("activation", "stress")),
               "exponent": Key("number", default=2.0, minimum=1.0),
               "physiology": Key("boolean", default=False, doc="rigid-tendon force–length–velocity"),
               "passive": Key("boolean", default=True, doc="with physiology: include passive fibre force "
                                                           "(OpenSim's tool leaves it out)"),
               "activation_bounds": Key("interval", default=(0.01, 1.0)),
               "weights": Key("mapping", default={}, doc="{muscle regex: weight}")}
SOLVER_KEYS = {"tolerance": Key("number", default=1e-10, minimum=0.0),
               "constraint_tolerance": Key("number", default=1e-10, minimum=0.0),
               "max_iterations": Key("integer", default=1000, minimum=1),
               "print_level": Key("integer", default=0, minimum=0),
               "linear_solver": Key("string", default="mumps")}


@dataclass(frozen=True)
class MotionSpec:
    """Where the prescribed motion and loads come from (paths resolved; SI units)."""

    coordinates: str | None = None
    lowpass_hz: float | None = None
    window: tuple[float, float] | None = None
    external_loads: str | None = None
    #: a ``sinew solve`` run directory: q, q̇, q̈ at its grid points, its contact forces as
    #: external loads, and its muscle forces to compare with (Anderson & Pandy's test)
    solution: str | None = None


@dataclass(frozen=True)
class StaticSettings:
    """The static-optimisation criterion (module docstring)."""

    criterion: str = "polynomial"
    quantity: str = "activation"
    exponent: float = 2.0
    physiology: bool = False
    activation_bounds: tuple[float, float] = (0.01, 1.0)
    passive: bool = True
    weights: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class StaticSpec:
    """A validated ``kind: static`` problem file."""

    name: str
    file: str
    model: str
    motion: MotionSpec
    include: str = ".*"
    reserves: Mapping[str, float] = field(default_factory=dict)
    settings: StaticSettings = field(default_factory=StaticSettings)
    solver: Mapping[str, Any] = field(default_factory=dict)
    resolved: Mapping[str, Any] = field(default_factory=dict)


def _regex(r: Reader, value: Any, key: str) -> str:
    r.name(value, key)
    try:
        re.compile(value)
    except re.error as exc:
        r.fail(key, f"invalid regex {value!r}: {exc}")
    return value


def parse_static(data: Mapping, file: str, check_solution: bool = True) -> StaticSpec:
    """A :class:`StaticSpec` from a parsed ``kind: static`` mapping (errors name the file and key);
    ``check_solution=False`` accepts a ``motion.solution`` that does not exist yet."""
    r = Reader(file)
    data = r.mapping(data, "", TOP_KEYS, required=("model", "motion"))
    if data.get("kind", "static") != "static":
        r.fail("kind", f"expected static, got {describe(data.get('kind'))}")
    name = r.name(data.get("name", Path(file).stem), "name")
    model = r.name(data["model"], "model")
    if not Path(model).is_absolute() and beside(file, model).exists():
        model = str(beside(file, model))
    m = read_keys(r, data["motion"], "motion", MOTION_KEYS, fixed=())
    if ("coordinates" in m) == ("solution" in m):
        r.fail("motion", "give the motion either as coordinates (a .mot/.sto table) or as solution (a run directory)")
    for k in ("coordinates", "external_loads"):
        if k in m:
            path = beside(file, m[k])
            if not path.is_file():
                r.fail(f"motion.{k}", f"file not found: {path}")
            m[k] = str(path)
    if "solution" in m:
        path = beside(file, m["solution"])
        if check_solution and not (path / "solution.npz").is_file():
            r.fail("motion.solution", f"not a run directory (no solution.npz): {path}")
        if "lowpass_hz" in m:
            r.fail("motion.lowpass_hz", "a solution's motion is smooth already: no filtering")
        m["solution"] = str(path)
    motion = MotionSpec(m.get("coordinates"), m.get("lowpass_hz"), m.get("time"), m.get("external_loads"),
                        m.get("solution"))
    muscles = r.mapping(data.get("muscles", {}) or {}, "muscles", ("include",))
    include = _regex(r, muscles.get("include", ".*"), "muscles.include")
    reserves = r.mapping(data.get("reserves", {}) or {}, "reserves", tuple(data.get("reserves", {}) or {}))
    reserves = {_regex(r, k, f"reserves.{k}"): r.number(v, f"reserves.{k}", "N m or N per unit control",
                                                        positive=True) for k, v in reserves.items()}
    s = read_keys(r, data.get("static", {}) or {}, "static", STATIC_KEYS, fixed=())
    weights = {_regex(r, k, f"static.weights.{k}"): r.number(v, f"static.weights.{k}", "(-)", minimum=0.0)
               for k, v in s["weights"].items()}
    lo, hi = s["activation_bounds"]
    if not 0 <= lo < hi <= 1:
        r.fail("static.activation_bounds", f"expected 0 <= lower < upper <= 1, got [{lo}, {hi}]")
    settings = StaticSettings(criterion=s["criterion"], quantity=s["quantity"], exponent=s["exponent"],
                              physiology=s["physiology"], activation_bounds=(lo, hi), weights=weights,
                              passive=s["passive"])
    solver = read_keys(r, data.get("solver", {}) or {}, "solver", SOLVER_KEYS, fixed=())
    return StaticSpec(name, file, model, motion, include, reserves, settings, solver, dict(data))


def load_static_spec(path: str | Path, overrides: Mapping[str, Any] | None = None) -> StaticSpec:
    """Read a ``kind: static`` file (``extends:`` and ``key.path`` overrides as for problems)."""
    from ..problem.spec import read_problem_data

    return parse_static(read_problem_data(path, overrides), str(path))


__all__ = ["MotionSpec", "StaticSettings", "StaticSpec", "load_static_spec", "parse_static"]
