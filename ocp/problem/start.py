"""Held starts: a problem's initial state as a static equilibrium (``start: {type: held}``).

A person holding a squat is at rest and in full static equilibrium, with the smallest muscle
activity that holds the pose, not co-contracting (``../shared/DECISIONS.md``, jumps). A problem
with ``start: {type: held}`` first solves a small static problem at one grid point, with the
problem's own model:

* variables: the states, controls and algebraics of one point, within the problem's
  ``variables.*.initial`` intervals where given (the pose: fixed angles, and the freedom the
  pose has, e.g. pelvis height and tilt, ankle angle) and their bounds otherwise; every
  coordinate speed 0;
* constraints: every state derivative 0 (speeds, accelerations, activation rates, so
  excitation = activation, tendon-force rates, so tendons are in equilibrium), the model's
  algebraic residuals and point constraints, the problem's ``path`` and ``initial``
  constraints, and ``start.constraints`` (same syntax as ``constraints:``, e.g. feet flat);
* objective: Σ a² over muscle activations and the controls of torque actuators, plus
  ``1e-6`` Σ x² of the adjustable pose (scaled by its interval), which makes the minimiser unique.

That state and those controls are then the fixed initial point of the problem (its
``initial`` intervals collapse to them). A pose that cannot be held (no equilibrium within the
intervals, e.g. the centre of mass outside the feet) is an input error naming ``start``.

The pre-solve uses the NLP parameters' values of the solve (:meth:`HeldStart.solve`), so a study
that sweeps a model parameter holds each point's pose with that point's model.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model.contact import place_on_ground
from .spec import StartSpec

#: Constraint violation (SI units) below which the pre-solve's equilibrium counts as held.
HELD_TOLERANCE = 1e-7
#: Weight of the pose regularisation (per interval-scaled coordinate, squared).
POSE_WEIGHT = 1e-6


@dataclass(frozen=True)
class HeldPoint:
    """A solved held start: values by variable name, the objective, Ipopt's status."""

    values: dict[str, float]
    objective: float
    status: str
    iterations: int
    w: np.ndarray = None       # the pre-solve's solution and multipliers (its variable order)
    lam_x: np.ndarray = None
    lam_g: np.ndarray = None


