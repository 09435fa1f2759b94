"""Collocation schemes as constant matrices (docs/theory.md).

Each mesh interval ``[t_k, t_k + h_k]`` holds the grid points ``t_k + tau_j h_k``,
``tau_0 = 0 < tau_1 < … < tau_m = 1`` (``tau_0`` is shared with the previous interval). With
``X`` the (n_x × (m+1)) states at the interval's points and ``F`` the state derivatives there,
the defects are linear::

    defects = X @ A - h * F @ B          (n_x × m, all must vanish)

and the quadrature of an integrand ``g`` over the interval is ``h * (g @ w)``. A scheme is
these four constants; the transcription base class does everything else.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Scheme:
    name: str
    tau: np.ndarray  # (m+1,) points in [0, 1], tau[0] = 0, tau[-1] = 1
    A: np.ndarray    # (m+1, m)
    B: np.ndarray    # (m+1, m)
    w: np.ndarray    # (m+1,) quadrature weights, sum 1
    #: whether controls/algebraics at the very first grid point are free variables of the
    #: scheme (False for Radau: its collocation points exclude tau = 0, so they alias tau_1).
    initial_point_controls: bool = True
    order: int = 2

    @property
    def points_per_interval(self) -> int:
        return len(self.tau) - 1


def Trapezoidal() -> Scheme:
    """x_{k+1} − x_k = h/2 (f_k + f_{k+1}); second order."""
    return Scheme("trapezoidal", np.array([0.0, 1.0]), np.array([[-1.0], [1.0]]), np.array([[0.5], [0.5]]),
                  np.array([0.5, 0.5]), order=2)


def HermiteSimpson() -> Scheme:
    """Separated Hermite–Simpson: midpoint states and controls are variables; fourth order.

    x_m = (x_k + x_{k+1})/2 + h/8 (f_k − f_{k+1});  x_{k+1} − x_k = h/6 (f_k + 4 f_m + f_{k+1}).
    """
    A = np.array([[-0.5, -1.0], [1.0, 0.0], [-0.5, 1.0]])
    B = np.array([[0.125, 1 / 6], [0.0, 4 / 6], [-0.125, 1 / 6]])
    return Scheme("hermite_simpson", np.array([0.0, 0.5, 1.0]), A, B, np.array([1 / 6, 4 / 6, 1 / 6]), order=4)


def Radau(degree: int = 3) -> Scheme:
    """Legendre–Gauss–Radau collocation of degree d (d points incl. the interval end); order 2d − 1.

    States are the Lagrange polynomial through ``tau_0 = 0`` and the d Radau points; its
    derivative at each Radau point equals ``h f`` there: ``sum_j x_j l_j'(tau_i) = h f_i``.
    """
    tau = np.array([0.0, *ca.collocation_points(degree, "radau")])
    n = degree + 1
    D = np.zeros((n, n))  # D[j, i] = l_j'(tau_i), Lagrange basis l_j through all n points
    for j in range(n):
        others = np.delete(tau, j)
        basis = np.poly1d(np.poly(others)) / np.prod(tau[j] - others)
        D[j] = np.polyder(basis)(tau)
    A = D[:, 1:]
    B = np.vstack([np.zeros((1, degree)), np.eye(degree)])
    w = np.array([0.0, *_interpolatory_weights(tau[1:])])  # Radau quadrature on the collocation points
    return Scheme(f"radau{degree}", tau, A, B, w, initial_point_controls=False, order=2 * degree - 1)


def _interpolatory_weights(points: np.ndarray) -> np.ndarray:
    """Interpolatory quadrature weights on [0, 1] through the given points (exact to degree 2d−2)."""
    n = len(points)
    V = np.vander(points, n, increasing=True).T  # V[k, j] = points_j^k
    moments = 1.0 / np.arange(1, n + 1)
    return np.linalg.solve(V, moments)


SCHEMES = {"trapezoidal": Trapezoidal, "hermite_simpson": HermiteSimpson, "radau": Radau}


def make_scheme(name: str, degree: int = 3) -> Scheme:
    return Radau(degree) if name == "radau" else SCHEMES[name]()
