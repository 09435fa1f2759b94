"""Ipopt through ``casadi.nlpsol``: typed settings, one solver per NLP, warm starts.

Examples
--------
>>> solver = Solver(nlp, IpoptSettings(tolerance=1e-8))        # doctest: +SKIP
>>> result = solver.solve(w0)                                  # doctest: +SKIP
>>> again = solver.solve(result.w, result.lam_w, result.lam_g) # primal + dual warm start
"""
from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi as ca
import numpy as np

from . import interrupt
from .compiler import COMPILE_FLAGS, c_compiler, cache_dir, compile_library, intact, load_cached
from .nlp import NLP
from .problem.spec import SolverSpec



#: the solver settings are the problem's ``solver:`` spec (one dataclass; the old name stays)
IpoptSettings = SolverSpec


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


@functools.cache
def single_threaded_linear_algebra() -> bool:
    """Run the BLAS under Ipopt's linear solver (CasADi's bundled OpenBLAS, used by MUMPS) on one
    thread. Returns False where that library is not found (other CasADi builds), which is harmless.

    Why: a multithreaded BLAS sums in an order that depends on the thread count, so Ipopt's
    iterates, and on a problem with many local optima its answer, depended on the machine's
    cores (the 15-interval squat jump: 205 iterations to 0.281 m on two threads, 133 to 0.249 m
    on one; docs/performance.md). The KKT systems of sinew's NLPs are too small to gain from
    threads (MUMPS factorizes the jump's 6116² KKT in 54 ms on two threads, 58 ms on one), and
    the idle threads' spinning cost system time. The threads of ``solver.threads`` (CasADi's
    map) are not affected."""
    lib = casadi_openblas()
    if lib is None:
        return False
    lib.openblas_set_num_threads(1)
    return True


#: glibc ``mallopt``'s ``M_TOP_PAD`` (malloc.h) and the value sinew sets (bytes).
_M_TOP_PAD = -2
MALLOC_TOP_PAD = 256 * 2**20


@functools.cache
def keep_freed_memory() -> bool:
    """Tell glibc's allocator to keep 256 MiB of free memory at the top of its heap (``M_TOP_PAD``;
    the default is 128 KiB) instead of giving it back to the kernel. Returns False where there
    is no glibc (macOS, musl), which is harmless.

    Why: MUMPS allocates and frees its factorization workspace (about 20 MB for the squat jump's
    KKT matrix) at every factorization, two to three times per Ipopt iteration. With glibc's
    default the freed heap top was returned to the kernel each time, and the next factorization
    faulted it in again as fresh zeroed pages: 2.7 s of the 30-interval squat jump's 29.2 s in
    Ipopt were system time, and with the pad they are 0.04 s (docs/performance.md, "Memory
    allocation"). The arithmetic is unchanged, and so are the iterates. The cost is that the
    process keeps up to 256 MiB more memory than it uses."""
    try:
        mallopt = ctypes.CDLL("libc.so.6").mallopt
    except (OSError, AttributeError):
        return False
    return mallopt(_M_TOP_PAD, MALLOC_TOP_PAD) == 1


def casadi_openblas() -> ctypes.CDLL | None:
    """CasADi's bundled OpenBLAS as loaded by its MUMPS (the file named by the library's soname;
    the wheel also ships identical copies under other names, which would be separate instances)."""
    for name in ("libcasadi-tp-openblas.so.0", "libcasadi-tp-openblas.0.dylib"):
        path = Path(ca.__file__).parent / name
        try:
            lib = ctypes.CDLL(str(path))
        except OSError:
            continue
        if hasattr(lib, "openblas_set_num_threads"):
            return lib
    return None


