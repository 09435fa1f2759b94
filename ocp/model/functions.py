"""OpenSim-compatible scalar functions of one coordinate.

These functions couple a joint's spatial transform to a generalized coordinate (OpenSim
``CustomJoint`` / ``SpatialTransform``) and, later, move path points with a coordinate
(OpenSim ``MovingPathPoint``). The argument and the value are in SI units: the argument is the
coordinate (rad or m), the value is an angle (rad) or a length (m).

Every function is a frozen dataclass. Calling it is *CasADi-polymorphic*:

- a Python float, an int, a numpy scalar or a 1x1 ``casadi.DM`` gives a ``float``;
- a scalar ``casadi.SX`` or ``casadi.MX`` gives an expression of the same type, which CasADi
  can differentiate (``casadi.jacobian``, ``casadi.hessian``).

Piecewise definitions use ``casadi.if_else`` to pick the piece's coefficients; the picked
coefficients are constants, so derivatives are exact inside each piece.

Types, as YAML/dict specs (``function_from_spec``) and as OpenSim XML (``function_from_osim``):

=======================  ======================================  ===========================
spec ``type``            keys                                    OpenSim element
=======================  ======================================  ===========================
``constant``             ``value``                               ``<Constant>``
``linear``               ``slope``, ``intercept``                ``<LinearFunction>``
``simm_spline``          ``x``, ``y``                            ``<SimmSpline>``
``natural_cubic_spline`` ``x``, ``y``                            ``<NaturalCubicSpline>``
``polynomial``           ``coefficients`` (highest power first)  ``<PolynomialFunction>``
``multiplier``           ``scale``, ``function``                 ``<MultiplierFunction>``
=======================  ======================================  ===========================

OpenSim behaviours reproduced here (OpenSim 4.x sources, ``OpenSim/Common``):

- ``SimmSpline`` is the cubic spline of Forsythe, Malcolm & Moler (*Computer Methods for
  Mathematical Computations*, 1977): its end conditions make the third derivative at each end
  equal to that of the cubic through the four end points (divided differences). With three
  points the spline is the parabola through them; with two it is the line through them.
  Outside ``[x[0], x[-1]]`` it continues as the straight line tangent at the end point, so its
  second derivative jumps from ``2 c`` to 0 there (the function is only C1 at the end points).
  It is *not* a natural spline (its second derivative is not zero at the ends).
- OpenSim 4.x has no separate ``NaturalCubicSpline``: the XML tag ``NaturalCubicSpline`` (and the
  older ``natCubicSpline``) is read as a ``SimmSpline`` (``Object::renameType`` in
  ``RegisterTypes_osimCommon.cpp``; OpenSim 3's ``NaturalCubicSpline.cpp`` used the same
  algorithm). ``natural_cubic_spline`` is therefore the same function as ``simm_spline``.
- ``PolynomialFunction`` coefficients are ordered from the *highest* power to the constant:
  ``[a, b, c]`` is ``a x**2 + b x + c`` (``SimTK::Function::Polynomial``).
- ``LinearFunction`` stores ``<coefficients>slope intercept</coefficients>``.
- ``MultiplierFunction`` is ``scale * function(x)``.

One deliberate difference: OpenSim's ``SimmSpline::calcValue`` returns ``y[0]`` (``y[-1]``)
exactly when ``|x - x[0]| <= 2e-13`` (``ROUNDOFF_ERROR``); here the end segment's cubic is used
there too, which differs by at most ``2e-13 * |slope|`` and keeps the expression smooth.

The spline coefficients are computed with the same sequence of floating-point operations as
OpenSim's ``SimmSpline::calcCoefficients`` (Apache-2.0, Stanford University, author Peter
Loan), so they agree with OpenSim's to the last bit.
"""
from __future__ import annotations

import abc
import bisect
import math
import numbers
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..errors import InputError

