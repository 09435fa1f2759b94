"""Transcription: a :class:`~ocp.problem.problem.Problem` → a frozen :class:`~ocp.nlp.NLP`.

Everything but the scheme's four constants lives here: variables and their scaling,
bounds (simple bounds in lbw/ubw, never in g), defects, algebraic residuals, path and
endpoint constraints, and goals. Per-point physics is one CasADi Function evaluated over
the whole grid with ``Function.map`` (no per-node inlining).
"""
from __future__ import annotations

import functools
import time

import casadi as ca
import numpy as np

from ..nlp import NLP, GridCall, VarLayout
from ..problem.problem import nominal_parameters
from .schemes import Scheme


#: memory an NLP takes to build and solve, per variable (bytes): peak RSS of the 2D squat jump
#: (18 muscles, Hermite–Simpson) grew by 10 kB per variable from 30 to 120 intervals (5 Ipopt
#: iterations; 0.25 GB at 30); with a margin for models with denser Jacobians
BYTES_PER_VARIABLE = 16 * 1024


def available_memory() -> int:
    """Bytes of memory available to a new allocation (psutil where installed, else the free
    physical pages)."""
    try:
        import psutil

        return int(psutil.virtual_memory().available)
    except ImportError:
        import os

        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def check_memory(n_variables: int, n_intervals: int, where: str) -> None:
    """An input error, before anything is allocated, when an NLP of `n_variables` would need
    more memory (:data:`BYTES_PER_VARIABLE` each) than the machine has available."""
    from ..errors import InputError

    need, have = n_variables * BYTES_PER_VARIABLE, available_memory()
    if need > have:
        raise InputError(where, f"{n_intervals} mesh intervals make an NLP of {n_variables:,} variables, which "
                                f"would need about {need / 2**30:,.1f} GiB of memory to build and solve "
                                f"({BYTES_PER_VARIABLE // 1024} kB per variable); {have / 2**30:.1f} GiB are "
                                f"available: use fewer intervals")


def mesh_boundaries(n_intervals: int, density=()) -> np.ndarray:
    """Normalized mesh-interval boundaries (n_intervals + 1, from 0 to 1). Uniform without
    `density`; else ``density`` is ((start fraction, weight), ...), a piecewise-constant density
    of intervals over the normalized time (first start 0): boundary k sits where the integral of
    the density reaches k / n_intervals of its total."""
    if not density:
        return np.linspace(0.0, 1.0, n_intervals + 1)
    starts = np.array([d[0] for d in density] + [1.0], float)
    weights = np.array([d[1] for d in density], float)
    cumulative = np.concatenate([[0.0], np.cumsum(weights * np.diff(starts))])
    return np.interp(np.linspace(0.0, cumulative[-1], n_intervals + 1), cumulative, starts)


