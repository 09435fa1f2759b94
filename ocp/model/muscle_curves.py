"""Normalized curves of the De Groote et al. (2016) Hill-type muscle, as OpenSim 4.6 has them.

Every function is *polymorphic*: given floats or numpy arrays it returns floats / numpy
arrays (computed with numpy), given any CasADi ``SX``/``MX``/``DM`` argument (the variable
or a parameter) it returns a CasADi expression of that type. Arguments broadcast
elementwise, so a vector of normalized lengths can be paired with a vector of per-muscle
parameters.

The constants and formulas are those of ``OpenSim::DeGrooteFregly2016Muscle``
(``OpenSim/Actuators/DeGrooteFregly2016Muscle.h``, OpenSim 4.6), which modifies the
published model (De Groote, Kinney, Rao & Fregly 2016, Ann Biomed Eng 44:2922, supplement):

* active force–length: the coefficients of https://simtk.org/projects/optcntrlmuscle, with
  ``b11`` changed so that ``f_L(1) = 1``; the denominator of the Gaussian-like term is
  squared (a typo in the supplement); ``active_force_width_scale`` widens the curve about 1;
* passive force–length: shifted so that it is 0 at ``l = 0.2`` (the minimum normalized
  fibre length) instead of at ``l = 1``, and 1 at ``l = 1 + e0``;
* force–velocity: ``d1`` and ``d4`` re-solved so that the curve passes exactly through
  (-1, 0) and (0, 1); the inverse has the ``- d3`` that the supplement omits;
* tendon: ``c2 = 1`` and ``c3 = 0.2`` (0.995 and 0.25 in the paper) so that the force is 0
  at slack length, and the stiffness ``kT`` is given through the tendon strain at one
  normalized force (default 0.049, i.e. ``kT = log(6) / 0.049 = 36.57``; the paper has
  ``kT = 35``, whose curve reaches one normalized force at a strain of 0.0474).

Units: lengths are normalized by the optimal fibre length (fibre) or the tendon slack length
(tendon); fibre velocity by the maximum contraction velocity ``v_max * l_opt`` (so -1 is
maximal shortening); forces by the maximum isometric force. See ``docs/muscles.md``.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

__all__ = [
    "ACTIVE_FORCE_LENGTH_COEFFICIENTS",
    "FORCE_VELOCITY_D1",
    "FORCE_VELOCITY_D2",
    "FORCE_VELOCITY_D3",
    "FORCE_VELOCITY_D4",
    "MAX_NORM_FIBER_LENGTH",
    "MAX_NORM_TENDON_FORCE",
    "MIN_NORM_FIBER_LENGTH",
    "MIN_NORM_TENDON_FORCE",
    "PASSIVE_EXPONENTIAL_SHAPE",
    "TENDON_C1",
    "TENDON_C2",
    "TENDON_C3",
    "active_force_length",
    "active_force_length_derivative",
    "force_velocity",
    "force_velocity_derivative",
    "force_velocity_inverse",
    "passive_force_length",
    "passive_force_length_derivative",
    "passive_force_length_inverse",
    "tendon_force_length",
    "tendon_force_length_derivative",
    "tendon_force_length_inverse",
    "tendon_stiffness_parameter",
]

# Active force-length curve: rows (b1, b2, b3, b4) of the three Gaussian-like terms
# b1 exp(-0.5 (x - b2)^2 / (b3 + b4 x)^2). OpenSim's b11..b43.
ACTIVE_FORCE_LENGTH_COEFFICIENTS = (
    (0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465),
    (0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188),
    (0.1, 1.0, 0.353553390593274, 0.0),  # b33 = 0.5 sqrt(0.5)
)
PASSIVE_EXPONENTIAL_SHAPE = 4.0  # kPE (-)
TENDON_C1 = 0.200
TENDON_C2 = 1.0  # 0.995 in De Groote et al. 2016
TENDON_C3 = 0.200  # 0.250 in De Groote et al. 2016
FORCE_VELOCITY_D1 = -0.3211346127989808
FORCE_VELOCITY_D2 = -8.149
FORCE_VELOCITY_D3 = -0.374
FORCE_VELOCITY_D4 = 0.8825327733249912
MIN_NORM_FIBER_LENGTH = 0.2  # OpenSim's getMinNormalizedFiberLength() (-)
MAX_NORM_FIBER_LENGTH = 1.8  # OpenSim's getMaxNormalizedFiberLength() (-)
MIN_NORM_TENDON_FORCE = 0.0  # OpenSim's bounds on the normalized_tendon_force state (-)
MAX_NORM_TENDON_FORCE = 5.0

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def _ops(*args: Any):
    """casadi if any argument is a CasADi object, else numpy."""
    return ca if any(isinstance(a, _CASADI_TYPES) for a in args) else np


def _num(x: Any) -> Any:
    """numpy arrays for numeric input (lists, tuples), CasADi objects untouched."""
    if isinstance(x, (*_CASADI_TYPES, float, int)):
        return x
    return np.asarray(x, dtype=float)


def _out(x: Any) -> Any:
    """0-d numpy results as Python floats."""
    if isinstance(x, np.ndarray) and x.ndim == 0:
        return float(x)
    if isinstance(x, np.generic):
        return float(x)
    return x


def _width_argument(norm_fiber_length: Any, width_scale: Any) -> Any:
    # Shift the peak to 0, scale, shift back: the peak stays at 1 (OpenSim).
    return (norm_fiber_length - 1.0) / width_scale + 1.0


def active_force_length(norm_fiber_length: Any, width_scale: Any = 1.0) -> Any:
    """Active force–length multiplier ``f_L`` (-), a sum of three Gaussian-like terms.

    ``f_L(l) = sum_i b1i exp(-0.5 (x - b2i)^2 / (b3i + b4i x)^2)`` with
    ``x = (l - 1) / width_scale + 1``. ``f_L(1) = 1``.

    Parameters
    ----------
    norm_fiber_length : float, array or casadi
        Fibre length over optimal fibre length ``l = l_M / l_opt`` (-).
    width_scale : float, array or casadi
        OpenSim's ``active_force_width_scale`` (>= 1, -); 2 makes the curve twice as wide.

    Returns
    -------
    float, array or casadi
        ``calcActiveForceLengthMultiplier`` of OpenSim.
    """
    ops = _ops(norm_fiber_length, width_scale)
    x = _width_argument(_num(norm_fiber_length), _num(width_scale))
    total = 0.0
    for b1, b2, b3, b4 in ACTIVE_FORCE_LENGTH_COEFFICIENTS:
        total = total + b1 * ops.exp(-0.5 * (x - b2) ** 2 / (b3 + b4 * x) ** 2)
    return _out(total)


def active_force_length_derivative(norm_fiber_length: Any, width_scale: Any = 1.0) -> Any:
    """``d f_L / d l`` (-), OpenSim's ``calcActiveForceLengthMultiplierDerivative``.

    Parameters
    ----------
    norm_fiber_length : float, array or casadi
        Normalized fibre length ``l`` (-).
    width_scale : float, array or casadi
        ``active_force_width_scale`` (-).
    """
    ops = _ops(norm_fiber_length, width_scale)
    scale = _num(width_scale)
    x = _width_argument(_num(norm_fiber_length), scale)
    total = 0.0
    for b1, b2, b3, b4 in ACTIVE_FORCE_LENGTH_COEFFICIENTS:
        total = (
            total
            + (b1 * ops.exp(-0.5 * (x - b2) ** 2 / (b3 + b4 * x) ** 2) * (b2 - x) * (b3 + b2 * b4))
            / (b3 + b4 * x) ** 3
        )
    return _out(total / scale)


def _passive_offset_and_denominator(strain: Any, ops) -> tuple[Any, Any]:
    offset = ops.exp(PASSIVE_EXPONENTIAL_SHAPE * (MIN_NORM_FIBER_LENGTH - 1.0) / strain)
    return offset, math.exp(PASSIVE_EXPONENTIAL_SHAPE) - offset


def passive_force_length(norm_fiber_length: Any, strain_at_one_norm_force: Any = 0.6) -> Any:
    """Passive fibre force–length multiplier ``f_PE`` (-).

    ``f_PE(l) = (exp(kPE (l - 1) / e0) - o) / (exp(kPE) - o)``, ``o = exp(kPE (0.2 - 1) / e0)``,
    ``kPE = 4``: 0 at ``l = 0.2``, 1 at ``l = 1 + e0``, negative below 0.2 (OpenSim's offset
    version of the curve of the supplement, which is 0 at ``l = 1``).

    Parameters
    ----------
    norm_fiber_length : float, array or casadi
        Normalized fibre length ``l`` (-).
    strain_at_one_norm_force : float, array or casadi
        ``e0``, OpenSim's ``passive_fiber_strain_at_one_norm_force`` (> 0, -). Default 0.6.
    """
    ops = _ops(norm_fiber_length, strain_at_one_norm_force)
    e0 = _num(strain_at_one_norm_force)
    offset, denominator = _passive_offset_and_denominator(e0, ops)
    l = _num(norm_fiber_length)
    return _out((ops.exp(PASSIVE_EXPONENTIAL_SHAPE * (l - 1.0) / e0) - offset) / denominator)


def passive_force_length_derivative(norm_fiber_length: Any, strain_at_one_norm_force: Any = 0.6) -> Any:
    """``d f_PE / d l`` (-), OpenSim's ``calcPassiveForceMultiplierDerivative``."""
    ops = _ops(norm_fiber_length, strain_at_one_norm_force)
    e0 = _num(strain_at_one_norm_force)
    _, denominator = _passive_offset_and_denominator(e0, ops)
    l = _num(norm_fiber_length)
    return _out(
        PASSIVE_EXPONENTIAL_SHAPE * ops.exp(PASSIVE_EXPONENTIAL_SHAPE * (l - 1.0) / e0) / (e0 * denominator)
    )