__all__ = [
    "FUNCTION_TYPES",
    "OSIM_FUNCTION_TAGS",
    "Constant",
    "Linear",
    "Multiplier",
    "NaturalCubicSpline",
    "Polynomial",
    "ScalarFunction",
    "SimmSpline",
    "find_osim_function",
    "function_from_osim",
    "function_from_spec",
]

Scalar = float | ca.SX | ca.MX
"""A float, or a scalar CasADi SX/MX expression."""

_TINY_NUMBER = 1e-7
"""OpenSim ``SimmMacros.h`` TINY_NUMBER: the smallest knot spacing the spline uses."""


# ---------------------------------------------------------------------------------------------
# Argument handling
# ---------------------------------------------------------------------------------------------
def _is_symbolic(x: Any) -> bool:
    """True for a CasADi SX or MX argument (which must be scalar)."""
    if isinstance(x, (ca.SX, ca.MX)):
        if not x.is_scalar():
            raise ValueError(f"expected a scalar argument, got a {x.shape[0]}x{x.shape[1]} {type(x).__name__}")
        return True
    return False


def _as_float(x: Any) -> float:
    """A numeric scalar (float, int, numpy scalar, 1x1 casadi.DM) as a float."""
    if isinstance(x, ca.DM) and not x.is_scalar():
        raise ValueError(f"expected a scalar argument, got a {x.shape[0]}x{x.shape[1]} DM")
    return float(x)


def _horner(x: Scalar, coefficients: Sequence[float]) -> Scalar:
    """``c[0] x^(n-1) + ... + c[n-1]`` by Horner's rule (OpenSim's order of operations)."""
    value = 0.0 if not _is_symbolic(x) else type(x)(0.0)
    for c in coefficients:
        value = value * x + c
    return value


# ---------------------------------------------------------------------------------------------
# Base class
# ---------------------------------------------------------------------------------------------
class ScalarFunction(abc.ABC):
    """A function of one coordinate, callable on floats and on scalar CasADi SX/MX."""

    type_name: str = ""
    """The spec ``type`` of this function."""

    def __call__(self, x: Any) -> Scalar:
        """Value at ``x``.

        Parameters
        ----------
        x : float, numpy scalar, 1x1 casadi.DM, or scalar casadi.SX / casadi.MX
            The coordinate (rad or m).

        Returns
        -------
        float or casadi.SX or casadi.MX
            A float for numeric ``x``, an expression of the same CasADi type for symbolic ``x``.
        """
        if _is_symbolic(x):
            return self._symbolic(x)
        return float(self._numeric(_as_float(x)))

    @abc.abstractmethod
    def _numeric(self, x: float) -> float:
        """Value at a float ``x``."""

    @abc.abstractmethod
    def _symbolic(self, x: ca.SX | ca.MX) -> ca.SX | ca.MX:
        """Value at a scalar symbolic ``x``."""

    @abc.abstractmethod
    def to_spec(self) -> dict[str, Any]:
        """The spec dict (``{"type": ..., ...}``) that :func:`function_from_spec` reads back."""


# ---------------------------------------------------------------------------------------------
# Constant, linear, polynomial, multiplier
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Constant(ScalarFunction):
    """``f(x) = value`` (OpenSim ``Constant``).

    Parameters
    ----------
    value : float
        The value (rad or m).
    """

    value: float
    type_name = "constant"

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", float(self.value))

    def _numeric(self, x: float) -> float:
        return self.value

    def _symbolic(self, x):
        return type(x)(self.value)

    def to_spec(self) -> dict[str, Any]:
        return {"type": self.type_name, "value": self.value}


@dataclass(frozen=True)
class Linear(ScalarFunction):
    """``f(x) = slope * x + intercept`` (OpenSim ``LinearFunction``, coefficients ``slope intercept``).

    Parameters
    ----------
    slope : float
        d f / d x (rad/rad, m/m, m/rad or rad/m).
    intercept : float
        f(0) (rad or m).
    """

    slope: float
    intercept: float
    type_name = "linear"

    def __post_init__(self) -> None:
        object.__setattr__(self, "slope", float(self.slope))
        object.__setattr__(self, "intercept", float(self.intercept))

    def _numeric(self, x: float) -> float:
        return x * self.slope + self.intercept

    def _symbolic(self, x):
        return x * self.slope + self.intercept

    def to_spec(self) -> dict[str, Any]:
        return {"type": self.type_name, "slope": self.slope, "intercept": self.intercept}


