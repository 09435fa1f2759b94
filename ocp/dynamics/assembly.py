"""Dynamics assembled from components: what the transcription may ask of a model.

:class:`Dynamics` concatenates its components' variables (states, controls, algebraic
variables, in component order), resolves the problem's NLP parameters against the targets the
components declare, and exposes CasADi Functions of one grid point's ``(x, z, u, p)``:

- ``dynamics(x, z, u, p) -> xdot`` (the state derivative),
- ``residual(x, z, u, p) -> r`` (algebraic equations ``r = 0``; empty when none),
- ``output(name)(x, z, u, p)`` for any named output a component registers, or a variable,
- ``path_constraints`` / ``initial_constraints`` the components need.

:class:`MusculoskeletalDynamics` is the assembly a problem file describes: the skeleton,
coordinate actuators, passive elements, ground contact (when the model has contact spheres),
loop closures, muscles, the problem's extra components (``dynamics.components``, by
registered type) and joint reactions as outputs. Nothing here knows the transcription.
"""
from __future__ import annotations

import fnmatch
import functools
import re

import casadi as ca
import numpy as np

from ..errors import InputError, suggest
from .actuators import CoordinateActuators, PassiveElements
from .component import INF, Component, PointConstraint, System
from .contact import GroundContact
from .joint_reactions import JointReactions
from .loops import LoopClosures
from .muscles import Muscles
from .prescribed import Clock, ExternalLoadsComponent, PrescribedSkeleton
from .skeleton import SkeletonComponent

#: component types a problem may add under ``dynamics.components`` (type name → class with a
#: ``from_spec(name, params, skeleton, where)`` constructor); see :func:`register_component`
COMPONENT_TYPES: dict[str, type] = {}


def register_component(type_name: str):
    """Class decorator: make a component type available to problem files as
    ``dynamics.components.<name>: {type: <type_name>, ...}``."""
    def deco(cls):
        COMPONENT_TYPES[type_name] = cls
        return cls
    return deco


