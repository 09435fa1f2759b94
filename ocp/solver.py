"""Ipopt through ``casadi.nlpsol``: typed settings, one solver per NLP, warm starts.

Examples
--------
>>> solver = Solver(nlp, IpoptSettings(tolerance=1e-8))        # doctest: +SKIP
>>> result = solver.solve(w0)                                  # doctest: +SKIP
>>> again = solver.solve(result.w, result.lam_w, result.lam_g) # primal + dual warm start
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .nlp import NLP


@dataclass(frozen=True)
class IpoptSettings:
    """Ipopt options used by sinew (all others are Ipopt's defaults).

    Attributes
    ----------
    tolerance : float
        Ipopt ``tol`` and ``dual_inf_tol`` scale (-).
    constraint_tolerance : float
        ``constr_viol_tol`` (SI units of the scaled constraints).
    max_iterations : int
    max_wall_time : float
        s.
    linear_solver : str
        ``mumps`` (bundled) unless another is installed.
    hessian : str
        ``exact`` (CasADi AD, default) or ``limited_memory`` (L-BFGS).
    print_level : int
        Ipopt print level for the console (0 silences it).
    expand : bool
        Expand the MX graph to SX before solving (faster evaluation, more memory).
    output_file : str or None
        Also write Ipopt's log (print level 5) here.
    """

    tolerance: float = 1e-6
    constraint_tolerance: float = 1e-6
    max_iterations: int = 3000
    max_wall_time: float = 1e20
    linear_solver: str = "mumps"
    hessian: str = "exact"
    print_level: int = 5
    expand: bool = True
    output_file: str | None = None

    def ipopt_options(self, warm_start: bool = False) -> dict:
        opts = {"tol": self.tolerance, "constr_viol_tol": self.constraint_tolerance,
                "max_iter": self.max_iterations, "max_wall_time": self.max_wall_time,
                "linear_solver": self.linear_solver, "print_level": self.print_level,
                "hessian_approximation": "exact" if self.hessian == "exact" else "limited-memory",
                "sb": "yes"}
        if self.output_file:
            opts.update({"output_file": self.output_file, "file_print_level": 5})
        if warm_start:
            opts.update({"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                         "warm_start_bound_frac": 1e-9, "warm_start_slack_bound_push": 1e-9,
                         "warm_start_slack_bound_frac": 1e-9, "warm_start_mult_bound_push": 1e-9,
                         "mu_init": 1e-9 if self.tolerance < 1e-8 else 1e-7})
        return opts


@dataclass(frozen=True)
class SolverResult:
    w: np.ndarray
    lam_w: np.ndarray
    lam_g: np.ndarray
    objective: float
    success: bool
    status: str
    iterations: int
    solve_time_s: float
    stats: dict = field(default_factory=dict)
    p: np.ndarray | None = None


class Solver:
    """Builds the Ipopt solver for an NLP once; :meth:`solve` may be called many times."""

    def __init__(self, nlp: NLP, settings: IpoptSettings | None = None, progress: bool = False):
        self.nlp = nlp
        self.settings = settings or IpoptSettings()
        self.progress = ProgressPrinter(nlp) if progress else None
        self._solvers: dict[bool, ca.Function] = {}

    def _solver(self, warm: bool) -> ca.Function:
        if warm not in self._solvers:
            prob = {"x": self.nlp.w, "p": self.nlp.p, "f": self.nlp.f, "g": self.nlp.g}
            opts = {"ipopt": self.settings.ipopt_options(warm), "expand": self.settings.expand,
                    "print_time": False, "error_on_fail": False}
            if self.progress is not None:
                opts["iteration_callback"] = self.progress
            self._solvers[warm] = ca.nlpsol("solver", "ipopt", prob, opts)
        return self._solvers[warm]

    def solve(self, w0, lam_w0=None, lam_g0=None, p=None) -> SolverResult:
        """Solve from the scaled guess ``w0``; with multipliers given, an Ipopt warm start.
        ``p``: NLP parameter values (default: the problem's)."""
        warm = lam_w0 is not None and lam_g0 is not None
        nlp = self.nlp
        args = {"x0": np.clip(np.asarray(w0, float), nlp.lbw, nlp.ubw), "lbx": nlp.lbw, "ubx": nlp.ubw,
                "lbg": nlp.lbg, "ubg": nlp.ubg, "p": nlp.p_default if p is None else np.asarray(p, float)}
        if warm:
            args.update(lam_x0=lam_w0, lam_g0=lam_g0)
        solver = self._solver(warm)
        if self.progress is not None:
            self.progress.reset()
            self.progress.p_value = args["p"]
        t = time.perf_counter()
        sol = solver(**args)
        elapsed = time.perf_counter() - t
        stats = solver.stats()
        return SolverResult(
            w=np.array(sol["x"]).ravel(), lam_w=np.array(sol["lam_x"]).ravel(), lam_g=np.array(sol["lam_g"]).ravel(),
            objective=float(sol["f"]), success=bool(stats.get("success", False)),
            status=str(stats.get("return_status", "unknown")), iterations=int(stats.get("iter_count", -1)),
            solve_time_s=elapsed, p=np.asarray(args["p"], float), stats={k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))})


class ProgressPrinter(ca.Callback):
    """Ipopt iteration callback printing one line per iteration: iteration, objective, primal
    infeasibility (max bound/constraint violation of the scaled NLP), dual infeasibility
    (max |∇_w L|, the Lagrangian gradient with Ipopt's current multipliers), elapsed time."""

    def __init__(self, nlp: NLP, stream=None):
        ca.Callback.__init__(self)
        import sys

        self.nlp, self.stream = nlp, stream or sys.stdout
        self.n_w, self.n_g = nlp.n_variables, nlp.n_constraints
        lam_g = ca.MX.sym("lam_g", self.n_g)
        lag = nlp.f + ca.dot(lam_g, nlp.g)
        self._grad = ca.Function("grad_lagrangian", [nlp.w, nlp.p, lam_g], [ca.gradient(lag, nlp.w)]).expand()
        self.p_value = nlp.p_default
        self.iteration = 0
        self.start = time.perf_counter()
        self.construct("progress", {})

    def reset(self) -> None:
        self.iteration, self.start = 0, time.perf_counter()

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.n_w)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.n_g)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        x, f, g, lam_x, lam_g = (np.array(arg[i]).ravel() for i in range(5))
        p = self.p_value
        nlp = self.nlp
        inf_pr = max(np.max(np.maximum(nlp.lbg - g, g - nlp.ubg), initial=0.0),
                     np.max(np.maximum(nlp.lbw - x, x - nlp.ubw), initial=0.0))
        inf_du = float(np.max(np.abs(np.array(self._grad(x, p, lam_g)).ravel() + lam_x), initial=0.0))
        if self.iteration % 20 == 0:
            print(f"{'iter':>5} {'objective':>14} {'inf_pr':>9} {'inf_du':>9} {'time_s':>8}", file=self.stream)
        print(f"{self.iteration:5d} {float(f[0]):14.7e} {inf_pr:9.2e} {inf_du:9.2e} "
              f"{time.perf_counter() - self.start:8.2f}", file=self.stream, flush=True)
        self.iteration += 1
        return [0]