@dataclass(frozen=True)
class Polynomial(ScalarFunction):
    """``f(x) = c[0] x^(n-1) + c[1] x^(n-2) + ... + c[n-1]`` (OpenSim ``PolynomialFunction``).

    Parameters
    ----------
    coefficients : tuple of float
        From the highest power down to the constant term, OpenSim's order; at least one.
    """

    coefficients: tuple[float, ...]
    type_name = "polynomial"

    def __post_init__(self) -> None:
        object.__setattr__(self, "coefficients", tuple(float(c) for c in self.coefficients))
        if not self.coefficients:
            raise ValueError("a polynomial needs at least one coefficient")

    def _numeric(self, x: float) -> float:
        return _horner(x, self.coefficients)

    def _symbolic(self, x):
        return _horner(x, self.coefficients)

    def to_spec(self) -> dict[str, Any]:
        return {"type": self.type_name, "coefficients": list(self.coefficients)}


@dataclass(frozen=True)
class Multiplier(ScalarFunction):
    """``f(x) = scale * function(x)`` (OpenSim ``MultiplierFunction``).

    Parameters
    ----------
    scale : float
        Dimensionless factor (OpenSim uses it for scaled models).
    function : ScalarFunction
        The function scaled.
    """

    scale: float
    function: ScalarFunction
    type_name = "multiplier"

    def __post_init__(self) -> None:
        object.__setattr__(self, "scale", float(self.scale))
        if not isinstance(self.function, ScalarFunction):
            raise TypeError(f"function must be a ScalarFunction, got {type(self.function).__name__}")

    def _numeric(self, x: float) -> float:
        return self.function(x) * self.scale

    def _symbolic(self, x):
        return self.function(x) * self.scale

    def to_spec(self) -> dict[str, Any]:
        return {"type": self.type_name, "scale": self.scale, "function": self.function.to_spec()}


# ---------------------------------------------------------------------------------------------
# SimmSpline
# ---------------------------------------------------------------------------------------------
def _knot_problem(x: Sequence[float], y: Sequence[float]) -> tuple[str, str] | None:
    """``(key, message)`` describing what is wrong with spline knots, or None if they are fine."""
    if len(x) != len(y):
        return "y", f"x and y must have the same length, got {len(x)} x and {len(y)} y values"
    if len(x) < 2:
        return "x", f"a spline needs at least 2 points, got {len(x)}"
    for name, values in (("x", x), ("y", y)):
        for i, v in enumerate(values):
            if not math.isfinite(v):
                return name, f"{name}[{i}] = {v} is not finite"
    for i in range(1, len(x)):
        if not x[i] > x[i - 1]:
            return "x", f"x must be strictly increasing, but x[{i}] = {x[i]!r} <= x[{i - 1}] = {x[i - 1]!r}"
    return None


