"""Structure-exploiting derivatives of a transcribed NLP (``solver.derivatives: per_point``).

CasADi's own derivatives of the NLP either expand the whole graph to SX and differentiate it
there, with one copy of the physics per grid point (seconds to half a minute to build for the
muscle-driven problems), or stay in MX and pay a directional sweep per colour at every
evaluation (docs/performance.md). Here the NLP is split instead:

    g(w) = G(w, Φ_1(Y(w)), ..., Φ_m(Y(w))),   f(w) = F(w, Φ_1, ..., Φ_m)

where each Φ_j is a per-point Function mapped over the grid (dynamics, residuals, path
constraints, integrands: :class:`ocp.nlp.GridCall`) and Y(w) = [X; Z; U; P] the grid matrices,
linear in w: vec(Y) = A w + b with a constant sparse A. The "outer" functions G and F hold the
rest (defects, quadrature, endpoint terms), cheap to differentiate. Then, with μ = ∂L_o/∂Φ for
the Lagrangian L_o = σ F + λᵀ G and D_j = blockdiag_k(∂Φ_j/∂y)(y_k) A:

    ∇g = G_w + Σ_j G_Φj D_j
    ∇²L = L_ww + L_wΦ D + Dᵀ L_Φw + Dᵀ L_ΦΦ D + Σ_j Aᵀ blockdiag_k ∇²_yy(μ_jkᵀ Φ_j(y_k)) A

The per-point Jacobians and Hessians are SX Functions of one point, built once (a fraction of
a second) and mapped over the grid; they are exact, like CasADi's (tests compare the two).
"""
from __future__ import annotations

import hashlib
import os
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import casadi as ca
import numpy as np

from .compiler import COMPILE_FLAGS, c_compiler, cache_dir, compile_library, intact, load_cached
from .nlp import NLP


def _point_functions(fn: ca.Function, n_diff: int):
    """(Jacobian, Hessian-of-weighted-outputs) Functions of one grid point with respect to its
    first `n_diff` inputs, as SX."""
    fe = fn if fn.is_a("SXFunction") else fn.expand()
    xs = [ca.SX.sym(f"in{k}", fe.sparsity_in(k).shape) for k in range(fe.n_in())]
    y = ca.vertcat(*[ca.vec(x) for x in xs[:n_diff]])
    out = ca.vec(fe.call(xs)[0])
    mu = ca.SX.sym("mu", out.numel())
    jac = ca.Function(f"{fn.name()}_point_jac", xs, [ca.jacobian(out, y)])
    hess = ca.Function(f"{fn.name()}_point_hess", [*xs, mu], [ca.hessian(ca.dot(mu, out), y)[0]])
    return jac, hess, y.numel()


def compiled_functions(functions: list[ca.Function]) -> list[ca.Function]:
    """Each Function generated as C, compiled to its own shared library and loaded
    (``casadi.external``). A library is cached under :func:`ocp.compiler.cache_dir` by a hash of
    the Function's serialization, the CasADi version and the flags; missing ones are compiled
    in parallel (one compiler per core), in a temporary folder, then renamed into place."""
    where = cache_dir()
    libs = []
    for fn in functions:
        key = hashlib.sha256(f"{ca.__version__} {' '.join(COMPILE_FLAGS)}".encode())
        key.update(fn.serialize().encode())
        libs.append(where / f"point_{fn.name()}_{key.hexdigest()[:24]}.so")
    todo = [(fn, lib) for fn, lib in zip(functions, libs) if not intact(lib)]
    if todo:
        c_compiler()  # an input error before any code is generated
        where.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=where) as tmp:
            def build(k: int) -> None:
                fn, lib = todo[k]
                gen = ca.CodeGenerator(f"f{k}.c")
                gen.add(fn)
                gen.generate(tmp + os.sep)
                compile_library(Path(tmp) / f"f{k}.c", lib, fn.name())

            with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
                list(pool.map(build, range(len(todo))))
    return [load_cached(lib, lambda path, fn=fn: ca.external(fn.name(), str(path)),
                        lambda fn=fn: compiled_functions([fn])) for fn, lib in zip(functions, libs)]