class Solver:
    """Builds the Ipopt solver for an NLP once; :meth:`solve` may be called many times."""

    def __init__(self, nlp: NLP, settings: SolverSpec | None = None, progress: bool = False):
        single_threaded_linear_algebra()
        keep_freed_memory()
        self.nlp = nlp
        settings = settings or SolverSpec()
        if settings.derivatives == "auto":  # per point wherever the NLP has grid calls to exploit
            settings = replace(settings, derivatives="per_point" if nlp.grid_calls else "whole")
        self.settings = settings
        self.progress = ProgressPrinter(nlp) if progress else None
        self._stop_check = None if progress else StopCheck(nlp)
        self._solvers: dict[tuple, ca.Function] = {}
        #: s spent constructing Ipopt solvers (CasADi derivatives, expansion or compilation)
        self.init_time_s = 0.0

    @functools.cached_property
    def _per_point_derivatives(self) -> dict[str, ca.Function]:
        """``jac_g`` and ``hess_lag`` for ``derivatives: per_point``, shared by the cold, warm and
        continuation solvers of this NLP."""
        from .derivatives import per_point_derivatives

        return per_point_derivatives(self.nlp, self.nlp.threads, compile=self.settings.compile)

    def _solver(self, warm: bool, mu_init: float | None = None) -> ca.Function:
        key = (warm, mu_init)
        if key not in self._solvers:
            t = time.perf_counter()
            opts = {"ipopt": self.settings.ipopt_options(warm, mu_init), "print_time": False, "error_on_fail": False}
            opts["iteration_callback"] = self.progress if self.progress is not None else self._stop_check
            if self.settings.derivatives == "per_point":  # compiled per point with `compile`
                self._solvers[key] = ca.nlpsol("solver", "ipopt", self.nlp.problem(),
                                               {**opts, **self._per_point_derivatives, "expand": False})
            elif self.settings.compile:
                self._solvers[key] = load_cached(compiled_nlp(self.nlp, self.settings),
                                                 lambda lib: ca.nlpsol("solver", "ipopt", str(lib), opts),
                                                 lambda: compiled_nlp(self.nlp, self.settings))
            else:
                self._solvers[key] = ca.nlpsol("solver", "ipopt", self.nlp.problem(), {**opts, "expand": self.settings.expand})
            self.init_time_s += time.perf_counter() - t
        return self._solvers[key]

    def solve(self, w0, lam_w0=None, lam_g0=None, p=None, mu_init: float | None = None) -> SolverResult:
        """Solve from the scaled guess ``w0``; with multipliers given, an Ipopt warm start.
        ``p``: NLP parameter values (default: the problem's); ``mu_init``: see
        :meth:`ocp.problem.spec.SolverSpec.ipopt_options`."""
        warm = lam_w0 is not None and lam_g0 is not None
        nlp = self.nlp
        p = nlp.p_default if p is None else np.asarray(p, float)
        lbw, ubw = nlp.bounds(p)
        args = {"x0": np.clip(np.asarray(w0, float), lbw, ubw), "lbx": lbw, "ubx": ubw,
                "lbg": nlp.lbg, "ubg": nlp.ubg, "p": p}
        if warm:
            args.update(lam_x0=lam_w0, lam_g0=lam_g0)
        solver = self._solver(warm, mu_init)
        if self.progress is not None:
            self.progress.reset()
            self.progress.p_value, self.progress.bounds = args["p"], (lbw, ubw)
        interrupt.check()
        t = time.perf_counter()
        with interrupt.in_solver():
            sol = solver(**args)
        elapsed = time.perf_counter() - t
        stats = solver.stats()
        return SolverResult(
            w=np.array(sol["x"]).ravel(), lam_w=np.array(sol["lam_x"]).ravel(), lam_g=np.array(sol["lam_g"]).ravel(),
            objective=float(sol["f"]), success=bool(stats.get("success", False)),
            status=str(stats.get("return_status", "unknown")), iterations=int(stats.get("iter_count", -1)),
            solve_time_s=elapsed, p=np.asarray(args["p"], float), stats={k: v for k, v in stats.items() if isinstance(v, (int, float, str, bool))})