def _simm_spline_coefficients(x: Sequence[float], y: Sequence[float]
                              ) -> tuple[list[float], list[float], list[float]]:
    """Coefficients ``b, c, d`` of the spline ``y[i] + b[i] t + c[i] t^2 + d[i] t^3``, ``t = x - x[i]``.

    Same floating-point operations, in the same order, as OpenSim's
    ``SimmSpline::calcCoefficients`` (Forsythe, Malcolm & Moler's SPLINE). ``b[-1]`` and
    ``c[-1]`` are the slope and half the curvature at the last knot.
    """
    n = len(x)
    if n == 2:
        slope = (y[1] - y[0]) / max(_TINY_NUMBER, x[1] - x[0])
        return [slope, slope], [0.0, 0.0], [0.0, 0.0]

    h = [max(_TINY_NUMBER, x[i + 1] - x[i]) for i in range(n - 1)]  # knot spacing
    slopes = [(y[i + 1] - y[i]) / h[i] for i in range(n - 1)]  # first divided differences

    # Tridiagonal system for sigma = (second derivative)/6 at the knots: diagonal `diag`,
    # off-diagonal `h`, right-hand side `rhs`.
    diag = [-h[0]] + [2.0 * (h[i - 1] + h[i]) for i in range(1, n - 1)] + [-h[n - 2]]
    rhs = [0.0] + [slopes[i] - slopes[i - 1] for i in range(1, n - 1)] + [0.0]
    if n > 3:
        # End conditions: third derivative at each end from the divided differences of the
        # four end points (zero, i.e. one parabola, when n == 3).
        first = rhs[2] / max(_TINY_NUMBER, x[3] - x[1]) - rhs[1] / max(_TINY_NUMBER, x[2] - x[0])
        last = rhs[n - 2] / max(_TINY_NUMBER, x[n - 1] - x[n - 3]) \
            - rhs[n - 3] / max(_TINY_NUMBER, x[n - 2] - x[n - 4])
        rhs[0] = first * h[0] * h[0] / max(_TINY_NUMBER, x[3] - x[0])
        rhs[n - 1] = -last * h[n - 2] * h[n - 2] / max(_TINY_NUMBER, x[n - 1] - x[n - 4])

    for i in range(1, n):  # forward elimination
        t = h[i - 1] / diag[i - 1]
        diag[i] -= t * h[i - 1]
        rhs[i] -= t * rhs[i - 1]
    sigma = [0.0] * n  # back substitution
    sigma[n - 1] = rhs[n - 1] / diag[n - 1]
    for i in range(n - 2, -1, -1):
        sigma[i] = (rhs[i] - h[i] * sigma[i + 1]) / diag[i]

    b = [(y[i + 1] - y[i]) / h[i] - h[i] * (sigma[i + 1] + 2.0 * sigma[i]) for i in range(n - 1)]
    b.append((y[n - 1] - y[n - 2]) / h[n - 2] + h[n - 2] * (sigma[n - 2] + 2.0 * sigma[n - 1]))
    c = [s * 3.0 for s in sigma]
    d = [(sigma[i + 1] - sigma[i]) / h[i] for i in range(n - 1)]
    d.append(d[n - 2])
    return b, c, d


def _piece_index(x: float, knots: Sequence[float]) -> int:
    """Piece containing float ``x``: 0 left of the knots, ``k + 1`` for segment ``k``
    (``knots[k] <= x < knots[k + 1]``, the last segment closed), ``len(knots)`` right of them."""
    if x < knots[0]:
        return 0
    if x > knots[-1]:
        return len(knots)
    return min(bisect.bisect_right(knots, x), len(knots) - 1)


def _select_symbolic(x, knots: Sequence[float], values: Sequence[float]):
    """``values[_piece_index(x, knots)]`` for symbolic ``x``, as nested ``casadi.if_else``."""
    out = type(x)(values[0])
    for k in range(len(knots) - 1):
        out = ca.if_else(x >= knots[k], values[k + 1], out)
    return ca.if_else(x > knots[-1], values[-1], out)