def passive_force_length_inverse(multiplier: Any, strain_at_one_norm_force: Any = 0.6) -> Any:
    """Normalized fibre length (-) at which ``f_PE`` equals ``multiplier``.

    ``l = 1 + e0 / kPE * log(f (exp(kPE) - o) + o)``; defined for ``f > -o / (exp(kPE) - o)``.
    (Not in OpenSim; the inverse of :func:`passive_force_length`.)
    """
    ops = _ops(multiplier, strain_at_one_norm_force)
    e0 = _num(strain_at_one_norm_force)
    offset, denominator = _passive_offset_and_denominator(e0, ops)
    f = _num(multiplier)
    return _out(1.0 + e0 / PASSIVE_EXPONENTIAL_SHAPE * ops.log(f * denominator + offset))


def force_velocity(norm_fiber_velocity: Any) -> Any:
    """Force–velocity multiplier ``f_V`` (-).

    ``f_V(v) = d1 log(t + sqrt(t^2 + 1)) + d4 = d1 asinh(t) + d4``, ``t = d2 v + d3``;
    ``f_V(-1) = 0``, ``f_V(0) = 1``, ``f_V(1) = 1.794``. Evaluated with ``asinh``, which is
    OpenSim's ``log`` form without its cancellation for lengthening velocities.

    Parameters
    ----------
    norm_fiber_velocity : float, array or casadi
        Fibre velocity over ``v_max * l_opt`` (-); negative is shortening, -1 maximal.
    """
    ops = _ops(norm_fiber_velocity)
    v = _num(norm_fiber_velocity)
    return _out(
        FORCE_VELOCITY_D1 * ops.arcsinh(FORCE_VELOCITY_D2 * v + FORCE_VELOCITY_D3) + FORCE_VELOCITY_D4
    )