def compiled_nlp(nlp: NLP, settings: SolverSpec) -> Path:
    """The shared library of the NLP's functions (objective, constraints, their derivatives and,
    for the exact Hessian, the Lagrangian Hessian) that ``casadi.nlpsol`` loads by path.

    Compiled once per NLP: the file name is a hash of the serialized NLP graph, the CasADi
    version and the Hessian mode, and is written atomically (compiled in a temporary file, then
    renamed), so concurrent runs and interrupted compilations never leave a broken library."""
    key = hashlib.sha256()
    key.update(f"{ca.__version__} {settings.hessian} {' '.join(COMPILE_FLAGS)}".encode())
    key.update(ca.Function("nlp", [nlp.w, nlp.p], [nlp.f, nlp.g]).serialize().encode())
    where = cache_dir()
    lib = where / f"nlp_{key.hexdigest()[:24]}.so"
    if intact(lib):
        return lib
    c_compiler()  # an input error before any code is generated
    where.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=where) as tmp:
        gen = ca.nlpsol("generate", "ipopt", nlp.problem(), {"ipopt": settings.ipopt_options(), "expand": False})
        cwd = os.getcwd()
        try:  # CasADi writes the source into the working directory
            os.chdir(tmp)
            gen.generate_dependencies("nlp.c")
        finally:
            os.chdir(cwd)
        compile_library(Path(tmp) / "nlp.c", lib, "the NLP")
    return lib


class _IterationCallback(ca.Callback):
    """Ipopt's iteration callback: gets the iterate (x, f, g, lam_x, lam_g) and returns 1 to stop
    Ipopt (a handled SIGINT or SIGTERM, :mod:`ocp.interrupt`), else 0."""

    def __init__(self, nlp: NLP, name: str):
        ca.Callback.__init__(self)
        self.n_w, self.n_g = nlp.n_variables, nlp.n_constraints
        self.construct(name, {})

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
        return [1 if interrupt.stop_requested() else 0]


class StopCheck(_IterationCallback):
    """The iteration callback of a solve without progress lines: only the stop request."""

    def __init__(self, nlp: NLP):
        super().__init__(nlp, "stop_check")


class ProgressPrinter(_IterationCallback):
    """Ipopt iteration callback printing one line per iteration: iteration, objective, primal
    infeasibility (max bound/constraint violation of the scaled NLP), dual infeasibility
    (max |∇_w L|, the Lagrangian gradient with Ipopt's current multipliers), elapsed time."""

    def __init__(self, nlp: NLP, stream=None):
        import sys

        super().__init__(nlp, "progress")
        self.nlp, self.stream = nlp, stream or sys.stdout
        lam_g = ca.MX.sym("lam_g", self.n_g)
        lag = nlp.f + ca.dot(lam_g, nlp.g)
        self._grad = ca.Function("grad_lagrangian", [nlp.w, nlp.p, lam_g], [ca.gradient(lag, nlp.w)]).expand()
        self.p_value = nlp.p_default
        self.bounds = (nlp.lbw, nlp.ubw)  # (lbw, ubw) at p_value: set with it per solve
        self.iteration = 0
        self.start = time.perf_counter()

    def reset(self) -> None:
        self.iteration, self.start = 0, time.perf_counter()

    def eval(self, arg):
        x, f, g, lam_x, lam_g = (np.array(arg[i]).ravel() for i in range(5))
        p = self.p_value
        nlp = self.nlp
        lbw, ubw = self.bounds
        inf_pr = max(np.max(np.maximum(nlp.lbg - g, g - nlp.ubg), initial=0.0),
                     np.max(np.maximum(lbw - x, x - ubw), initial=0.0))
        inf_du = float(np.max(np.abs(np.array(self._grad(x, p, lam_g)).ravel() + lam_x), initial=0.0))
        if self.iteration % 20 == 0:
            print(f"{'iter':>5} {'objective':>14} {'inf_pr':>9} {'inf_du':>9} {'time_s':>8}", file=self.stream)
        print(f"{self.iteration:5d} {float(f[0]):14.7e} {inf_pr:9.2e} {inf_du:9.2e} "
              f"{time.perf_counter() - self.start:8.2f}", file=self.stream, flush=True)
        self.iteration += 1
        return [1 if interrupt.stop_requested() else 0]