class Dynamics:
    """A model's dynamics from components (module docstring); the first component is the
    :class:`~ocp.dynamics.skeleton.SkeletonComponent`.

    Parameters
    ----------
    components : list of Component
    parameters : sequence of ParameterSpec
        The problem's NLP parameters and design variables; each ``target`` must be one the
        components declare.
    """

    def __init__(self, components: list[Component], parameters=()):
        if not components or not isinstance(components[0], SkeletonComponent):
            raise ValueError("the first component of a model's dynamics is its SkeletonComponent")
        self.components = list(components)
        self.skeleton = components[0].skeleton
        self.declarations = [c.declare() for c in self.components]
        self._variables = {v.name: v for d in self.declarations for v in (*d.states, *d.controls, *d.algebraics)}
        self.state_names = [v.name for d in self.declarations for v in d.states]
        self.control_names = [v.name for d in self.declarations for v in d.controls]
        self.algebraic_names = [v.name for d in self.declarations for v in d.algebraics]
        targets = self.parameter_targets()
        self.parameters = list(parameters)
        #: concrete target -> index of its parameter (a pattern binds one parameter to every match)
        self.bindings: dict[str, int] = {}
        for i, par in enumerate(self.parameters):
            target = canonical_target(par.target)
            if target.startswith("goals."):  # a goal's number: bound by the goal (ocp/problem/goals.py)
                continue
            matches = [t for t in targets if any(fnmatch.fnmatchcase(t, alt) for alt in alternatives(target))] \
                if set("*{") & set(target) else [t for t in targets if t == target]
            if not matches:
                raise InputError(f"{par.where}.target", f"unknown parameter target '{par.target}'" +
                                 suggest(target, targets, "targets"))
            self.bindings.update(dict.fromkeys(matches, i))
        self.parameter_names = [f"/parameter/{par.name}" for par in self.parameters]

    def parameter_targets(self) -> list[str]:
        """Quantities that may be NLP parameters or design variables (SI units), as the
        components declare them: e.g. actuator optimal forces, passive coefficients, body masses."""
        return [t for d in self.declarations for t in d.parameter_targets]

    def component(self, name: str):
        """The component called `name` (e.g. ``muscles``), or None."""
        return next((c for c in self.components if c.name == name), None)

    # ------------------------------------------------------------------ variables
    def default_bounds(self, name: str) -> tuple[float, float]:
        """The declaring component's default bounds of a variable (unbounded if not declared)."""
        v = self._variables.get(name)
        return v.bounds if v is not None else (-INF, INF)

    def default_guess(self, name: str) -> float | None:
        """The declaring component's default guess of a variable, None for the bounds' midpoint."""
        v = self._variables.get(name)
        return v.guess if v is not None else None

    # ------------------------------------------------------------------ symbols
    @functools.cached_property
    def _assembled(self):
        """The grid point's System, every component's Equations and the named outputs."""
        s = System(self.skeleton, self.components, self.declarations, self.parameters, self.bindings)
        for c in self.components:
            c.forces(s)
        s.a = self.components[0].accelerations(s)
        equations = [c.equations(s) for c in self.components]
        outputs = {}
        for c in self.components:
            for name, thunk in c.outputs(s).items():
                if name in outputs:
                    raise ValueError(f"output '{name}' registered twice (component '{c.name}')")
                outputs[name] = thunk
        return s, equations, outputs

    def _point_function(self, name: str, expr) -> ca.Function:
        s = self._assembled[0]
        return ca.Function(name, [s.x, s.z, s.u, s.p], [expr], ["x", "z", "u", "p"], [name])

    @functools.cached_property
    def dynamics(self) -> ca.Function:
        """(x, z, u, p) → xdot, in state order (e.g. [qdot; qddot; activation rates; tendon force rates])."""
        return self._point_function("dynamics", ca.vertcat(*[d for eq in self._assembled[1] for d in eq.xdot]))

    @functools.cached_property
    def residual(self) -> ca.Function:
        """(x, z, u, p) → algebraic residuals (e.g. inverse dynamics − applied forces, N m or N), or empty."""
        parts = [r for eq in self._assembled[1] for _, r in eq.residuals]
        return self._point_function("residual", ca.vertcat(*parts) if parts else ca.SX(0, 1))

    @functools.cached_property
    def residual_names(self) -> list[str]:
        """What each row of :attr:`residual` is (e.g. "equation of motion of 'knee_r'")."""
        return [n for eq in self._assembled[1] for names, _ in eq.residuals for n in names]

    def _constraints(self, kind: str) -> list[PointConstraint]:
        return [PointConstraint(label, self._point_function(fname, expr), lo, hi)
                for eq in self._assembled[1] for label, fname, expr, lo, hi in getattr(eq, kind)]

    @functools.cached_property
    def path_constraints(self) -> list[PointConstraint]:
        """Constraints the components need at every grid point (e.g. loop closures, m/s²)."""
        return self._constraints("path")

    @functools.cached_property
    def initial_constraints(self) -> list[PointConstraint]:
        """Constraints at the initial point (e.g. loop closures at the position and velocity level)."""
        return self._constraints("initial")

    # ------------------------------------------------------------------ outputs
    @functools.lru_cache(maxsize=None)
    def output(self, name: str) -> ca.Function:
        """A named output of one grid point, ``name`` or ``name[i]`` for one component: any name
        of :meth:`output_names` (SI units; the components' docstrings say what each is)."""
        base, index = name, None
        m = re.fullmatch(r"(.+)\[(\d+)\]", name)
        if m:
            base, index = m.group(1), int(m.group(2))
        expr = self._output_expr(base)
        if index is not None:
            if index >= expr.shape[0]:
                raise KeyError(f"output '{base}' has {expr.shape[0]} components; index {index} is out of range")
            expr = expr[index]
        return self._point_function(re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_") or "output", expr)

    @functools.cached_property
    def output_table(self) -> tuple[tuple[str, ...], ca.Function]:
        """Every component output at one grid point, as column names (``name``, or ``name[i]``
        per component of a vector output) and one Function (x, z, u, p) → the stacked values
        (SI units), for ``outputs.sto``. The variables themselves are not repeated, nor are
        outputs the model cannot give (they raise NotImplementedError, KeyError or an input error
        when asked for)."""
        outputs = self._assembled[2]
        names, exprs = [], []
        for name in outputs:
            try:
                expr = ca.vec(outputs[name]())
            except (NotImplementedError, KeyError, ValueError):  # an output this model cannot give (e.g. joint
                continue                                         # reactions over wraps or with body-mass parameters)
            n = expr.shape[0]
            names += [name] if n == 1 else [f"{name}[{i}]" for i in range(n)]
            exprs.append(expr)
        empty = self._assembled[0].x[:0]
        return tuple(names), self._point_function("output_table", ca.vertcat(*exprs) if exprs else empty)

    def output_names(self) -> list[str]:
        return [*self._assembled[2], *self.state_names, *self.control_names, *self.algebraic_names,
                *self.parameter_names]

    def _output_expr(self, base: str):
        s, _, outputs = self._assembled
        for names, vec in ((self.state_names, s.x), (self.control_names, s.u), (self.algebraic_names, s.z),
                           (self.parameter_names, s.p)):
            if base in names:
                return vec[names.index(base)]
        if base in outputs:
            return outputs[base]()
        raise KeyError(f"unknown output '{base}'" + suggest(base, self.output_names()))


class MusculoskeletalDynamics(Dynamics):
    """A skeleton driven by coordinate actuators and/or muscles, with contact, passive elements,
    loop closures, extra components and NLP parameters, as a problem's ``dynamics:`` and
    ``parameters:`` keys describe it (module docstring).

    Parameters
    ----------
    skeleton : Skeleton
    options : DynamicsOptions
    where : str
        File/key prefix for error messages.
    fit_ranges : dict, optional
        Coordinate ranges over which polynomial muscle paths are fitted.
    """

    def __init__(self, skeleton, options=None, where: str = "", fit_ranges: dict | None = None):
        from ..problem.spec import DynamicsOptions

        options = options or DynamicsOptions()
        self.mode = options.mode
        self.skeleton_component = (_prescribed_skeleton(skeleton, options) if options.motion is not None
                                   else SkeletonComponent(skeleton, options.mode))
        self._actuators = CoordinateActuators(skeleton, options.actuators, where)
        self._passive = PassiveElements(skeleton, options.passive, where)
        components: list = [self.skeleton_component, self._actuators, self._passive]
        if options.motion is not None or options.external_loads:
            components.append(Clock(options.time_span[0], options.time_span))
        if options.external_loads:
            components.append(_external_loads(skeleton, options))
        self.has_contact = options.contact and bool(skeleton.spec.contact_spheres)
        if self.has_contact:
            components.append(GroundContact(skeleton))
        self.loops = list(options.loops)
        if self.loops:
            components.append(LoopClosures(skeleton, self.loops))
        muscles = Muscles(skeleton, options.muscles, where, fit_ranges) if options.muscles is not None else None
        if muscles is not None:
            components.append(muscles)
        for spec in getattr(options, "components", ()):
            components.append(_extra_component(spec, skeleton))
        components.append(JointReactions(skeleton, muscles, self.skeleton_component))
        super().__init__(components, options.parameters)
        self.muscles = muscles.muscles if muscles is not None else None
        self.paths = muscles.paths if muscles is not None else None
        self.tendon = muscles.tendon if muscles is not None else "rigid"
        self.mass_parameters = [(i, t.split("/")[1]) for t, i in self.bindings.items() if t.startswith("body/")]
        self.skeleton_component.mass_parameters = self.mass_parameters
        if self.mass_parameters and self.mode != "implicit":
            first = self.parameters[self.mass_parameters[0][0]]
            raise InputError(f"{first.where}.target", "body mass parameters need implicit dynamics "
                                                      "(dynamics.mode: implicit)")

    @property
    def actuators(self) -> list[tuple]:
        """(coordinate, ActuatorSpec) of each coordinate actuator, in control order."""
        return self._actuators.actuators

    @property
    def passive(self) -> list:
        return self._passive.passive


#: the model-file sections of the path form of parameter targets and their slash prefixes
_TARGET_SECTIONS = {"muscles": "muscle", "bodies": "body", "contact.spheres": "contact"}


def alternatives(pattern: str) -> list[str]:
    """A target pattern's brace alternatives expanded: ``muscle/{soleus,gastroc}_*/x`` is
    ``muscle/soleus_*/x`` and ``muscle/gastroc_*/x`` (one parameter for all their matches)."""
    m = re.search(r"\{([^{}]*)\}", pattern)
    if m is None:
        return [pattern]
    return [alt for choice in m.group(1).split(",")
            for alt in alternatives(pattern[:m.start()] + choice + pattern[m.end():])]


def canonical_target(target: str) -> str:
    """A parameter target in the components' slash form: the path form ``model.<section>.<name>.
    <key>[.<key>…]`` names the model file's keys (``model.muscles.<m>.<property>``,
    ``model.muscles.<m>.path.<point>.<x|y|z>``, ``model.bodies.<b>.mass``,
    ``model.contact.spheres.<s>.radius``, ``model.contact.spheres.<s>.location.<x|y|z>``) and is
    ``muscle/<m>/…``, ``body/<b>/…`` or ``contact/<s>/…``; other targets are unchanged."""
    m = re.fullmatch(r"model\.(muscles|bodies|contact\.spheres)\.([^.]+)\.(\w+(?:\.[^.]+)*)", target)
    if m:
        return f"{_TARGET_SECTIONS[m.group(1)]}/{m.group(2)}/{m.group(3).replace('.', '/')}"
    return target


def _prescribed_skeleton(skeleton, options):
    """The PrescribedSkeleton of ``dynamics.motion``, its table covering the problem's time span."""
    from ..model.kinematics import read_kinematics

    m = options.motion
    kin = read_kinematics(m.coordinates, skeleton, lowpass_hz=m.lowpass_hz, where=m.where)
    t0, tf = options.time_span
    if t0 < kin.time[0] - 1e-9 or tf > kin.time[-1] + 1e-9:
        raise InputError(m.where, f"the motion covers [{kin.time[0]:g}, {kin.time[-1]:g}] s, not the problem's "
                                  f"time [{t0:g}, {tf:g}] s")
    return PrescribedSkeleton(skeleton, kin)


def _external_loads(skeleton, options):
    from ..model.external_loads import read_external_loads

    loads = read_external_loads(options.external_loads, skeleton, where=options.external_loads_where)
    loads.check_times(np.array(options.time_span), options.external_loads_where)
    return ExternalLoadsComponent(skeleton, loads)


def _extra_component(spec, skeleton):
    """A ``dynamics.components`` entry: its keys checked against the registered type's declared
    ``keys`` (:class:`ocp.problem.keys.Key`), then built by the type's
    ``from_spec(name, params, skeleton, where)``."""
    from ..problem.keys import read_keys
    from ..yamlio import Reader

    cls = COMPONENT_TYPES.get(spec.type)
    if cls is None:
        raise InputError(f"{spec.where}.type", f"unknown component type '{spec.type}'" +
                         suggest(spec.type, COMPONENT_TYPES, "registered types"))
    params = read_keys(Reader(spec.file), {"type": spec.type, **spec.params}, spec.key, getattr(cls, "keys", {}))
    return cls.from_spec(spec.name, params, skeleton, spec.where)


__all__ = ["COMPONENT_TYPES", "Dynamics", "MusculoskeletalDynamics", "register_component"]
