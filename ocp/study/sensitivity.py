"""Exact sensitivities of an optimum with respect to NLP parameters.

At a converged point ``w*(p)`` of ``min f(w, p) s.t. lbg ≤ g(w, p) ≤ ubg, lbw ≤ w ≤ ubw``,
with CasADi's Lagrangian ``L = f + λ_gᵀ g + λ_wᵀ w``:

* **objective** (envelope theorem): ``df*/dp = ∂L/∂p = ∂f/∂p + λ_gᵀ ∂g/∂p`` (bounds on ``w``
  are numbers, so they do not depend on ``p``); no linear solve. With a held start
  (ocp/problem/start.py) the first grid point is fixed at the pre-solve's optimum, which does
  depend on ``p``: its derivative ``dw₀/dp`` (the pre-solve's own parametric sensitivity) is
  chained in, ``- λ_w₀ᵀ dw₀/dp`` here and as known moves of those variables below.
* **any expression** ``m(w, p)`` (parametric NLP sensitivity, Fiacco 1976, in the
  interior-point form of sIPOPT, Pirnay et al. 2012): differentiate the primal-dual optimality
  conditions of Ipopt's barrier problem at the solution,

      [ H + Σ_w   Jᵀ  ] [dw/dp]     [ ∇²_wp L ]
      [ J         −D  ] [dλ/dp] = − [ ∂g/∂p   ]

  with H the Hessian of the Lagrangian, J the constraint Jacobian, Σ_w = |λ_w|/s_w for the
  variable bounds and D = s_g/|λ_g| for inequality rows (0 for equalities), s the distance
  from the bound the multiplier's sign points to (:func:`barrier_weights`). No active set is
  guessed: an active bound (large λ, tiny s) fixes its variable, an inactive row (tiny λ) drops
  out, and a weakly active one (λ and s both small, where the derivative depends on the
  direction) keeps its barrier weight — the same smoothing that re-solves at the same
  tolerance see. Rows and variables clearly at either end (weights beyond
  :data:`DECIDED`) are removed exactly. Then ``dm/dp = ∂m/∂w dw/dp + ∂m/∂p``; one sparse LU
  factorization serves every parameter and expression.

Every derivative is CasADi AD of the NLP's own expressions; the Hessian and Jacobian are the
solver's (per-point derivatives when the problem uses them). Dependent active constraints get
Ipopt's remedy (a small −δ·I with iterative refinement); a matrix that stays singular is
reported, never papered over. The problem's ``solver.tolerance`` bounds the accuracy: verify
against re-solves at tight tolerance (tests/integration/test_study.py does).
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..errors import InputError

#: names of expressions besides outputs: the objective, the final time, a goal's weighted value
SPECIAL = ("objective", "final_time")
_ENDPOINT = re.compile(r"(.+)@(initial|final)")


def check_name(problem, name: str, where: str = "sensitivities") -> None:
    """An input error unless `name` is a study ``sensitivities`` entry of `problem`:
    ``objective``, ``final_time`` (s), ``goals.<goal>`` (a cost goal's weighted value) or
    ``<output>@initial|final`` (a scalar model output, ``name[i]`` for one component, at the
    first or last grid point; SI units)."""
    if name in SPECIAL:
        return
    if name.startswith("goals."):
        costs = [g.name for g in problem.goals if g.mode != "constraint"]
        if name[len("goals."):] not in costs:
            raise InputError(where, f"'{name}': no cost goal '{name[len('goals.'):]}'; cost goals: {', '.join(costs)}")
        return
    m = _ENDPOINT.fullmatch(name)
    if m is None:
        raise InputError(where, f"'{name}': expected objective, final_time, goals.<goal> or <output>@initial|final "
                                "(e.g. com_apex_height@final)")
    try:
        fn = problem.model.output(m.group(1))
    except KeyError as exc:
        raise InputError(where, f"'{name}': {str(exc).strip(chr(34) + chr(39))}") from None
    if fn.size1_out(0) * fn.size2_out(0) != 1:
        raise InputError(where, f"'{name}': output '{m.group(1)}' has {fn.size1_out(0)} components; pick one with [i]")


def expression(run, name: str, where: str = "sensitivities") -> ca.MX:
    """The scalar expression of the NLP's ``(w, p)`` that a ``sensitivities`` entry names
    (:func:`check_name`)."""
    nlp = run.nlp
    if nlp.grid is None:
        raise InputError(where, "sensitivities need a single-phase problem")
    check_name(run.problem, name, where)
    if name == "objective":
        return nlp.f
    if name == "final_time":
        lay = nlp.layout
        if lay.tf_index is None:
            return ca.MX(float(run.problem.spec.final_time[0]))
        return nlp.w[lay.tf_index] * float(lay.scale[lay.tf_index])
    if name.startswith("goals."):
        return nlp.objective_terms(nlp.w, nlp.p)[nlp.goal_names.index(name[len("goals."):])]
    m = _ENDPOINT.fullmatch(name)
    X, Z, U, P = nlp.grid(nlp.w, nlp.p)
    k = 0 if m.group(2) == "initial" else X.shape[1] - 1
    return run.problem.model.output(m.group(1))(X[:, k], Z[:, k], U[:, k], P)


@dataclass(frozen=True)
class Sensitivity:
    """The values of the expressions at the optimum and their derivatives d/dp_j for the chosen
    parameters; ``error`` says why derivatives are missing (NaN)."""

    values: dict[str, float]
    derivatives: dict[str, np.ndarray]  # name -> (n_chosen,)
    n_active_bounds: int = 0
    n_active_constraints: int = 0
    error: str | None = None
    #: the primal and constraint-multiplier derivatives (n_w × n_chosen, n_g × n_chosen), for a
    #: first-order predictor of a neighbouring optimum; None with an error
    dw: np.ndarray | None = None
    dlam_g: np.ndarray | None = None


#: barrier weights beyond which a bound or row counts as decided: Σ_w above it fixes the
#: variable, a row's D = 1/Σ_g above it drops the row. With μ_i = λ_i s_i, Σ_i > K² means
#: λ_i > K √μ_i: the multiplier is K times larger than at a degenerate row (λ ≈ s ≈ √μ). K =
#: 100 pins predictive walking's final time at its bound (λ = 0.155, s = 1.2e-5 at tolerance
#: 1e-4: a barrier weight alone left it a derivative of −4.7 s/(m/s)), and leaves the squat
#: jump's weakly active rows at tolerance 1e-10 (λ ≈ s) to their barrier weights.
DECIDED = 1e4


def barrier_weights(value, lower, upper, lam) -> np.ndarray:
    """|λ|/s per row: s the distance from the bound that λ's sign points to (CasADi: λ > 0 the
    upper bound, λ < 0 the lower); inf for an equality (lower = upper), 0 where λ = 0. At an
    interior-point optimum λ·s ≈ μ: large for an active row, tiny for an inactive one."""
    value, lower, upper, lam = (np.asarray(a, float) for a in (value, lower, upper, lam))
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(lam > 0, upper - value, value - lower)
        out = np.where(lam == 0, 0.0, np.abs(lam) / np.maximum(s, 1e-300))
    return np.where(lower == upper, np.inf, out)


class Sensitivities:
    """The derivative Functions of one run's NLP, built once and evaluated at many optima."""

    def __init__(self, run, names: list[str], where: str = "sensitivities"):
        self.run, self.names = run, list(names)
        nlp = run.nlp
        if nlp.bounds_of is not None and nlp.bounds_jacobian is None and self.names:
            raise InputError(where, "sensitivities of a multi-phase problem with a held start (start: held) are "
                                    "not supported: the pre-solve's derivative is chained into single-phase "
                                    "problems only")
        exprs = [expression(run, n, where) for n in self.names]
        w, p = nlp.w, nlp.p
        lam = ca.MX.sym("lam_g", nlp.g.numel())
        lag = nlp.f + ca.dot(lam, nlp.g)
        m = ca.vertcat(*exprs) if exprs else ca.MX(0, 1)
        self._values = ca.Function("sens_values", [w, p], [m])
        self._partials = ca.Function("sens_partials", [w, p, lam],
                                     [ca.jacobian(ca.gradient(lag, w), p), ca.jacobian(nlp.g, p),
                                      ca.jacobian(nlp.f, p), ca.jacobian(m, w), ca.jacobian(m, p)])

    @functools.cached_property
    def _second_order(self):
        """(w, p, lam_g) -> (Hessian of the Lagrangian (upper triangle or full), Jacobian of g)."""
        solver, nlp = self.run.solver, self.run.nlp
        if solver.settings.derivatives == "per_point":
            d = solver._per_point_derivatives
            return lambda w, p, lam: (d["hess_lag"](w, p, 1.0, lam), d["jac_g"](w, p)[1])
        lam = ca.MX.sym("lam_g", nlp.g.numel())
        H = ca.hessian(nlp.f + ca.dot(lam, nlp.g), nlp.w)[0]
        return ca.Function("sens_kkt", [nlp.w, nlp.p, lam], [ca.triu(H), ca.jacobian(nlp.g, nlp.w)])

    def at(self, sol, p: np.ndarray, chosen: list[int], primal: bool = False) -> Sensitivity:
        """Values and derivatives with respect to ``p[chosen]`` at the solution `sol` (a
        converged :class:`~ocp.trajectory.Solution` of this run at parameters `p`). The KKT
        system is solved only when an expression other than the objective needs it, or for
        ``dw``/``dlam_g`` (`primal`)."""
        nlp = self.run.nlp
        w, lam_w, lam_g = (np.asarray(a, float).ravel() for a in (sol.w, sol.lam_w, sol.lam_g))
        values = dict(zip(self.names, np.array(self._values(w, p)).ravel().tolist()))
        L_wp, g_p, f_p, m_w, m_p = (_sparse(a) for a in self._partials(w, p, lam_g))
        cols = list(chosen)
        L_wp, g_p, f_p, m_p = (a.tocsc()[:, cols] for a in (L_wp, g_p, f_p, m_p))
        out = {n: np.full(len(cols), np.nan) for n in self.names}
        envelope = np.asarray(f_p.todense()).ravel() + np.asarray(g_p.T @ lam_g).ravel()
        if not cols:
            return Sensitivity(values, out)
        held_idx, held_dw = np.zeros(0, int), np.zeros((0, len(cols)))
        if nlp.bounds_jacobian is not None:  # a held start: its fixed variables move with p
            held_idx, held_dw = nlp.bounds_jacobian(p)
            held_dw = held_dw[:, cols]
            envelope = envelope - lam_w[held_idx] @ held_dw  # d f*/d(bound) = -λ_w at a fixed variable
        if not primal and all(n == "objective" for n in self.names):  # the envelope theorem suffices
            return Sensitivity(values, {**out, "objective": envelope} if self.names else out)
        g_val = np.array(nlp._g_function(w, p)).ravel()
        sig_w = barrier_weights(w, *nlp.bounds(p), lam_w)
        sig_g = barrier_weights(g_val, nlp.lbg, nlp.ubg, lam_g)
        H, J = (_sparse(a) for a in self._second_order(w, p, lam_g))
        if (sps.triu(H) != H).nnz == 0:  # upper triangle: mirror it
            H = H + sps.triu(H, 1).T
        free, rows = np.flatnonzero(sig_w <= DECIDED), np.flatnonzero(sig_g >= 1.0 / DECIDED)
        J_AF = J.tocsr()[rows][:, free]
        J_AF.eliminate_zeros()
        # an equality on fixed variables only (e.g. left = right excitation, both at their
        # bound) holds by dw = 0 on them: drop it, or the KKT matrix has a zero row
        live = (np.diff(J_AF.indptr) > 0) | np.isfinite(sig_g[rows])
        rows, J_AF = rows[live], J_AF[live]
        info = dict(n_active_bounds=int(nlp.n_variables - free.size), n_active_constraints=int(rows.size))
        with np.errstate(divide="ignore"):
            D = np.where(np.isfinite(sig_g[rows]), 1.0 / sig_g[rows], 0.0)
        H_FF = H.tocsr()[free][:, free] + sps.diags(sig_w[free])
        rhs = -sps.vstack([L_wp.tocsr()[free], g_p.tocsr()[rows]]).toarray()
        if held_idx.size:  # the held start's fixed variables move by held_dw: their effect on the rest
            rhs -= np.vstack([H.tocsr()[free][:, held_idx] @ held_dw, J.tocsr()[rows][:, held_idx] @ held_dw])
        sol_kkt, note = _solve_kkt(H_FF, J_AF, D, rhs)
        if sol_kkt is None:
            return Sensitivity(values, {**out, "objective": envelope} if "objective" in out else out,
                               error=note, **info)
        dw = np.zeros((nlp.n_variables, len(cols)))
        dw[free] = sol_kkt[:free.size]
        dw[held_idx] = held_dw
        dlam = np.zeros((nlp.n_constraints, len(cols)))
        dlam[rows] = sol_kkt[free.size:]
        dm = m_w @ dw + m_p.toarray()
        for k, n in enumerate(self.names):
            out[n] = envelope if n == "objective" else np.asarray(dm[k]).ravel()
        return Sensitivity(values, out, **info, dw=dw, dlam_g=dlam)


