"""The frozen hand-off between transcription and solver.

Decision vector ``w`` (scaled: physical value = scale × w entry), in this order:

1. states ``X`` (n_states × n_points, column-major: one grid point after another),
2. controls ``U`` (n_controls × n_u_points), 3. algebraics ``Z`` (n_algebraics × n_u_points),
4. the final time (if free), 5. optimised (design) parameters.

NLP parameters ``p`` (``p_names``) are CasADi parameters: their values are passed at each
solve, so changing them needs no rebuild.

``n_points = 1 + n_intervals × points_per_interval``; ``n_u_points = n_points`` except for
Radau, whose first grid point has no controls/algebraics of its own (``n_points − 1``).
Constraints ``g`` (lbg ≤ g ≤ ubg): defects (n_states × points_per_interval × n_intervals),
algebraic residuals, path constraints, endpoint constraints; every row has a label with the
file/key it comes from (``g_labels``).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class VarLayout:
    """Where each block of variables sits in ``w``, and its names and scales."""

    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    algebraic_names: tuple[str, ...]
    n_points: int
    n_u_points: int
    tf_index: int | None
    n_w: int
    scale: np.ndarray  # (n_w,)
    design_names: tuple[str, ...] = ()  # optimised time-invariant parameters, after tf
    param_offset: int = 0

    @property
    def x_slice(self) -> slice:
        return slice(0, len(self.state_names) * self.n_points)

    @property
    def u_slice(self) -> slice:
        s = self.x_slice.stop
        return slice(s, s + len(self.control_names) * self.n_u_points)

    @property
    def z_slice(self) -> slice:
        s = self.u_slice.stop
        return slice(s, s + len(self.algebraic_names) * self.n_u_points)

    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        """Physical values from a scaled decision vector: X, U, Z (rows = names) and tf."""
        v = np.asarray(w, dtype=float).ravel() * self.scale
        out = {
            "X": v[self.x_slice].reshape(self.n_points, -1).T,
            "U": v[self.u_slice].reshape(self.n_u_points, -1).T if self.control_names else np.zeros((0, self.n_u_points)),
            "Z": v[self.z_slice].reshape(self.n_u_points, -1).T if self.algebraic_names else np.zeros((0, self.n_u_points)),
        }
        out["tf"] = float(v[self.tf_index]) if self.tf_index is not None else None
        out["design"] = dict(zip(self.design_names, v[self.param_offset:self.param_offset + len(self.design_names)]))
        return out

    def pack(self, X: np.ndarray, U: np.ndarray, Z: np.ndarray, tf: float | None,
             design: dict[str, float] | None = None) -> np.ndarray:
        """Scaled decision vector from physical values (inverse of :meth:`unpack`)."""
        v = np.zeros(self.n_w)
        v[self.x_slice] = np.asarray(X, float).T.ravel()
        if self.control_names:
            v[self.u_slice] = np.asarray(U, float).T.ravel()
        if self.algebraic_names:
            v[self.z_slice] = np.asarray(Z, float).T.ravel()
        if self.tf_index is not None:
            v[self.tf_index] = tf
        for k, name in enumerate(self.design_names):
            v[self.param_offset + k] = (design or {}).get(name, 0.0)
        return v / self.scale


@dataclass(frozen=True)
class GridCall:
    """One per-point Function evaluated at every grid point: ``fn(X, Z, U, P, *extra)`` mapped
    over the columns of the grid matrices ``grid = (X, Z, U, P)`` (linear in the NLP
    variables), giving ``out`` (n_out × n_points); `extra` is constant data (e.g. a tracking
    reference). Structure-exploiting derivatives (:mod:`ocp.derivatives`) use these; the
    calls of a multi-phase NLP each carry their own phase's grid."""

    fn: ca.Function
    extra: tuple
    out: ca.MX
    grid: tuple