def force_velocity_derivative(norm_fiber_velocity: Any) -> Any:
    """``d f_V / d v`` (-) = ``d1 d2 / sqrt(t^2 + 1)``, ``t = d2 v + d3``. (Not in OpenSim.)"""
    ops = _ops(norm_fiber_velocity)
    t = FORCE_VELOCITY_D2 * _num(norm_fiber_velocity) + FORCE_VELOCITY_D3
    return _out(FORCE_VELOCITY_D1 * FORCE_VELOCITY_D2 / ops.sqrt(t * t + 1.0))


def force_velocity_inverse(multiplier: Any) -> Any:
    """Normalized fibre velocity (-) at which ``f_V`` equals ``multiplier``.

    ``v = (sinh((f - d4) / d1) - d3) / d2``; OpenSim's ``calcForceVelocityInverseCurve``.
    Defined for every real ``f``: ``f = 0`` gives -1, ``f = 1`` gives 0.
    """
    ops = _ops(multiplier)
    f = _num(multiplier)
    return _out(
        (ops.sinh((f - FORCE_VELOCITY_D4) / FORCE_VELOCITY_D1) - FORCE_VELOCITY_D3) / FORCE_VELOCITY_D2
    )


def tendon_stiffness_parameter(strain_at_one_norm_force: Any = 0.049) -> Any:
    """Tendon shape factor ``kT`` (-) from the tendon strain at one normalized force.

    ``kT = log((1 + c3) / c1) / (1 + e_T - c2) = log(6) / e_T``; 36.57 for ``e_T = 0.049``.
    OpenSim's private ``getTendonStiffnessParameter``.
    """
    ops = _ops(strain_at_one_norm_force)
    return _out(ops.log((1.0 + TENDON_C3) / TENDON_C1) / (1.0 + _num(strain_at_one_norm_force) - TENDON_C2))


