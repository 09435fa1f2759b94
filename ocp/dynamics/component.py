"""The component protocol: how a piece of physics joins a model's dynamics.

A model's dynamics (:class:`ocp.dynamics.assembly.Dynamics`) is a list of components. Each
one *declares* its named variables (states, controls, algebraic variables, each with default
bounds and guess) and the quantities it lets a problem turn into NLP parameters, then, given
the assembled symbols of one grid point (a :class:`System`), *contributes*:

1. :meth:`Component.forces`: generalized forces (``system.tau``, N m or N) and body wrenches
   (``system.W``, 6 × n_bodies, about the ground origin, ground axes);
2. :meth:`Component.equations`: the time derivatives of its own states, algebraic residuals
   (``= 0``), path constraints (at every grid point) and initial-point constraints;
3. :meth:`Component.outputs`: named physical quantities, each a thunk returning a CasADi SX
   expression of the grid point's ``(x, z, u, p)`` (built only when asked for).

All forces are contributed before any equation is formed, so equations (inverse or forward
dynamics) see the sum of every component's forces. A component knows nothing of the
transcription, goals, solver or CLI. Adding one: docs/architecture.md.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

import casadi as ca
import numpy as np

INF = np.inf


@dataclass(frozen=True)
class Variable:
    """A named variable with its default bounds and guess (SI units); ``guess`` None: the
    bounds' midpoint (or zero where unbounded)."""

    name: str
    bounds: tuple[float, float] = (-INF, INF)
    guess: float | None = None


@dataclass(frozen=True)
class Declaration:
    """What a component adds to the model's variables, in order, and which of its quantities may
    be NLP parameters (``target: nominal value``, e.g. ``actuator/hip_r/optimal_force``)."""

    states: tuple[Variable, ...] = ()
    controls: tuple[Variable, ...] = ()
    algebraics: tuple[Variable, ...] = ()
    parameter_targets: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class PointConstraint:
    """A constraint of one grid point: ``lower <= fn(x, z, u, p) <= upper``; ``label`` names it
    in infeasibility reports."""

    label: str
    fn: ca.Function
    lower: float
    upper: float


@dataclass
class Equations:
    """A component's equations at one grid point (each list may be empty)."""

    xdot: list = field(default_factory=list)          # SX, one entry per block of its states, in order
    residuals: list = field(default_factory=list)     # (names of its rows, SX), = 0
    #: (label, Function name, SX, lower, upper) at every grid point / at the initial point
    path: list = field(default_factory=list)
    initial: list = field(default_factory=list)


Outputs = dict[str, Callable[[], ca.SX]]


class Component(Protocol):
    """What every component provides (see the module docstring). :class:`Base` gives no-op
    defaults for the hooks a component does not need."""

    name: str

    def declare(self) -> Declaration: ...

    def forces(self, s: System) -> None: ...

    def equations(self, s: System) -> Equations: ...

    def outputs(self, s: System) -> Outputs: ...


class Base:
    """No-op defaults for :class:`Component`'s hooks."""

    name = "component"

    def declare(self) -> Declaration:
        return Declaration()

    def forces(self, s: System) -> None:
        return None

    def equations(self, s: System) -> Equations:
        return Equations()

    def outputs(self, s: System) -> Outputs:
        return {}


class System:
    """The symbols of one grid point shared by the components: the whole ``x, z, u, p`` vectors,
    each component's own slices of them, the skeleton's ``q, v`` and accelerations ``a``, and
    the force accumulators ``tau`` (n_q) and ``W`` (6 × n_bodies).

    ``a`` is set by the skeleton component (algebraic variables in implicit mode; forward
    dynamics of the accumulated forces in explicit mode) after all forces are in."""

    def __init__(self, skeleton, components, declarations, parameters, bindings: dict[str, int]):
        self.skeleton = skeleton
        sizes = {k: sum(len(getattr(d, k)) for d in declarations) for k in ("states", "controls", "algebraics")}
        self.x = ca.SX.sym("x", sizes["states"])
        self.z = ca.SX.sym("z", sizes["algebraics"])
        self.u = ca.SX.sym("u", sizes["controls"])
        self.p = ca.SX.sym("p", len(parameters))
        self._slices: dict[int, dict[str, slice]] = {}
        start = dict.fromkeys(sizes, 0)
        for comp, d in zip(components, declarations):
            own = {}
            for k in sizes:
                n = len(getattr(d, k))
                own[k] = slice(start[k], start[k] + n)
                start[k] += n
            self._slices[id(comp)] = own
        n = skeleton.n_q
        #: the clock's time (s) if a component declares the state ``/time`` (ocp/dynamics/prescribed.py)
        names = [v.name for d in declarations for v in d.states]
        self.time = self.x[names.index("/time")] if "/time" in names else None
        #: the skeleton's coordinates and speeds: its states, or a prescribed motion's at ``time``
        self.q, self.v = components[0].positions_and_speeds(self)
        self.a = None
        self.tau = ca.SX.zeros(n)
        self.W = ca.SX.zeros(6, len(skeleton.body_names))
        #: concrete target -> index of the NLP parameter bound to it (Dynamics.bindings)
        self._param_index = dict(bindings)
        #: target -> nominal value as declared; a ``relative`` parameter is a factor of it
        self._nominal = {t: v for d in declarations for t, v in d.parameter_targets.items()}
        self._relative = {i for i, par in enumerate(parameters) if getattr(par, "relative", False)}

    def own(self, comp, kind: str) -> ca.SX:
        """The component's own block of ``x`` (kind ``states``), ``u`` (``controls``) or ``z``
        (``algebraics``)."""
        vec = {"states": self.x, "controls": self.u, "algebraics": self.z}[kind]
        return vec[self._slices[id(comp)][kind]]

    def parameter(self, target: str):
        """The value of `target` as the NLP parameter the problem bound to it (SI units; a
        ``relative`` parameter times the declared nominal value), or None."""
        i = self._param_index.get(target)
        if i is None:
            return None
        return self.p[i] * self._nominal[target] if i in self._relative else self.p[i]

    def param(self, target: str, nominal: float):
        """The NLP parameter of `target` if the problem declared one, else the nominal value."""
        value = self.parameter(target)
        return nominal if value is None else value

    def bound(self, targets):
        """``[(key, NLP parameter symbol)]`` for the targets of ``{target: key}`` that the problem
        made NLP parameters, in the mapping's order."""
        return [(key, self.parameter(t)) for t, key in targets.items() if t in self._param_index]