@dataclass(frozen=True)
class NLP:
    """Ipopt's problem: ``min f(w) s.t. lbw ≤ w ≤ ubw, lbg ≤ g(w) ≤ ubg`` plus metadata."""

    w: ca.MX
    p: ca.MX              # NLP parameters (values given at solve time)
    p_names: tuple[str, ...]
    p_default: np.ndarray
    f: ca.MX
    g: ca.MX
    lbw: np.ndarray
    ubw: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    layout: VarLayout
    g_labels: tuple[str, ...]
    time: ca.Function             # tf -> grid times (n_points)
    objective_terms: ca.Function  # (w, p) -> weighted goal values
    goal_names: tuple[str, ...]
    build_time_s: float = 0.0
    #: named slices of g: ``dynamics defects``, ``dynamics residuals``, each component constraint
    #: by label (e.g. ``loop pedal acceleration closure``), ``constraints.<name>``, ``goals.<name>``
    #: (constraint-mode goals); multi-phase: ``<phase>/<block>`` and ``links``
    g_blocks: dict[str, slice] = field(default_factory=dict)
    #: the mesh: scheme name, number of intervals, quadrature weights and normalized grid times
    #: (a multi-phase NLP has one per phase, in its phases' NLPs)
    scheme: str = ""
    n_intervals: int = 0
    quadrature: np.ndarray | None = None
    fractions: np.ndarray | None = None
    #: every per-point Function mapped over a grid (:mod:`ocp.derivatives`) and the threads of the maps
    grid_calls: tuple[GridCall, ...] = ()
    threads: int = 1
    #: multi-phase NLPs: the phases and the number of boundary constraints linking them
    phase_names: tuple[str, ...] = ()
    n_links: int = 0
    #: (w, p) -> the physical grid matrices X, Z, U (columns = grid points; Radau's point 0
    #: repeats the first collocation point's U, Z) and the model's parameter vector P, for
    #: expressions of the solution such as sensitivities (single-phase NLPs; else None)
    grid: ca.Function | None = None
    #: p -> (lbw, ubw) for NLP parameter values p, when the bounds depend on them (a held start's
    #: initial point, ocp/problem/start.py); None: always (lbw, ubw)
    bounds_of: object = None
    #: p -> (indices in w, d(bounds)/dp) of the variables whose bounds depend on p (fixed at
    #: lower = upper, scaled), for sensitivities; None with ``bounds_of``
    bounds_jacobian: object = None

    def bounds(self, p=None) -> tuple[np.ndarray, np.ndarray]:
        """``(lbw, ubw)`` for NLP parameter values ``p`` (default: the problem's)."""
        if self.bounds_of is None:
            return self.lbw, self.ubw
        return self.bounds_of(self.p_default if p is None else np.asarray(p, float))

    def problem(self) -> dict:
        """The symbolic problem as ``casadi.nlpsol`` takes it."""
        return {"x": self.w, "p": self.p, "f": self.f, "g": self.g}

    @property
    def n_variables(self) -> int:
        return int(self.w.numel())

    @property
    def n_constraints(self) -> int:
        return int(self.g.numel())

    @functools.cached_property
    def _g_function(self) -> ca.Function:
        return ca.Function("g", [self.w, self.p], [self.g])

    def violations(self, w, p=None, count: int = 10, tolerance: float = 0.0) -> list[dict]:
        """The `count` most violated constraints at the scaled point `w` (NLP parameters `p`,
        default the problem's), largest first: ``label`` (file, key, node), ``value``,
        ``lower``, ``upper`` and ``violation`` (distance outside the bounds, in the units of
        the constraint as transcribed: defects scaled by their state's scale, residuals in SI
        units); only those above `tolerance`."""
        g = np.array(self._g_function(w, self.p_default if p is None else p)).ravel()
        viol = np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0)
        order = np.argsort(-viol, kind="stable")[:count]
        return [{"label": self.g_labels[i], "value": float(g[i]), "lower": float(self.lbg[i]),
                 "upper": float(self.ubg[i]), "violation": float(viol[i])} for i in order if viol[i] > tolerance]

    def summary(self) -> str:
        jac = ca.Function("jac_g", [self.w, self.p], [ca.jacobian(self.g, self.w)])
        nnz = jac.sparsity_out(0).nnz()
        lay = self.layout
        return (f"NLP: {self.n_variables} variables ({len(lay.state_names)} states × {lay.n_points} points, "
                f"{len(lay.control_names)} controls and {len(lay.algebraic_names)} algebraics × {lay.n_u_points}"
                f"{', free final time' if lay.tf_index is not None else ''}), {self.n_constraints} constraints, "
                f"constraint Jacobian {nnz} nonzeros ({100.0 * nnz / max(1, self.n_variables * self.n_constraints):.3f}% dense)")
