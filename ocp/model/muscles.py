"""Hill-type muscles of De Groote et al. (2016), as OpenSim 4.6's ``DeGrooteFregly2016Muscle``.

:class:`MuscleParameters` holds the parameters of a set of muscles (one array per property);
:class:`MuscleSet` turns them into CasADi Functions vectorised over the muscles: activation
dynamics, the three tendon formulations (rigid, implicit and explicit elastic tendon, with
the normalized tendon force ``F~T`` as the state of the elastic ones) and a "simple" muscle
without force–length–velocity effects. Every input and output of these Functions is an
``(n_muscles, 1)`` column; SI units (m, m/s, N, s) unless the name starts with ``norm_``.

Model (see ``docs/muscles.md`` for the full equations and the OpenSim correspondence)::

    w       = l_opt sin(alpha_opt)                  constant fibre "thickness" (m)
    l_T     = l_s * f_T^-1(F~T)                     (rigid: l_T = l_s)
    l_MT_f  = l_MT - l_T                            fibre length along the tendon (m)
    l_M     = sqrt(l_MT_f^2 + w^2),  cos(alpha) = l_MT_f / l_M
    F_M     = F0 (a f_L(l_M / l_opt) f_V(v~_M) + f_PE(l_M / l_opt) + beta v~_M)
    v~_M    = v_M / (v_max l_opt)
    residual = F~T - F_M cos(alpha) / F0            (0 at fibre-tendon equilibrium)

The fibre velocity is ``v_M = (v_MT - v_T) cos(alpha)`` with ``v_T = 0`` (rigid) or
``v_T = l_s dF~T/dt / f_T'(l_T / l_s)`` (implicit); in explicit mode it comes from
``f_V^-1((F~T / cos(alpha) - f_PE) / (a f_L))`` and gives ``dF~T/dt = f_T'(l_T / l_s) v_T / l_s``.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np

from ..errors import InputError
from . import muscle_curves as curves

__all__ = ["OUTPUT_NAMES", "MuscleParameters", "MuscleSet", "TendonMode"]


class TendonMode(str, enum.Enum):
    """How the tendon is modelled.

    ``rigid``: inextensible tendon (OpenSim ``ignore_tendon_compliance = true``); no state.
    ``implicit``: elastic tendon; state ``F~T`` (normalized tendon force), control
    ``dF~T/dt``, and the fibre–tendon equilibrium residual as a path constraint
    (OpenSim ``tendon_compliance_dynamics_mode = 'implicit'``, formulation 3 of De Groote
    et al. 2016).
    ``explicit``: elastic tendon; state ``F~T`` whose derivative is computed from the
    inverse force–velocity curve (OpenSim ``'explicit'``, formulation 1).
    """

    RIGID = "rigid"
    IMPLICIT = "implicit"
    EXPLICIT = "explicit"

    def __str__(self) -> str:
        return self.value


# Outputs of rigid_force / implicit_outputs / explicit_outputs, in this order. Forces (N),
# lengths (m), velocities (m/s), angles (rad); norm_* are normalized as in OpenSim.
OUTPUT_NAMES = (
    "tendon_force",  # N (= actuation, along the path)
    "norm_tendon_force",  # tendon force / F0
    "norm_tendon_force_derivative",  # d(norm_tendon_force)/dt (1/s); 0 for a rigid tendon
    "tendon_length",  # m
    "norm_tendon_length",  # tendon length / tendon slack length
    "tendon_velocity",  # m/s
    "norm_tendon_velocity",  # tendon velocity / tendon slack length (1/s), as OpenSim
    "fiber_length",  # m
    "norm_fiber_length",  # fibre length / optimal fibre length
    "fiber_length_along_tendon",  # m
    "fiber_velocity",  # m/s (along the fibre)
    "norm_fiber_velocity",  # fibre velocity / (max_contraction_velocity * l_opt)
    "fiber_velocity_along_tendon",  # m/s
    "pennation_angle",  # rad
    "cos_pennation_angle",  # -
    "pennation_angular_velocity",  # rad/s
    "active_force_length_multiplier",  # -
    "passive_force_multiplier",  # -
    "force_velocity_multiplier",  # -
    "active_fiber_force",  # N, F0 a f_L f_V
    "passive_fiber_force",  # N, elastic + damping (OpenSim's getPassiveFiberForce)
    "passive_fiber_elastic_force",  # N, F0 f_PE
    "passive_fiber_damping_force",  # N, F0 beta v~_M
    "fiber_force",  # N, active + passive
    "fiber_force_along_tendon",  # N, fiber_force cos(alpha)
    "equilibrium_residual",  # norm_tendon_force - fiber_force_along_tendon / F0 (-)
)

_FLOAT_FIELDS = {
    # name: (default, or None if required; kind of range check, see _CHECK_TEXT)
    "max_isometric_force": (None, "pos"),
    "optimal_fiber_length": (None, "pos"),
    "tendon_slack_length": (None, "pos"),
    "pennation_angle_at_optimal": (0.0, "angle"),
    "max_contraction_velocity": (10.0, "pos"),
    "tendon_strain_at_one_norm_force": (0.049, "pos"),
    "passive_fiber_strain_at_one_norm_force": (0.6, "pos"),
    "active_force_width_scale": (1.0, "ge1"),
    "fiber_damping": (0.0, "nonneg"),
    "activation_time_constant": (0.015, "pos"),
    "deactivation_time_constant": (0.060, "pos"),
    "activation_dynamics_smoothing": (0.1, "pos"),
    "default_activation": (0.5, "pos"),
    "default_normalized_tendon_force": (0.5, "tendon_force"),
    "min_control": (0.0, "finite"),
    "max_control": (1.0, "finite"),
}
_CHECK_TEXT = {
    "pos": "must be > 0",
    "nonneg": "must be >= 0",
    "ge1": "must be >= 1",
    "angle": "must be in [0, pi/2) rad",
    "tendon_force": f"must be in [{curves.MIN_NORM_TENDON_FORCE:g}, {curves.MAX_NORM_TENDON_FORCE:g}]",
    "finite": "must be finite",
}


def _check(kind: str, x: float) -> bool:
    if not np.isfinite(x):
        return False
    if kind == "pos":
        return x > 0
    if kind == "nonneg":
        return x >= 0
    if kind == "ge1":
        return x >= 1
    if kind == "angle":
        return 0 <= x < np.pi / 2 - 1e-14
    if kind == "tendon_force":
        return curves.MIN_NORM_TENDON_FORCE <= x <= curves.MAX_NORM_TENDON_FORCE
    return True


@dataclass(frozen=True, eq=False)
class MuscleParameters:
    """Parameters of ``n`` muscles, one read-only array (shape ``(n,)``) per property.

    Names and defaults are those of OpenSim 4.6's ``DeGrooteFregly2016Muscle`` properties.
    Scalars broadcast to all muscles; lists/arrays must have one entry per muscle.

    Parameters
    ----------
    names : sequence of str
        Unique muscle names.
    max_isometric_force : array_like
        ``F0`` (N), > 0.
    optimal_fiber_length : array_like
        ``l_opt`` (m), > 0.
    tendon_slack_length : array_like
        ``l_s`` (m), > 0.
    pennation_angle_at_optimal : array_like
        ``alpha_opt`` (rad), in [0, pi/2). Default 0.
    max_contraction_velocity : array_like
        ``v_max`` in optimal fibre lengths per second (1/s), > 0. Default 10.
    tendon_strain_at_one_norm_force : array_like
        Tendon strain at ``F_T = F0`` (-), > 0. Default 0.049 (``kT = 36.57``).
    passive_fiber_strain_at_one_norm_force : array_like
        Fibre strain at unit passive force ``e0`` (-), > 0. Default 0.6.
    active_force_width_scale : array_like
        Widening factor of the active force–length curve (-), >= 1. Default 1.
    fiber_damping : array_like
        ``beta`` (-): damping force ``F0 beta v~_M`` in parallel with the fibre, >= 0.
        Default 0 (OpenSim's default; Moco examples often use 0.01).
    activation_time_constant, deactivation_time_constant : array_like
        ``tau_a``, ``tau_d`` (s), > 0. Defaults 0.015 and 0.060.
    activation_dynamics_smoothing : array_like
        ``b`` (-) of the ``tanh(b (e - a))`` activation/deactivation switch, > 0. Default
        0.1 as OpenSim 4.6 (the published model); OpenSim recommends 10 for time constants
        that behave as their names say (with 0.1 the switch is nearly linear).
    ignore_passive_fiber_force : array_like of bool
        If true the passive elastic fibre force is 0. Default False.
    default_activation : array_like
        Initial-guess activation (-), > 0. Default 0.5.
    default_normalized_tendon_force : array_like
        Initial-guess ``F~T`` (-), in [0, 5]. Default 0.5.
    min_control, max_control : array_like
        Bounds on the excitation (-). Defaults 0 and 1 (OpenSim Muscle).
    where : str
        Prefix of error messages (file and key of the input), e.g.
        ``"models/leg/model.yaml: muscles"``. Not compared.

    Raises
    ------
    InputError
        For an empty or duplicated name, a wrong array length, or a value out of range;
        ``where`` is ``"<where>.<muscle name>.<property>"``.
    """

    names: tuple[str, ...]
    max_isometric_force: np.ndarray
    optimal_fiber_length: np.ndarray
    tendon_slack_length: np.ndarray
    pennation_angle_at_optimal: np.ndarray = 0.0  # type: ignore[assignment]
    max_contraction_velocity: np.ndarray = 10.0  # type: ignore[assignment]
    tendon_strain_at_one_norm_force: np.ndarray = 0.049  # type: ignore[assignment]
    passive_fiber_strain_at_one_norm_force: np.ndarray = 0.6  # type: ignore[assignment]
    active_force_width_scale: np.ndarray = 1.0  # type: ignore[assignment]
    fiber_damping: np.ndarray = 0.0  # type: ignore[assignment]
    activation_time_constant: np.ndarray = 0.015  # type: ignore[assignment]
    deactivation_time_constant: np.ndarray = 0.060  # type: ignore[assignment]
    activation_dynamics_smoothing: np.ndarray = 0.1  # type: ignore[assignment]
    ignore_passive_fiber_force: np.ndarray = False  # type: ignore[assignment]
    default_activation: np.ndarray = 0.5  # type: ignore[assignment]
    default_normalized_tendon_force: np.ndarray = 0.5  # type: ignore[assignment]
    min_control: np.ndarray = 0.0  # type: ignore[assignment]
    max_control: np.ndarray = 1.0  # type: ignore[assignment]
    where: str = field(default="muscles", compare=False, repr=False)

    def __post_init__(self) -> None:
        where = self.where
        if isinstance(self.names, str):
            raise InputError(f"{where}.names", "expected a list of muscle names, got a string")
        names = tuple(self.names)
        for name in names:
            if not isinstance(name, str) or not name:
                raise InputError(f"{where}.names", f"muscle names must be non-empty strings, got {name!r}")
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise InputError(f"{where}.names", f"duplicated muscle name(s): {', '.join(duplicated)}")
        object.__setattr__(self, "names", names)
        n = len(names)
        for fname, (_, kind) in _FLOAT_FIELDS.items():
            values = self._as_array(fname, getattr(self, fname), n, float)
            for name, value in zip(names, values):
                if not _check(kind, float(value)):
                    raise InputError(f"{where}.{name}.{fname}", f"{_CHECK_TEXT[kind]}, got {value!r}")
            object.__setattr__(self, fname, values)
        flags = self._as_array("ignore_passive_fiber_force", self.ignore_passive_fiber_force, n, bool)
        object.__setattr__(self, "ignore_passive_fiber_force", flags)
        for name, lo, hi in zip(names, self.min_control, self.max_control):
            if lo > hi:
                raise InputError(f"{where}.{name}.min_control", f"min_control {lo} > max_control {hi}")

    def _as_array(self, fname: str, value: Any, n: int, dtype: type) -> np.ndarray:
        try:
            arr = np.array(value, dtype=dtype)
        except (TypeError, ValueError) as exc:
            raise InputError(f"{self.where}.{fname}", f"expected numbers, got {value!r}") from exc
        if arr.ndim == 0:
            arr = np.full(n, arr.item(), dtype=dtype)
        elif arr.shape != (n,):
            raise InputError(
                f"{self.where}.{fname}", f"expected {n} values (one per muscle), got shape {arr.shape}"
            )
        arr.setflags(write=False)
        return arr

    @classmethod
    def from_records(cls, records: Sequence[Mapping[str, Any]], where: str = "muscles") -> MuscleParameters:
        """From one mapping per muscle (``{"name": ..., "max_isometric_force": ..., ...}``).

        Missing optional properties take the defaults; an unknown key raises
        :class:`InputError`.
        """
        known = set(_FLOAT_FIELDS) | {"ignore_passive_fiber_force"}
        columns: dict[str, list[Any]] = {}
        names = []
        for i, record in enumerate(records):
            name = record.get("name")
            label = name if isinstance(name, str) and name else f"[{i}]"
            if not isinstance(name, str) or not name:
                raise InputError(f"{where}.{label}.name", "every muscle needs a non-empty 'name'")
            names.append(name)
            unknown = sorted(set(record) - known - {"name"})
            if unknown:
                raise InputError(
                    f"{where}.{label}.{unknown[0]}",
                    f"unknown muscle property; known: {', '.join(sorted(known))}",
                )
            for key in ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length"):
                if key not in record:
                    raise InputError(f"{where}.{label}.{key}", "required property is missing")
        for key in known:
            default = False if key == "ignore_passive_fiber_force" else _FLOAT_FIELDS[key][0]
            columns[key] = [r.get(key, default) for r in records]
        return cls(names=tuple(names), where=where, **columns)

    @property
    def n_muscles(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of muscle ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise InputError(
                f"{self.where}", f"no muscle named '{name}'; muscles: {', '.join(self.names)}"
            ) from None

    def subset(self, names: Sequence[str]) -> MuscleParameters:
        """The parameters of the named muscles, in the given order."""
        idx = [self.index(n) for n in names]
        values = {
            f.name: getattr(self, f.name)[idx]
            for f in dataclasses.fields(self)
            if f.name not in ("names", "where")
        }
        return MuscleParameters(names=tuple(names), where=self.where, **values)

    def replace(self, **changes: Any) -> MuscleParameters:
        """A copy with some properties changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def fiber_width(self) -> np.ndarray:
        """Constant fibre "thickness" ``w = l_opt sin(alpha_opt)`` (m)."""
        return self.optimal_fiber_length * np.sin(self.pennation_angle_at_optimal)

    @property
    def tendon_stiffness_parameter(self) -> np.ndarray:
        """``kT`` (-) of the tendon curve, from ``tendon_strain_at_one_norm_force``."""
        return curves.tendon_stiffness_parameter(self.tendon_strain_at_one_norm_force)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MuscleParameters):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name))
            if f.name != "names"
            else self.names == other.names
            for f in dataclasses.fields(self)
            if f.compare
        )

    __hash__ = None  # type: ignore[assignment]