@dataclass(frozen=True)
class SimmSpline(ScalarFunction):
    """OpenSim's ``SimmSpline``: an interpolating cubic spline, linear outside its knots.

    Parameters
    ----------
    x : tuple of float
        Knots, strictly increasing, at least 2 (the coordinate's unit, rad or m).
    y : tuple of float
        Values at the knots (rad or m).

    Notes
    -----
    Inside ``[x[0], x[-1]]`` it is OpenSim's C2 cubic spline (see the module docstring for its
    end conditions). Outside it is the tangent line at the nearer end point, as in OpenSim: the
    first derivative is continuous there, the second drops to 0.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    _pieces: tuple[tuple[float, ...], ...] = field(init=False, repr=False, compare=False)
    type_name = "simm_spline"

    def __post_init__(self) -> None:
        x = tuple(float(v) for v in self.x)
        y = tuple(float(v) for v in self.y)
        problem = _knot_problem(x, y)
        if problem is not None:
            raise ValueError(problem[1])
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        b, c, d = _simm_spline_coefficients(x, y)
        n = len(x)
        # One row per piece: (origin, value, slope, c, d) of origin + t, t = x - origin.
        left = (x[0], y[0], b[0], 0.0, 0.0)
        segments = [(x[k], y[k], b[k], c[k], d[k]) for k in range(n - 1)]
        right = (x[-1], y[-1], b[-1], 0.0, 0.0)
        columns = tuple(zip(left, *segments, right))
        object.__setattr__(self, "_pieces", columns)

    @property
    def coefficients(self) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        """OpenSim's ``b, c, d`` per knot: slope, half the second derivative, a sixth of the third."""
        b, c, d = _simm_spline_coefficients(self.x, self.y)
        return tuple(b), tuple(c), tuple(d)

    def _numeric(self, x: float) -> float:
        k = _piece_index(x, self.x)
        origin, a, b, c, d = (column[k] for column in self._pieces)
        t = x - origin
        return a + t * (b + t * (c + t * d))

    def _symbolic(self, x):
        origin, a, b, c, d = (_select_symbolic(x, self.x, column) for column in self._pieces)
        t = x - origin
        return a + t * (b + t * (c + t * d))

    def to_spec(self) -> dict[str, Any]:
        return {"type": self.type_name, "x": list(self.x), "y": list(self.y)}


@dataclass(frozen=True)
class NaturalCubicSpline(SimmSpline):
    """OpenSim's ``NaturalCubicSpline``, which in OpenSim 4.x *is* a ``SimmSpline``.

    OpenSim reads the ``NaturalCubicSpline`` XML tag as a ``SimmSpline``, so this evaluates
    exactly like :class:`SimmSpline` (not like a textbook natural spline, whose second
    derivative is zero at the ends). It is kept as its own type so specs round-trip.
    """

    type_name = "natural_cubic_spline"