def _blockdiag(M: ca.MX, n_cols: int) -> ca.MX:
    """The horizontally stacked blocks of `M` (each `n_cols` wide) as a block-diagonal matrix."""
    return ca.diagcat(*ca.horzsplit(M, n_cols)) if M.shape[1] else M


def per_point_derivatives(nlp: NLP, n_threads: int = 1, compile: bool = False) -> dict[str, ca.Function]:
    """``jac_g`` and ``hess_lag`` Functions for ``casadi.nlpsol`` (its options of those names),
    built from the NLP's per-point Functions (module docstring); with `compile`, the per-point
    Jacobians and Hessians run as compiled C (:func:`compiled_functions`)."""
    calls = nlp.grid_calls
    w, p = nlp.w, nlp.p
    n_w = w.numel()
    if not calls:
        raise ValueError("the NLP has no grid Functions to exploit")
    syms = [ca.MX.sym(f"phi{j}", *c.out.shape) for j, c in enumerate(calls)]
    f_o, g_o = ca.graph_substitute([nlp.f, nlp.g], [c.out for c in calls], syms)

    # vec(Y) = A w + b for each grid (one per phase), point-major (the columns of [X; Z; U; P]
    # one after the other)
    selections: dict[int, ca.DM] = {}
    for c in calls:
        if id(c.grid) not in selections:
            A_expr = ca.jacobian(ca.vec(ca.vertcat(*c.grid)), w)
            if ca.depends_on(A_expr, ca.vertcat(w, p)):
                raise ValueError("the grid matrices are not linear in the NLP variables")
            selections[id(c.grid)] = ca.DM(ca.Function("A", [w, p], [A_expr])(np.zeros(n_w), np.zeros(p.numel())))

    # outer derivatives, over [w; vec(Φ)]
    sigma, lam = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g_o.numel())
    phi = ca.vertcat(*[ca.vec(s) for s in syms])
    z = ca.vertcat(w, phi)
    H_o, grad_o = ca.hessian(sigma * f_o + ca.dot(lam, g_o), z)
    J_o = ca.jacobian(g_o, z)
    outer_jac = ca.Function("outer_jac", [w, p, *syms], [g_o, J_o[:, :n_w], J_o[:, n_w:]]).expand()
    outer_hess = ca.Function("outer_hess", [w, p, *syms, sigma, lam],
                             [H_o[:n_w, :n_w], H_o[:n_w, n_w:], H_o[n_w:, n_w:], grad_o[n_w:]]).expand()

    # the grid Functions' values and per-point derivatives at w
    Phi = [c.out for c in calls]
    points = [_point_functions(c.fn, len(c.grid)) for c in calls]
    if compile:
        fns = compiled_functions([f for jac, hess, _ in points for f in (jac, hess)])
        points = [(fns[2 * k], fns[2 * k + 1], n_y) for k, (_, _, n_y) in enumerate(points)]
    D = ca.vertcat(*[ca.mtimes(_blockdiag(jac.map(c.out.shape[1], "thread", n_threads)(*c.grid, *c.extra), n_y),
                               selections[id(c.grid)])
                     for c, (jac, _, n_y) in zip(calls, points)])
    g_val, G_w, G_phi = outer_jac(w, p, *Phi)
    L_ww, L_wphi, L_phiphi, mu = outer_hess(w, p, *Phi, sigma, lam)
    H_points, offset = 0, 0
    for c, (_, hess, n_y) in zip(calls, points):
        n_out, n_points = c.out.shape
        A = selections[id(c.grid)]
        mu_c = ca.reshape(mu[offset: offset + n_out * n_points], n_out, n_points)
        offset += n_out * n_points
        H_pts = hess.map(n_points, "thread", n_threads)(*c.grid, *c.extra, mu_c)
        H_points = H_points + ca.mtimes(A.T, ca.mtimes(_blockdiag(H_pts, n_y), A))
    cross = ca.mtimes(L_wphi, D)
    hess = L_ww + cross + cross.T + H_points
    if L_phiphi.nnz():
        hess = hess + ca.mtimes(D.T, ca.mtimes(L_phiphi, D))
    return {"jac_g": ca.Function("per_point_jac_g", [w, p], [g_val, G_w + ca.mtimes(G_phi, D)]),
            "hess_lag": ca.Function("per_point_hess_lag", [w, p, sigma, lam], [ca.triu(hess)])}