class Transcription:
    """Direct collocation of a single-phase problem on a mesh of `n_intervals` intervals,
    uniform unless `boundaries` (normalized, :func:`mesh_boundaries`) are given."""

    def __init__(self, problem, scheme: Scheme, n_intervals: int, n_threads: int = 1,
                 boundaries: np.ndarray | None = None):
        self.problem = problem
        self.scheme = scheme
        self.n_intervals = n_intervals
        self.n_threads = n_threads
        self.boundaries = None if boundaries is None else np.asarray(boundaries, float)

    @property
    def uniform(self) -> bool:
        return self.boundaries is None

    # ------------------------------------------------------------------ grid
    @property
    def n_points(self) -> int:
        return 1 + self.n_intervals * self.scheme.points_per_interval

    def grid_fractions(self) -> np.ndarray:
        """Normalized grid point times in [0, 1]."""
        m, N, b = self.scheme.points_per_interval, self.n_intervals, self.boundaries
        frac = np.zeros(self.n_points)
        for k in range(N):
            frac[1 + k * m: 1 + (k + 1) * m] = ((k + self.scheme.tau[1:]) / N if self.uniform
                                                 else b[k] + self.scheme.tau[1:] * (b[k + 1] - b[k]))
        return frac

    def quadrature_weights(self) -> np.ndarray:
        """w_i with ∫_t0^tf g dt ≈ (tf − t0) Σ_i w_i g_i over the grid points."""
        m, N, w, b = self.scheme.points_per_interval, self.n_intervals, self.scheme.w, self.boundaries
        q = np.zeros(self.n_points)
        for k in range(N):
            q[k * m: k * m + m + 1] += w / N if self.uniform else w * (b[k + 1] - b[k])
        return q

    # ------------------------------------------------------------------ build
    def build(self) -> NLP:
        t_start = time.perf_counter()
        pb, model, sch = self.problem, self.problem.model, self.scheme
        spec = pb.spec
        nx, nu, nz = len(model.state_names), len(model.control_names), len(model.algebraic_names)
        npts = self.n_points
        nup = npts if sch.initial_point_controls else npts - 1
        free_tf = spec.free_final_time
        params = list(getattr(model, "parameters", []))
        design = [i for i, par in enumerate(params) if par.optimized]
        fixed = [i for i, par in enumerate(params) if not par.optimized]
        n_w = nx * npts + (nu + nz) * nup + (1 if free_tf else 0) + len(design)
        check_memory(n_w, self.n_intervals, f"{spec.file}: mesh.intervals")
        infos = pb.infos

        def column(names, attr):
            return np.array([getattr(infos[n], attr) for n in names], dtype=float)

        sx, su, sz = column(model.state_names, "scale"), column(model.control_names, "scale"), \
            column(model.algebraic_names, "scale")
        tf_scale = max(abs(spec.final_time[1]), 1e-3) if free_tf else 1.0
        p_scale = [max(abs(params[i].bounds[0]), abs(params[i].bounds[1]), 1e-12)
                   if np.all(np.isfinite(params[i].bounds)) else 1.0 for i in design]
        scale = np.concatenate([np.tile(sx, npts), np.tile(su, nup), np.tile(sz, nup), [tf_scale] * free_tf, p_scale])
        n_base = nx * npts + (nu + nz) * nup
        layout = VarLayout(tuple(model.state_names), tuple(model.control_names), tuple(model.algebraic_names),
                           npts, nup, n_base if free_tf else None, n_w, scale,
                           tuple(params[i].name for i in design), n_base + free_tf)

        w = ca.MX.sym("w", n_w)
        ws = w * ca.DM(scale)  # physical values
        X = ca.reshape(ws[layout.x_slice], nx, npts)
        U = ca.reshape(ws[layout.u_slice], nu, nup) if nu else ca.MX(0, nup)
        Z = ca.reshape(ws[layout.z_slice], nz, nup) if nz else ca.MX(0, nup)
        if not sch.initial_point_controls:  # Radau: point 0 uses the first collocation point's u, z
            U = ca.horzcat(U[:, 0], U)
            Z = ca.horzcat(Z[:, 0], Z)
        t0 = spec.initial_time
        tf = ws[layout.tf_index] if free_tf else spec.final_time[0]
        duration = tf - t0
        p_nlp = ca.MX.sym("p", len(fixed))
        P = ca.MX.zeros(len(params), 1)
        for k, i in enumerate(design):
            P[i] = ws[layout.param_offset + k]
        for k, i in enumerate(fixed):
            P[i] = p_nlp[k]

        # bounds on w (physical, then scaled)
        lb, ub = np.zeros(n_w), np.zeros(n_w)
        for names, sl, n_cols in ((model.state_names, layout.x_slice, npts),
                                  (model.control_names, layout.u_slice, nup),
                                  (model.algebraic_names, layout.z_slice, nup)):
            if not names:
                continue
            lo = np.tile([infos[n].bounds[0] for n in names], (n_cols, 1)).T
            hi = np.tile([infos[n].bounds[1] for n in names], (n_cols, 1)).T
            for i, n in enumerate(names):  # initial/final bounds on the first/last column
                for attr, col in (("initial", 0), ("final", -1)):
                    b = getattr(infos[n], attr)
                    if b is not None:
                        lo[i, col], hi[i, col] = b
            lb[sl], ub[sl] = lo.T.ravel(), hi.T.ravel()
        if free_tf:
            lb[layout.tf_index], ub[layout.tf_index] = spec.final_time
        for k, i in enumerate(design):
            lb[layout.param_offset + k], ub[layout.param_offset + k] = params[i].bounds
        lb, ub = lb / scale, ub / scale

        g, lbg, ubg, labels = [], [], [], []

        blocks: dict[str, slice] = {}  # named slices of g

        def add(expr, lo, hi, label, block):
            expr = ca.vec(expr)
            n = expr.numel()
            if n == 0:
                return
            start = len(labels)
            blocks[block] = slice(blocks[block].start if block in blocks else start, start + n)
            g.append(expr)
            lbg.append(np.broadcast_to(lo, (n,)).astype(float))
            ubg.append(np.broadcast_to(hi, (n,)).astype(float))
            labels.extend(label(i) for i in range(n))

        # dynamics over the grid
        Pm = ca.repmat(P, 1, npts)
        grid_calls = []  # every per-point Function mapped over the grid (ocp.derivatives)
        grid = (X, Z, U, Pm)

        def on_grid(fn, *extra):
            """`fn` at every grid point: (n_out × n_points), recorded in ``NLP.grid_calls``."""
            out = fn.map(npts, "thread", self.n_threads)(*grid, *extra)
            grid_calls.append(GridCall(fn, extra, out, grid))
            return out

        F = on_grid(model.dynamics)
        m, N = sch.points_per_interval, self.n_intervals
        # interval lengths (s): a number, or a row over the intervals on a non-uniform mesh
        h = duration / N if self.uniform else ca.repmat(duration * ca.DM(np.diff(self.boundaries)).T, F.shape[0], 1)
        D = []
        for i in range(m):
            acc = 0
            for j in range(m + 1):
                cols = slice(j, j + (N - 1) * m + 1, m)
                if sch.A[j, i]:
                    acc = acc + sch.A[j, i] * X[:, cols]
                if sch.B[j, i]:
                    acc = acc - h * sch.B[j, i] * F[:, cols]
            D.append(acc / ca.repmat(ca.DM(sx), 1, N))
        defects = ca.vertcat(*D)  # rows: (defect i, state) ; columns: intervals
        file = spec.file
        add(defects, 0.0, 0.0, lambda r, nx=nx, m=m: f"{file}: dynamics defect {r % (nx * m) // nx} of "
                                                      f"'{model.state_names[r % nx]}' @ interval {r // (nx * m)}",
            "dynamics defects")
        first = 0 if sch.initial_point_controls else 1
        if model.residual.numel_out(0):
            R = on_grid(model.residual)[:, first:]
            nr = R.shape[0]
            rn = getattr(model, "residual_names", None) or [f"dynamics residual {i}" for i in range(nr)]
            add(R, 0.0, 0.0, lambda r, nr=nr, rn=rn: f"{file}: {rn[r % nr]} @ point {r // nr + first}",
                "dynamics residuals")
        for c in getattr(model, "path_constraints", ()):
            V = on_grid(c.fn)[:, first:]
            nv = V.shape[0]
            add(V, c.lower, c.upper, lambda r, c=c, nv=nv: f"{file}: {c.label} @ point {r // nv + first}", c.label)
        for c in getattr(model, "initial_constraints", ()):
            add(c.fn(X[:, 0], Z[:, 0], U[:, 0], P), c.lower, c.upper, lambda r, c=c: f"{file}: {c.label} @ point 0",
                c.label)
        for c in pb.constraints:
            if c.at == "path":
                V = on_grid(c.output)[:, first:]
                nv = V.shape[0]
                add(V, c.bounds[0], c.bounds[1], lambda r, c=c, nv=nv: f"{c.where} @ point {r // nv + first}",
                    f"constraints.{c.name}")
            else:
                k = 0 if c.at == "initial" else npts - 1
                add(c.output(X[:, k], Z[:, k], U[:, k], P), c.bounds[0], c.bounds[1], lambda r, c=c: f"{c.where}",
                    f"constraints.{c.name}")

        # goals
        quad = ca.DM(self.quadrature_weights())

        def at_point(k):
            return lambda fn: fn(X[:, k], Z[:, k], U[:, k], P)

        terms = []
        for goal in pb.goals:
            value = 0
            if goal.integrand is not None:
                extra = []
                if goal.reference is not None:  # fixed final time: grid times are numbers
                    extra.append(ca.DM(goal.reference(t0 + (spec.final_time[0] - t0) * self.grid_fractions())))
                G = on_grid(goal.integrand, *extra)
                value = value + duration * ca.mtimes(G, quad)
            if goal.endpoint is not None:
                value = value + goal.endpoint(at_point(0), at_point(npts - 1), t0, tf)
            if goal.on_grid is not None:
                times_sym = t0 + duration * ca.DM(self.grid_fractions()).T
                value = value + goal.on_grid(X, Z, U, times_sym)
            if goal.divide_by is not None:
                value = value / goal.divide_by(at_point(0), at_point(npts - 1), t0, tf)
            par = {key: fn(at_point(0)) for key, fn in goal.parameters.items()}
            if goal.mode == "constraint" and {"bounds[0]", "bounds[1]"} & set(par):
                for side, (lo, hi) in (("bounds[0]", (0, np.inf)), ("bounds[1]", (-np.inf, 0))):
                    bound = par.get(side, goal.bounds[side == "bounds[1]"])
                    if side in par or np.isfinite(bound):  # value - bound >= 0 (lower), <= 0 (upper)
                        add(value - bound, lo, hi, lambda r, goal=goal, side=side: f"{goal.where}.{side}",
                            f"goals.{goal.name}")
            elif goal.mode == "constraint":
                add(value, goal.bounds[0], goal.bounds[1], lambda r, goal=goal: goal.where, f"goals.{goal.name}")
            else:
                terms.append((goal.name, par.get("weight", goal.weight) * value))
        f = ca.sum1(ca.vertcat(*[t for _, t in terms])) if terms else ca.MX(0)
        tf_sym = ca.MX.sym("tf")
        times = ca.Function("grid_times", [tf_sym], [t0 + (tf_sym - t0) * ca.DM(self.grid_fractions())])
        obj_terms = ca.Function("objective_terms", [w, p_nlp],
                                [ca.vertcat(*[t for _, t in terms]) if terms else ca.MX(0, 1)])
        nominal = nominal_parameters(model)  # the model's parameter vector, for a held start's pre-solve
        return NLP(w=w, p=p_nlp, p_names=tuple(params[i].name for i in fixed),
                   p_default=np.array([params[i].value for i in fixed], dtype=float), f=f, g=ca.vertcat(*g) if g else ca.MX(0, 1), lbw=lb, ubw=ub,
                   lbg=np.concatenate(lbg) if lbg else np.zeros(0), ubg=np.concatenate(ubg) if ubg else np.zeros(0),
                   layout=layout, g_labels=tuple(labels), g_blocks=blocks, time=times, objective_terms=obj_terms,
                   bounds_of=None if pb.start is None else functools.partial(
                       _held_bounds, pb.start, layout, lb, ub, nominal, fixed),
                   bounds_jacobian=None if pb.start is None else functools.partial(
                       _held_bounds_jacobian, pb.start, layout, nominal, fixed),
                   goal_names=tuple(n for n, _ in terms), build_time_s=time.perf_counter() - t_start,
                   scheme=sch.name, n_intervals=N, quadrature=self.quadrature_weights(),
                   fractions=self.grid_fractions(), grid_calls=tuple(grid_calls), threads=self.n_threads,
                   grid=ca.Function("grid", [w, p_nlp], [X, Z, U, P], ["w", "p"], ["X", "Z", "U", "P"]))