# ---------------------------------------------------------------------------------------------
# Specs (YAML / dict)
# ---------------------------------------------------------------------------------------------
def _number(value: Any, where: str) -> float:
    """A finite real number (bools and strings are rejected)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(where, f"expected a number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(where, f"expected a finite number, got {value}")
    return value


def _numbers(value: Any, where: str) -> tuple[float, ...]:
    """A list (or 1-D numpy array) of finite numbers."""
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise InputError(where, f"expected a list of numbers, got {type(value).__name__}")
    return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))


def _spline_from_spec(cls: type[SimmSpline]) -> Callable[[Mapping, str], SimmSpline]:
    def read(spec: Mapping, where: str) -> SimmSpline:
        x = _numbers(spec["x"], f"{where}.x")
        y = _numbers(spec["y"], f"{where}.y")
        problem = _knot_problem(x, y)
        if problem is not None:
            raise InputError(f"{where}.{problem[0]}", problem[1])
        return cls(x, y)
    return read


def _polynomial_from_spec(spec: Mapping, where: str) -> Polynomial:
    coefficients = _numbers(spec["coefficients"], f"{where}.coefficients")
    if not coefficients:
        raise InputError(f"{where}.coefficients", "a polynomial needs at least one coefficient "
                         "(highest power first, as in OpenSim's PolynomialFunction)")
    return Polynomial(coefficients)


_SPEC_READERS: dict[str, tuple[tuple[str, ...], Callable[[Mapping, str], ScalarFunction]]] = {
    "constant": (("value",), lambda s, w: Constant(_number(s["value"], f"{w}.value"))),
    "linear": (("slope", "intercept"),
               lambda s, w: Linear(_number(s["slope"], f"{w}.slope"), _number(s["intercept"], f"{w}.intercept"))),
    "simm_spline": (("x", "y"), _spline_from_spec(SimmSpline)),
    "natural_cubic_spline": (("x", "y"), _spline_from_spec(NaturalCubicSpline)),
    "polynomial": (("coefficients",), _polynomial_from_spec),
    "multiplier": (("scale", "function"),
                   lambda s, w: Multiplier(_number(s["scale"], f"{w}.scale"),
                                           function_from_spec(s["function"], f"{w}.function"))),
}

FUNCTION_TYPES: tuple[str, ...] = tuple(_SPEC_READERS)
"""The spec ``type`` names :func:`function_from_spec` accepts."""


def function_from_spec(spec: Mapping, where: str) -> ScalarFunction:
    """A function from its spec, e.g. ``{"type": "linear", "slope": 1.0, "intercept": 0.0}``.

    Parameters
    ----------
    spec : Mapping
        ``type`` (one of :data:`FUNCTION_TYPES`) and that type's keys, all required, no others
        (see the module docstring); values in SI units.
    where : str
        Location for error messages, e.g.
        ``"models/x/model.yaml: joints.knee.transforms[3].function"``.

    Returns
    -------
    ScalarFunction

    Raises
    ------
    InputError
        Not a mapping, unknown type (the message lists the valid ones), missing or unexpected
        key, a value that is not a finite number, spline ``x`` not strictly increasing, ``x``
        and ``y`` of different lengths, fewer than 2 spline points, no polynomial coefficient.
    """
    valid = ", ".join(FUNCTION_TYPES)
    if not isinstance(spec, Mapping):
        raise InputError(where, f"expected a mapping with a 'type' ({valid}), got {type(spec).__name__}")
    if "type" not in spec:
        raise InputError(where, f"missing key 'type'; valid types: {valid}")
    kind = spec["type"]
    if not isinstance(kind, str) or kind not in _SPEC_READERS:
        raise InputError(f"{where}.type", f"unknown function type {kind!r}; valid types: {valid}")
    keys, read = _SPEC_READERS[kind]
    for key in keys:
        if key not in spec:
            raise InputError(where, f"missing key '{key}' for function type '{kind}' (needs: {', '.join(keys)})")
    extra = [str(k) for k in spec if k != "type" and k not in keys]
    if extra:
        raise InputError(where, f"unexpected key '{extra[0]}' for function type '{kind}' "
                                f"(allowed: type, {', '.join(keys)})")
    return read(spec, where)


# ---------------------------------------------------------------------------------------------
# OpenSim XML
# ---------------------------------------------------------------------------------------------
def _osim_numbers(element: ET.Element, tag: str, where: str, default: tuple[float, ...] | None = None
                  ) -> tuple[float, ...]:
    """Whitespace-separated numbers in child ``<tag>``; ``default`` (OpenSim's) if it is absent."""
    child = element.find(tag)
    if child is None:
        if default is None:
            raise InputError(where, f"<{element.tag}> has no <{tag}>")
        return default
    words = (child.text or "").split()
    try:
        values = tuple(float(w) for w in words)
    except ValueError:
        raise InputError(f"{where}.{tag}", f"expected numbers, got {child.text!r}") from None
    for v in values:
        if not math.isfinite(v):
            raise InputError(f"{where}.{tag}", f"expected finite numbers, got {child.text!r}")
    return values


def _osim_number(element: ET.Element, tag: str, where: str, default: float) -> float:
    values = _osim_numbers(element, tag, where, (default,))
    if len(values) != 1:
        raise InputError(f"{where}.{tag}", f"expected one number, got {len(values)}")
    return values[0]


def _osim_spline(cls: type[SimmSpline]) -> Callable[[ET.Element, str], SimmSpline]:
    def read(element: ET.Element, where: str) -> SimmSpline:
        x, y = _osim_numbers(element, "x", where), _osim_numbers(element, "y", where)
        problem = _knot_problem(x, y)
        if problem is not None:
            raise InputError(f"{where}.{problem[0]}", problem[1])
        return cls(x, y)
    return read


def _osim_linear(element: ET.Element, where: str) -> Linear:
    coefficients = _osim_numbers(element, "coefficients", where, (1.0, 0.0))
    if len(coefficients) != 2:
        raise InputError(f"{where}.coefficients", f"expected 2 numbers (slope intercept), got {len(coefficients)}")
    return Linear(*coefficients)


def _osim_polynomial(element: ET.Element, where: str) -> Polynomial:
    coefficients = _osim_numbers(element, "coefficients", where, (1.0,))
    if not coefficients:
        raise InputError(f"{where}.coefficients", "a polynomial needs at least one coefficient")
    return Polynomial(coefficients)


def _osim_multiplier(element: ET.Element, where: str) -> Multiplier:
    wrapper = element.find("function")
    if wrapper is None:
        raise InputError(where, "<MultiplierFunction> has no <function>")
    inner = function_from_osim(find_osim_function(wrapper, f"{where}.function"), f"{where}.function")
    return Multiplier(_osim_number(element, "scale", where, 1.0), inner)


_OSIM_READERS: dict[str, Callable[[ET.Element, str], ScalarFunction]] = {
    "Constant": lambda e, w: Constant(_osim_number(e, "value", w, 0.0)),
    "LinearFunction": _osim_linear,
    "SimmSpline": _osim_spline(SimmSpline),
    "NaturalCubicSpline": _osim_spline(NaturalCubicSpline),
    "natCubicSpline": _osim_spline(NaturalCubicSpline),
    "PolynomialFunction": _osim_polynomial,
    "MultiplierFunction": _osim_multiplier,
}

OSIM_FUNCTION_TAGS: tuple[str, ...] = tuple(_OSIM_READERS)
"""The OpenSim XML function elements :func:`function_from_osim` reads."""


def find_osim_function(parent: ET.Element, where: str = "") -> ET.Element:
    """The one OpenSim function element directly inside ``parent``.

    Parameters
    ----------
    parent : xml.etree.ElementTree.Element
        E.g. a ``<TransformAxis>``, a ``<MultiplierFunction>``'s ``<function>`` or a
        ``<MovingPathPoint>``'s ``<x_location>``.
    where : str
        Location for error messages.

    Raises
    ------
    InputError
        If ``parent`` holds no function element of a supported type, or more than one.
    """
    where = where or f"<{parent.tag}>"
    found = [child for child in parent if child.tag in _OSIM_READERS]
    if len(found) == 1:
        return found[0]
    others = [child.tag for child in parent if isinstance(child.tag, str)]
    if found:
        raise InputError(where, f"expected one function element, found {len(found)}: {', '.join(c.tag for c in found)}")
    raise InputError(where, f"no supported function element (found: {', '.join(others) or 'nothing'}); "
                            f"supported: {', '.join(OSIM_FUNCTION_TAGS)}")


def function_from_osim(element: ET.Element, where: str = "") -> ScalarFunction:
    """A function from an OpenSim XML function element, e.g. ``<SimmSpline name="function">``.

    Missing properties take OpenSim's defaults (``Constant`` value 0, ``LinearFunction``
    coefficients ``1 0``, ``PolynomialFunction`` coefficients ``1``, ``MultiplierFunction``
    scale 1).

    Parameters
    ----------
    element : xml.etree.ElementTree.Element
        One of :data:`OSIM_FUNCTION_TAGS`. ``NaturalCubicSpline`` gives a
        :class:`NaturalCubicSpline`, which OpenSim 4.x evaluates as a ``SimmSpline``.
    where : str
        Location for error messages; defaults to the element's tag and name.

    Returns
    -------
    ScalarFunction

    Raises
    ------
    InputError
        Unsupported element (the message lists the supported ones) or bad values.
    """
    if not where:
        name = element.get("name")
        where = f"<{element.tag} name={name!r}>" if name else f"<{element.tag}>"
    read = _OSIM_READERS.get(element.tag)
    if read is None:
        raise InputError(where, f"unsupported OpenSim function <{element.tag}>; supported: "
                                f"{', '.join(OSIM_FUNCTION_TAGS)}")
    return read(element, where)