class HeldStart:
    """The pre-solve of a problem with ``start: {type: held}`` (module docstring).

    Built once per problem (one small Ipopt solver); :meth:`solve` for given model parameters
    (cached), used by the NLP's bounds (``ocp.transcription.base._held_bounds``).
    """

    def __init__(self, problem, spec: StartSpec, constraints=()):
        model, infos = problem.model, problem.infos
        self.problem, self.spec = problem, spec
        self.x_names, self.u_names = list(model.state_names), list(model.control_names)
        self.z_names = list(model.algebraic_names)
        names = [*self.x_names, *self.u_names, *self.z_names]
        nx, nu, nz = len(self.x_names), len(self.u_names), len(self.z_names)
        w = ca.SX.sym("w", nx + nu + nz)
        x, u, z = w[:nx], w[nx:nx + nu], w[nx + nu:]
        P = ca.SX.sym("P", len(model.parameters))
        lb, ub = np.zeros(len(names)), np.zeros(len(names))
        for i, n in enumerate(names):
            info = infos[n]
            lo, hi = info.initial if info.initial is not None and i < nx else info.bounds
            if n.startswith("/qdot/"):
                lo, hi = 0.0, 0.0
            lb[i], ub[i] = lo, hi
        self.lb, self.ub = lb, ub
        g, lg, ug, labels = [], [], [], []

        def add(expr, lo, hi, label):
            expr = ca.vec(expr)
            g.append(expr)
            lg.append(np.broadcast_to(lo, (expr.numel(),)).astype(float))
            ug.append(np.broadcast_to(hi, (expr.numel(),)).astype(float))
            labels.extend(f"{label} [{k}]" for k in range(expr.numel()))

        xdot = model.dynamics(x, z, u, P)
        # every state derivative 0, except a clock's (it always runs) and the coordinates' (their
        # derivatives are the speeds, fixed at 0 by the bounds: repeating that would make the
        # constraint Jacobian rank deficient)
        moving = [i for i, n in enumerate(self.x_names) if n != "/time" and not n.startswith("/q/")]
        add(xdot[moving], 0.0, 0.0, "state derivatives")
        if model.residual.numel_out(0):
            add(model.residual(x, z, u, P), 0.0, 0.0, "dynamics residuals")
        for c in (*getattr(model, "path_constraints", ()), *getattr(model, "initial_constraints", ())):
            add(c.fn(x, z, u, P), c.lower, c.upper, c.label)
        for c in (*problem.constraints, *constraints):
            if c.at in ("path", "initial"):
                add(c.output(x, z, u, P), c.bounds[0], c.bounds[1], c.where)
        self.labels = labels
        effort = [nx + i for i, n in enumerate(self.u_names)  # torque-actuator controls
                  if not n.endswith(("/excitation", "/tendon_force_derivative"))]
        effort += [i for i, n in enumerate(self.x_names) if n.endswith("/activation")]
        span = np.where(np.isfinite(lb) & np.isfinite(ub) & (ub > lb), ub - lb, 1.0)
        pose = [i for i, n in enumerate(self.x_names) if n.startswith("/q/") and ub[i] > lb[i]]
        mid = _midpoints(lb, ub, 0.0)
        f = ca.sumsqr(w[effort]) + POSE_WEIGHT * ca.sumsqr((w[pose] - mid[pose]) / span[pose]) if pose else \
            ca.sumsqr(w[effort])
        nlp = {"x": w, "p": P, "f": f, "g": ca.vertcat(*g)}
        lam = ca.SX.sym("lam", nlp["g"].numel())
        lag = f + ca.dot(lam, nlp["g"])
        self._kkt = ca.Function("held_kkt", [w, P, lam], [ca.hessian(lag, w)[0], ca.jacobian(nlp["g"], w),
                                                         ca.jacobian(ca.gradient(lag, w), P),
                                                         ca.jacobian(nlp["g"], P)])
        opts = {"ipopt": {"print_level": 0, "tol": 1e-10, "constr_viol_tol": 1e-10, "max_iter": 1000,
                          "acceptable_tol": 1e-9, "sb": "yes"}, "print_time": False, "error_on_fail": False}
        self.solver = ca.nlpsol("held_start", "ipopt", nlp, opts)
        self.lbg, self.ubg = np.concatenate(lg), np.concatenate(ug)
        self.violation = ca.Function("violation", [w, P], [ca.vertcat(*g)])
        self.names = names
        self._cache: dict[tuple, HeldPoint] = {}

    def guess(self) -> np.ndarray:
        """Interval midpoints (the model's own guess where it has one), the feet on the ground
        as the problem's ``guess.ground_contact`` says."""
        model = self.problem.model
        w0 = _midpoints(self.lb, self.ub, np.clip(0.0, self.lb, self.ub))
        for i, n in enumerate(self.names):
            d = model.default_guess(n)
            if d is not None and self.lb[i] <= d <= self.ub[i]:
                w0[i] = d
        g = self.problem.spec.guess
        if "ground_contact" in g:
            X = w0[:len(self.x_names), None].copy()
            place_on_ground(model.skeleton, self.x_names, X, g["ground_contact"])
            w0[:len(self.x_names)] = X[:, 0]
        return np.clip(w0, self.lb, self.ub)

    def solve(self, P: np.ndarray) -> HeldPoint:
        """The held point for model parameter values ``P`` (the model's parameter vector, SI)."""
        key = tuple(np.asarray(P, float).ravel().tolist())
        if key not in self._cache:
            # from the nearest point solved before (a study's neighbour), else the generic guess
            near = min(self._cache.items(), key=lambda kv: np.linalg.norm(np.subtract(kv[0], key)), default=None)
            x0 = near[1].w if near is not None else self.guess()
            sol = self.solver(x0=x0, lbx=self.lb, ubx=self.ub, lbg=self.lbg, ubg=self.ubg, p=P)
            w = np.array(sol["x"]).ravel()
            g = np.array(self.violation(w, P)).ravel()
            excess = np.maximum(self.lbg - g, g - self.ubg)
            stats = self.solver.stats()
            if not stats.get("success", False) or excess.max(initial=0.0) > HELD_TOLERANCE:
                worst = np.argsort(-excess)[:3]
                detail = "; ".join(f"{self.labels[k]} off by {excess[k]:.3g}" for k in worst if excess[k] > 0)
                raise InputError(self.spec.where, "the pose cannot be held: no static equilibrium within the "
                                 f"variables' initial intervals and bounds (Ipopt: {stats.get('return_status')}"
                                 f"{'; ' + detail if detail else ''}); widen the adjustable intervals, or move "
                                 "the pose so that the centre of mass lies over the feet")
            self._cache[key] = HeldPoint(dict(zip(self.names, map(float, w))), float(sol["f"]),
                                         str(stats.get("return_status")), int(stats.get("iter_count", -1)),
                                         w, np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel())
        return self._cache[key]

    def jacobian(self, P: np.ndarray) -> np.ndarray:
        """d(held values)/dP (n_variables × n_P, the pre-solve's variable order, SI): parametric
        sensitivity of the pre-solve's optimum (Fiacco), with its active set read from the
        solution: variables whose bound multiplier exceeds their distance to that bound (or fixed)
        and constraint rows likewise (and equalities) are held; the KKT system on the rest,

            [H_FF  J_AFᵀ] [dw_F]     [∇²_wP L_F]
            [J_AF  0    ] [dλ_A] = − [∂g_A/∂P  ],

        is solved in the least-squares sense (dependent rows, e.g. an equality on fixed
        variables only, drop out); its residual is checked."""
        P = np.asarray(P, float).ravel()
        held = self.solve(P)
        w, lx, lg = held.w, held.lam_x, held.lam_g
        H, J, L_wP, g_P = (np.asarray(ca.DM(a)) for a in self._kkt(w, P, lg))
        g = np.array(self.violation(w, P)).ravel()

        def at_bound(value, lower, upper, lam):  # the multiplier exceeds the distance to its bound
            with np.errstate(invalid="ignore"):
                s = np.where(lam > 0, upper - value, value - lower)
            return (lower == upper) | ((lam != 0) & (np.abs(lam) > np.abs(s)))
        fixed_w = at_bound(w, self.lb, self.ub, lx)
        active = at_bound(g, self.lbg, self.ubg, lg)
        F = np.flatnonzero(~fixed_w)
        A = np.flatnonzero(active)
        A = A[np.abs(J[np.ix_(A, F)]).max(axis=1, initial=0.0) > 0]  # rows on held variables only hold anyway
        K = np.block([[H[np.ix_(F, F)], J[np.ix_(A, F)].T], [J[np.ix_(A, F)], np.zeros((A.size, A.size))]])
        rhs = -np.vstack([L_wP[F], g_P[A]])
        d = 1.0 / np.sqrt(np.maximum(np.abs(K).max(axis=1), 1e-300))  # symmetric equilibration
        Ks = d[:, None] * K * d[None, :]
        try:
            sol = d[:, None] * np.linalg.solve(Ks, d[:, None] * rhs)
        except np.linalg.LinAlgError:
            sol = np.full_like(rhs, np.nan)
        residual = np.linalg.norm(K @ sol - rhs) / max(1.0, np.linalg.norm(rhs))
        if not residual <= 1e-8:  # dependent active rows: least squares
            sol = d[:, None] * np.linalg.lstsq(Ks, d[:, None] * rhs, rcond=1e-15)[0]
            residual = np.linalg.norm(K @ sol - rhs) / max(1.0, np.linalg.norm(rhs))
        if residual > 1e-6:
            raise RuntimeError(f"held start: the pre-solve's KKT system has no solution (residual {residual:.1e})")
        out = np.zeros((len(self.names), P.size))
        out[F] = sol[:F.size]
        return out


def _midpoints(lb: np.ndarray, ub: np.ndarray, fill) -> np.ndarray:
    """Midpoints of the intervals [lb, ub] where both ends are finite, `fill` elsewhere."""
    finite = np.isfinite(lb) & np.isfinite(ub)
    return np.where(finite, 0.5 * (np.where(finite, lb, 0) + np.where(finite, ub, 0)), fill)


def with_held_initial(infos: dict, held: HeldPoint, names) -> dict:
    """``infos`` with the initial intervals of `names` collapsed to the held values."""
    out = dict(infos)
    for n in names:
        out[n] = dataclasses.replace(infos[n], initial=(held.values[n], held.values[n]))
    return out