def _model_parameters(nominal, fixed, p) -> np.ndarray:
    """The model's parameter vector (`nominal`, :func:`~ocp.problem.problem.nominal_parameters`)
    with its NLP parameters (indices `fixed`) at the values p; design variables stay at their guesses."""
    P = np.array(nominal, dtype=float)
    P[fixed] = np.asarray(p, dtype=float)
    return P


def _held_rows(layout) -> list[tuple[int, str]]:
    """(index in w, name) of the first grid point's states and (unless Radau) controls."""
    rows = [(layout.x_slice.start + i, n) for i, n in enumerate(layout.state_names)]
    if layout.n_u_points == layout.n_points:  # Radau's first point has no controls of its own
        rows += [(layout.u_slice.start + i, n) for i, n in enumerate(layout.control_names)]
    return rows


def _held_bounds(held, layout, lb, ub, nominal, fixed, p):
    """(lbw, ubw) with the first grid point's states (and, with controls of its own, controls)
    at the held start for NLP parameter values ``p``."""
    point = held.solve(_model_parameters(nominal, fixed, p))
    lb, ub = lb.copy(), ub.copy()
    for k, name in _held_rows(layout):
        lb[k] = ub[k] = point.values[name] / layout.scale[k]
    return lb, ub


def _held_bounds_jacobian(held, layout, nominal, fixed, p):
    """(indices in w, d(scaled bound)/dp) of the variables the held start fixes."""
    J = held.jacobian(_model_parameters(nominal, fixed, p))[:, fixed]
    rows = _held_rows(layout)
    index = {n: i for i, n in enumerate(held.names)}
    idx = np.array([k for k, _ in rows], dtype=int)
    return idx, np.array([J[index[n]] / layout.scale[k] for k, n in rows]).reshape(len(rows), len(fixed))