def tendon_force_length(norm_tendon_length: Any, strain_at_one_norm_force: Any = 0.049) -> Any:
    """Tendon force–length multiplier ``f_T`` (-): normalized tendon force.

    ``f_T(l) = c1 exp(kT (l - c2)) - c3`` with ``c1 = c3 = 0.2``, ``c2 = 1``: 0 at ``l = 1``,
    1 at ``l = 1 + e_T``, -0.2 as ``l -> -inf``.

    Parameters
    ----------
    norm_tendon_length : float, array or casadi
        Tendon length over tendon slack length (-).
    strain_at_one_norm_force : float, array or casadi
        ``e_T``, OpenSim's ``tendon_strain_at_one_norm_force`` (> 0, -). Default 0.049.
    """
    ops = _ops(norm_tendon_length, strain_at_one_norm_force)
    k = tendon_stiffness_parameter(_num(strain_at_one_norm_force))
    return _out(TENDON_C1 * ops.exp(k * (_num(norm_tendon_length) - TENDON_C2)) - TENDON_C3)


def tendon_force_length_derivative(norm_tendon_length: Any, strain_at_one_norm_force: Any = 0.049) -> Any:
    """``d f_T / d l`` (-) = ``c1 kT exp(kT (l - c2))``; OpenSim's ``calcTendonForceMultiplierDerivative``."""
    ops = _ops(norm_tendon_length, strain_at_one_norm_force)
    k = tendon_stiffness_parameter(_num(strain_at_one_norm_force))
    return _out(TENDON_C1 * k * ops.exp(k * (_num(norm_tendon_length) - TENDON_C2)))


def tendon_force_length_inverse(norm_tendon_force: Any, strain_at_one_norm_force: Any = 0.049) -> Any:
    """Normalized tendon length (-) at which ``f_T`` equals ``norm_tendon_force``.

    ``l = log((F + c3) / c1) / kT + c2``, defined for ``F > -c3 = -0.2``; OpenSim's
    ``calcTendonForceLengthInverseCurve``.
    """
    ops = _ops(norm_tendon_force, strain_at_one_norm_force)
    k = tendon_stiffness_parameter(_num(strain_at_one_norm_force))
    return _out(ops.log((_num(norm_tendon_force) + TENDON_C3) / TENDON_C1) / k + TENDON_C2)