#: the constraint block's regularization −δ·I (relative to the largest KKT entry) tried when the
#: active constraints are linearly dependent, as Ipopt does (its δ_c)
REGULARIZATION = 1e-10
#: iterative-refinement steps after a regularized solve
REFINEMENTS = 5
#: largest relative residual of the KKT solve accepted as a solution
KKT_RESIDUAL = 1e-6


def _solve_kkt(H_FF, J_AF, D, rhs):
    """(solution, None), or (None, why) when the KKT system has no reliable solution. Dependent
    active constraints (a singular matrix) get Ipopt's remedy, a small −δ·I on the constraint
    block; the result is accepted only if it solves the unregularized system."""
    K = sps.bmat([[H_FF, J_AF.T], [J_AF, -sps.diags(D)]], format="csc")
    scale = max(1.0, np.linalg.norm(rhs))
    try:
        x = spla.splu(K).solve(rhs)
    except RuntimeError:
        x = None
    if x is None or not np.all(np.isfinite(x)) or np.linalg.norm(K @ x - rhs) > KKT_RESIDUAL * scale:
        n_c = J_AF.shape[0]
        delta = REGULARIZATION * max(abs(K).max(), 1.0)
        reg = sps.block_diag([sps.csc_matrix(H_FF.shape), -delta * sps.eye(n_c)], format="csc")
        try:
            lu = spla.splu(K + reg)
        except RuntimeError as exc:
            return None, f"KKT matrix singular, also regularized ({exc})"
        x = lu.solve(rhs)
        for _ in range(REFINEMENTS):  # iterative refinement towards the unregularized system
            x = x + lu.solve(rhs - K @ x)
        residual = np.linalg.norm(K @ x - rhs) / scale
        if not np.all(np.isfinite(x)) or residual > KKT_RESIDUAL:
            return None, f"KKT matrix singular (regularized solve leaves relative residual {residual:.1e})"
    return x, None


def _sparse(a) -> sps.csc_matrix:
    """A CasADi DM as a scipy sparse matrix (its structural zeros kept out)."""
    dm = ca.DM(a)
    sp = dm.sparsity()
    rows, colind = np.array(sp.row()), np.array(sp.colind())
    return sps.csc_matrix((np.array(dm.nonzeros()), rows, colind), shape=dm.shape)


__all__ = ["SPECIAL", "Sensitivities", "Sensitivity", "barrier_weights", "check_name", "expression"]
