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


class Solver:
    """Builds the Ipopt solver for an NLP once; :meth:`solve` may be called many times."""

    def __init__(self, nlp: NLP, settings: IpoptSettings | None = None):
        self.nlp = nlp
        self.settings = settings or IpoptSettings()
        self._solvers: dict[bool, ca.Function] = {}

    def _solver(self, warm: bool) -> ca.Function:
        if warm not in self._solvers:
            prob = {"x": self.nlp.w, "f": self.nlp.f, "g": self.nlp.g}
            opts = {"ipopt": self.settings.ipopt_options(warm), "expand": self.settings.expand,
                    "print_time": False, "error_on_fail": False}
            self._solvers[warm] = ca.nlpsol("solver", "ipopt", prob, opts)
        return self._solvers[warm]

    def solve(self, w0, lam_w0=None, lam_g0=None) -> SolverResult:
        """Solve from the scaled guess ``w0``; with multipliers given, an Ipopt warm start."""
        warm = lam_w0 is not None and lam_g0 is not None
        nlp = self.nlp
        args = {"x0": np.clip(np.asarray(w0, float), nlp.lbw, nlp.ubw), "lbx": nlp.lbw, "ubx": nlp.ubw,
                "lbg": nlp.lbg, "ubg": nlp.ubg}
        if warm:
            args.update(lam_x0=lam_w0, lam_g0=lam_g0)
        solver = self._solver(warm)
        t = time.perf_counter()
        sol = solver(**args)
        elapsed = time.perf_counter() - t
        stats = solver.stats()
        return SolverResult(
            w=np.array(sol["x"]).ravel(), lam_w=np.array(sol["lam_x"]).ravel(), lam_g=np.array(sol["lam_g"]).ravel(),
            objective=float(sol["f"]), success=bool(stats.get("success", False)),
            status=str(stats.get("return_status", "unknown")), iterations=int(stats.get("iter_count", -1)),
            solve_time_s=elapsed, stats={k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))})