def _col(x: np.ndarray) -> ca.DM:
    return ca.DM(np.asarray(x, dtype=float).reshape(-1, 1))


#: properties that may be symbolic (e.g. NLP parameters; MuscleSet's ``symbolic``), SI units
SYMBOLIC_PROPERTIES = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                       "pennation_angle_at_optimal", "max_contraction_velocity", "tendon_strain_at_one_norm_force",
                       "passive_fiber_strain_at_one_norm_force", "active_force_width_scale", "fiber_damping",
                       "activation_time_constant", "deactivation_time_constant")


class MuscleSet:
    """CasADi Functions of a set of muscles, built once (from SX) and cached.

    All Functions take and return ``(n_muscles, 1)`` columns (muscle ``i`` in row ``i``, in
    the order of ``params.names``) and can be called with numbers (DM out), SX or MX.

    Functions (input names in parentheses):

    * ``activation_rate(excitation, activation) -> activation_rate`` (1/s).
    * ``rigid_force(activation, muscle_tendon_length, muscle_tendon_velocity)`` ->
      :data:`OUTPUT_NAMES` (``tendon_force`` first).
    * ``implicit_residual(activation, muscle_tendon_length, muscle_tendon_velocity,
      norm_tendon_force, norm_tendon_force_derivative) -> equilibrium_residual`` (-).
    * ``implicit_outputs(same inputs)`` -> :data:`OUTPUT_NAMES`.
    * ``explicit_tendon_force_derivative(activation, muscle_tendon_length,
      muscle_tendon_velocity, norm_tendon_force) -> norm_tendon_force_derivative`` (1/s).
    * ``explicit_outputs(same inputs)`` -> :data:`OUTPUT_NAMES`.
    * ``tendon_force(norm_tendon_force) -> tendon_force`` (N), ``tendon_length(norm_tendon_force)
      -> tendon_length`` (m), ``norm_tendon_force_from_length(tendon_length) -> norm_tendon_force``.
    * ``simple_force(activation) -> tendon_force`` (N): ``a F0``, no force–length–velocity.

    Lengths ``muscle_tendon_length`` (m) and ``muscle_tendon_velocity`` (m/s, lengthening
    positive) are those of the muscle path.

    Parameters
    ----------
    params : MuscleParameters
        The muscles.
    """

    def __init__(self, params: MuscleParameters, symbolic: Mapping[str, ca.SX] | None = None):
        if not isinstance(params, MuscleParameters):
            raise TypeError(f"MuscleSet expects MuscleParameters, got {type(params).__name__}")
        unknown = sorted(set(symbolic or {}) - set(SYMBOLIC_PROPERTIES))
        if unknown:
            raise ValueError(f"properties {unknown} cannot be symbolic; those that can: {', '.join(SYMBOLIC_PROPERTIES)}")
        self.params = params
        #: properties given as SX columns (n_muscles × 1) instead of numbers, e.g. NLP parameters;
        #: the expression methods use them (the cached Functions need numeric properties)
        self.symbolic = dict(symbolic or {})

    def _prop(self, name: str):
        """A property as a column: its symbolic value if given, else the numbers."""
        if name in self.symbolic:
            return self.symbolic[name]
        if name == "fiber_width" and {"optimal_fiber_length", "pennation_angle_at_optimal"} & set(self.symbolic):
            return self._prop("optimal_fiber_length") * ca.sin(self._prop("pennation_angle_at_optimal"))
        return _col(getattr(self.params, name))

    @property
    def names(self) -> tuple[str, ...]:
        return self.params.names

    @property
    def n_muscles(self) -> int:
        return self.params.n_muscles

    def __len__(self) -> int:
        return self.params.n_muscles

    # ---------------------------------------------------------------- expressions
    def _sym(self, name: str) -> ca.SX:
        return ca.SX.sym(name, self.n_muscles)

    def activation_rate_expression(self, excitation: Any, activation: Any) -> Any:
        """``da/dt`` (1/s) of De Groote et al. (2016) as OpenSim computes it.

        ``f = 0.5 tanh(b (e - a))``, ``z = 0.5 + 1.5 a``,
        ``da/dt = [(f + 0.5) / (tau_a z) + (0.5 - f) z / tau_d] (e - a)``.
        """
        p = self.params
        tau_a, tau_d, b = (
            self._prop("activation_time_constant"),
            self._prop("deactivation_time_constant"),
            _col(p.activation_dynamics_smoothing),
        )
        z = 0.5 + 1.5 * activation
        f = 0.5 * ca.tanh(b * (excitation - activation))
        return ((f + 0.5) / (tau_a * z) + (0.5 - f) * z / tau_d) * (excitation - activation)

    def muscle_expressions(
        self,
        mode: TendonMode | str,
        activation: Any,
        muscle_tendon_length: Any,
        muscle_tendon_velocity: Any,
        norm_tendon_force: Any = None,
        norm_tendon_force_derivative: Any = None,
    ) -> dict[str, Any]:
        """All of :data:`OUTPUT_NAMES` as CasADi expressions of the given inputs.

        ``norm_tendon_force`` is needed for the implicit and explicit modes,
        ``norm_tendon_force_derivative`` for the implicit mode only.
        """
        mode = TendonMode(mode)
        p = self.params
        F0, l_opt, l_s = (
            self._prop("max_isometric_force"),
            self._prop("optimal_fiber_length"),
            self._prop("tendon_slack_length"),
        )
        w = self._prop("fiber_width")
        v_max = self._prop("max_contraction_velocity") * l_opt  # m/s
        e_T = self._prop("tendon_strain_at_one_norm_force")
        e0 = self._prop("passive_fiber_strain_at_one_norm_force")
        width = self._prop("active_force_width_scale")
        beta = self._prop("fiber_damping")
        passive_on = _col(~p.ignore_passive_fiber_force)
        a, l_MT, v_MT = activation, muscle_tendon_length, muscle_tendon_velocity
        zero = 0 * l_MT

        # Tendon length.
        if mode is TendonMode.RIGID:
            norm_l_T = 1.0 + zero
        else:
            if norm_tendon_force is None:
                raise ValueError(f"{mode.value} tendon: norm_tendon_force is required")
            norm_l_T = curves.tendon_force_length_inverse(norm_tendon_force, e_T)
        l_T = l_s * norm_l_T

        # Fibre length and pennation: constant thickness w (MuscleFixedWidthPennationModel).
        l_Mf = l_MT - l_T
        l_M = ca.sqrt(l_Mf**2 + w**2)
        cos_alpha = l_Mf / l_M
        alpha = ca.atan2(w, l_Mf)  # = asin(w / l_M) for l_Mf > 0 (OpenSim), finite derivatives at 90 deg
        norm_l_M = l_M / l_opt
        f_L = curves.active_force_length(norm_l_M, width)
        f_PE = passive_on * curves.passive_force_length(norm_l_M, e0)
        tendon_slope = curves.tendon_force_length_derivative(norm_l_T, e_T)  # d F~T / d l~T

        # Velocities.
        if mode is TendonMode.EXPLICIT:
            # OpenSim: f_V from equilibrium without the damping force, then f_V^-1.
            f_V = (norm_tendon_force / cos_alpha - f_PE) / (a * f_L)
            norm_v_M = curves.force_velocity_inverse(f_V)
            v_M = norm_v_M * v_max
            v_Mf = v_M / cos_alpha
            v_T = v_MT - v_Mf
            norm_v_T = v_T / l_s
            dF_T = norm_v_T * tendon_slope
        else:
            if mode is TendonMode.RIGID:
                norm_v_T = zero
                dF_T = zero
            else:
                if norm_tendon_force_derivative is None:
                    raise ValueError("implicit tendon: norm_tendon_force_derivative is required")
                dF_T = norm_tendon_force_derivative + zero
                norm_v_T = dF_T / tendon_slope  # calcTendonForceLengthInverseCurveDerivative
            v_T = l_s * norm_v_T
            v_Mf = v_MT - v_T
            v_M = v_Mf * cos_alpha
            norm_v_M = v_M / v_max
            f_V = curves.force_velocity(norm_v_M)
        alpha_dot = -v_M / l_M * (w / l_Mf)

        # Forces.
        F_active = F0 * a * f_L * f_V
        F_elastic = F0 * f_PE
        F_damping = F0 * beta * norm_v_M
        F_M = F_active + F_elastic + F_damping
        F_Mt = F_M * cos_alpha
        if mode is TendonMode.RIGID:
            norm_F_T = F_Mt / F0
        else:
            norm_F_T = norm_tendon_force + zero
        F_T = F0 * norm_F_T
        residual = norm_F_T - F_Mt / F0
        if mode is TendonMode.RIGID:
            residual = zero

        values = {
            "tendon_force": F_T,
            "norm_tendon_force": norm_F_T,
            "norm_tendon_force_derivative": dF_T,
            "tendon_length": l_T,
            "norm_tendon_length": norm_l_T,
            "tendon_velocity": v_T,
            "norm_tendon_velocity": norm_v_T,
            "fiber_length": l_M,
            "norm_fiber_length": norm_l_M,
            "fiber_length_along_tendon": l_Mf,
            "fiber_velocity": v_M,
            "norm_fiber_velocity": norm_v_M,
            "fiber_velocity_along_tendon": v_Mf,
            "pennation_angle": alpha,
            "cos_pennation_angle": cos_alpha,
            "pennation_angular_velocity": alpha_dot,
            "active_force_length_multiplier": f_L,
            "passive_force_multiplier": f_PE,
            "force_velocity_multiplier": f_V,
            "active_fiber_force": F_active,
            "passive_fiber_force": F_elastic + F_damping,
            "passive_fiber_elastic_force": F_elastic,
            "passive_fiber_damping_force": F_damping,
            "fiber_force": F_M,
            "fiber_force_along_tendon": F_Mt,
            "equilibrium_residual": residual,
        }
        assert tuple(values) == OUTPUT_NAMES
        return values

    # ---------------------------------------------------------------- Functions
    _MT_INPUTS = ("activation", "muscle_tendon_length", "muscle_tendon_velocity")

    def _function(
        self, name: str, mode: TendonMode, inputs: Sequence[str], outputs: Sequence[str]
    ) -> ca.Function:
        syms = {k: self._sym(k) for k in inputs}
        values = self.muscle_expressions(
            mode,
            syms["activation"],
            syms["muscle_tendon_length"],
            syms["muscle_tendon_velocity"],
            syms.get("norm_tendon_force"),
            syms.get("norm_tendon_force_derivative"),
        )
        # Outputs repeat some input names (norm_tendon_force, ...): calls by name keep inputs
        # and outputs apart, so the duplicates are harmless.
        return ca.Function(
            name,
            [syms[k] for k in inputs],
            [values[k] for k in outputs],
            list(inputs),
            list(outputs),
            {"allow_duplicate_io_names": True},
        )

    @cached_property
    def activation_rate(self) -> ca.Function:
        """``(excitation, activation) -> activation_rate`` (1/s)."""
        e, a = self._sym("excitation"), self._sym("activation")
        return ca.Function(
            "activation_rate",
            [e, a],
            [self.activation_rate_expression(e, a)],
            ["excitation", "activation"],
            ["activation_rate"],
        )

    @cached_property
    def rigid_force(self) -> ca.Function:
        """``(activation, muscle_tendon_length, muscle_tendon_velocity) ->`` :data:`OUTPUT_NAMES`, rigid tendon."""
        return self._function("muscle_rigid_force", TendonMode.RIGID, self._MT_INPUTS, OUTPUT_NAMES)

    @cached_property
    def implicit_residual(self) -> ca.Function:
        """``(activation, l_MT, v_MT, norm_tendon_force, norm_tendon_force_derivative) -> equilibrium_residual``.

        ``F~T - F_M cos(alpha) / F0`` (-): OpenSim's ``calcEquilibriumResidual`` divided by F0.
        """
        inputs = self._MT_INPUTS + ("norm_tendon_force", "norm_tendon_force_derivative")
        return self._function(
            "muscle_implicit_residual", TendonMode.IMPLICIT, inputs, ("equilibrium_residual",)
        )

    @cached_property
    def implicit_outputs(self) -> ca.Function:
        """Same inputs as :attr:`implicit_residual` -> :data:`OUTPUT_NAMES`."""
        inputs = self._MT_INPUTS + ("norm_tendon_force", "norm_tendon_force_derivative")
        return self._function("muscle_implicit_outputs", TendonMode.IMPLICIT, inputs, OUTPUT_NAMES)

    @cached_property
    def explicit_tendon_force_derivative(self) -> ca.Function:
        """``(activation, l_MT, v_MT, norm_tendon_force) -> norm_tendon_force_derivative`` (1/s)."""
        inputs = self._MT_INPUTS + ("norm_tendon_force",)
        return self._function(
            "muscle_explicit_tendon_force_derivative",
            TendonMode.EXPLICIT,
            inputs,
            ("norm_tendon_force_derivative",),
        )

    @cached_property
    def explicit_outputs(self) -> ca.Function:
        """Same inputs as :attr:`explicit_tendon_force_derivative` -> :data:`OUTPUT_NAMES`."""
        inputs = self._MT_INPUTS + ("norm_tendon_force",)
        return self._function("muscle_explicit_outputs", TendonMode.EXPLICIT, inputs, OUTPUT_NAMES)

    def outputs(self, mode: TendonMode | str) -> ca.Function:
        """The Function returning :data:`OUTPUT_NAMES` for a tendon mode."""
        mode = TendonMode(mode)
        return {
            TendonMode.RIGID: self.rigid_force,
            TendonMode.IMPLICIT: self.implicit_outputs,
            TendonMode.EXPLICIT: self.explicit_outputs,
        }[mode]

    @cached_property
    def tendon_force(self) -> ca.Function:
        """``norm_tendon_force -> tendon_force`` (N) = ``F0 F~T``."""
        x = self._sym("norm_tendon_force")
        return ca.Function(
            "tendon_force",
            [x],
            [_col(self.params.max_isometric_force) * x],
            ["norm_tendon_force"],
            ["tendon_force"],
        )

    @cached_property
    def tendon_length(self) -> ca.Function:
        """``norm_tendon_force -> tendon_length`` (m) = ``l_s f_T^-1(F~T)``."""
        x = self._sym("norm_tendon_force")
        p = self.params
        out = _col(p.tendon_slack_length) * curves.tendon_force_length_inverse(
            x, _col(p.tendon_strain_at_one_norm_force)
        )
        return ca.Function("tendon_length", [x], [out], ["norm_tendon_force"], ["tendon_length"])

    @cached_property
    def norm_tendon_force_from_length(self) -> ca.Function:
        """``tendon_length`` (m) ``-> norm_tendon_force`` = ``f_T(l_T / l_s)``."""
        x = self._sym("tendon_length")
        p = self.params
        out = curves.tendon_force_length(
            x / _col(p.tendon_slack_length), _col(p.tendon_strain_at_one_norm_force)
        )
        return ca.Function(
            "norm_tendon_force_from_length", [x], [out], ["tendon_length"], ["norm_tendon_force"]
        )

    @cached_property
    def simple_force(self) -> ca.Function:
        """``activation -> tendon_force`` (N) = ``a F0``: no force–length–velocity, no tendon."""
        a = self._sym("activation")
        return ca.Function(
            "muscle_simple_force",
            [a],
            [_col(self.params.max_isometric_force) * a],
            ["activation"],
            ["tendon_force"],
        )

    # ---------------------------------------------------------------- numerics
    def equilibrium_norm_tendon_force(
        self,
        activation: Any,
        muscle_tendon_length: Any,
        muscle_tendon_velocity: Any,
        norm_tendon_force_derivative: Any = 0.0,
        lower: float = curves.MIN_NORM_TENDON_FORCE,
        upper: float = curves.MAX_NORM_TENDON_FORCE,
        tolerance: float = 1e-13,
    ) -> np.ndarray:
        """Numeric ``F~T`` (-) where :attr:`implicit_residual` is 0, per muscle.

        Bisection on ``[lower, upper]`` (as OpenSim's ``computeInitialFiberEquilibrium``,
        which uses ``[0, 5]``, ``dF~T/dt = 0`` and a tolerance of 1e-10), then Newton steps.
        Useful for initial guesses. Raises ``ValueError`` if the residual has the same sign
        at both bounds for some muscle.

        Parameters
        ----------
        activation, muscle_tendon_length, muscle_tendon_velocity, norm_tendon_force_derivative
            Numbers or arrays broadcastable to ``(n_muscles,)``.
        """
        n = self.n_muscles
        args = [
            np.broadcast_to(np.asarray(x, dtype=float), (n,)).reshape(n, 1)
            for x in (activation, muscle_tendon_length, muscle_tendon_velocity, norm_tendon_force_derivative)
        ]
        a, l, v, d = args

        def res(x: np.ndarray) -> np.ndarray:
            return np.asarray(self.implicit_residual(a, l, v, x.reshape(n, 1), d)).ravel()

        lo, hi = np.full(n, float(lower)), np.full(n, float(upper))
        r_lo, r_hi = res(lo), res(hi)
        bad = ~(r_lo * r_hi <= 0)
        if np.any(bad):
            names = [self.names[i] for i in np.flatnonzero(bad)]
            raise ValueError(
                f"no fibre-tendon equilibrium in [{lower}, {upper}] for muscle(s) {', '.join(names)}"
            )
        for _ in range(200):
            if np.all(hi - lo <= tolerance):
                break
            mid = 0.5 * (lo + hi)
            r_mid = res(mid)
            left = r_mid * r_lo < 0
            hi = np.where(left, mid, hi)
            lo, r_lo = np.where(left, lo, mid), np.where(left, r_lo, r_mid)
        x = 0.5 * (lo + hi)
        jac = self._residual_slope
        for _ in range(3):  # polish to machine precision
            r = res(x)
            slope = np.asarray(jac(a, l, v, x.reshape(n, 1), d)).ravel()
            step = np.where(np.abs(slope) > 0, r / np.where(slope == 0, 1.0, slope), 0.0)
            x_new = x - step
            x = np.where((x_new >= lo - 1e-9) & (x_new <= hi + 1e-9), x_new, x)
        return x

    @cached_property
    def _residual_slope(self) -> ca.Function:
        f = self.implicit_residual
        syms = [self._sym(n) for n in f.name_in()]
        r = f(*syms)
        slope = ca.diag(ca.jacobian(r, syms[3]))
        return ca.Function("residual_slope", syms, [slope])
