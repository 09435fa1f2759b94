"""Transcription schemes against mathematics: hand-derived defects, analytic optimal-control
problems (Kirk 1998; Bryson & Ho 1975), and the measured order of convergence."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from odes import ODEModel, effort_goal, make_problem

from ocp.guess import from_bounds, to_w
from ocp.run import Run
from ocp.solver import IpoptSettings
from ocp.transcription import Transcription, make_scheme

SCHEMES = [("trapezoidal", 3), ("hermite_simpson", 3), ("radau", 1), ("radau", 2), ("radau", 3), ("radau", 5)]
IDS = ["trapezoidal", "hermite_simpson", "radau1", "radau2", "radau3", "radau5"]


def msd(m=2.0, k=30.0, c=1.5):
    """Mass–spring–damper x'' = (u − k x − c v) / m."""
    return ODEModel(["/q/x", "/qdot/x"], ["/control/f"],
                    lambda x, u: ca.vertcat(x[1], (u[0] - k * x[0] - c * x[1]) / m))


def _solve(problem, settings=None, boundaries=None):
    nlp = Transcription(problem, make_scheme(problem.spec.mesh.scheme, problem.spec.mesh.degree),
                        problem.spec.mesh.intervals, boundaries=boundaries).build()
    run = Run.of(problem, nlp, settings or IpoptSettings(tolerance=1e-10, constraint_tolerance=1e-10, print_level=0))
    return run, run.solve()


@pytest.mark.parametrize("boundaries", [None, [0.0, 0.25, 1.0]], ids=["uniform", "non-uniform"])
def test_defects_equal_hand_formulas_on_three_nodes(boundaries):
    """Trapezoidal and Hermite–Simpson defects of a mass–spring–damper with 2 intervals, equal
    or of lengths T/4 and 3T/4 (mesh.density)."""
    m, k, c, T = 2.0, 30.0, 1.5, 0.8
    model = msd(m, k, c)
    f = lambda x, v, u: np.array([v, (u - k * x - c * v) / m])  # noqa: E731
    rng = np.random.default_rng(0)
    b = np.array(boundaries if boundaries is not None else [0.0, 0.5, 1.0])
    hs = T * np.diff(b)
    for scheme in ("trapezoidal", "hermite_simpson"):
        pb = make_problem(model, [effort_goal(model)], T, {}, {}, 2, scheme)
        nlp = Transcription(pb, make_scheme(scheme), 2, boundaries=boundaries).build()
        w = rng.normal(size=nlp.n_variables)
        g = np.array(ca.Function("g", [nlp.w], [nlp.g])(w)).ravel()
        vals = nlp.layout.unpack(w)
        X, U = vals["X"], vals["U"][0]
        expected = []
        if scheme == "trapezoidal":
            for i, h in enumerate(hs):
                d = X[:, i + 1] - X[:, i] - h / 2 * (f(*X[:, i], U[i]) + f(*X[:, i + 1], U[i + 1]))
                expected.append(d)
        else:
            for i, h in enumerate(hs):
                x0, xm, x1 = X[:, 2 * i], X[:, 2 * i + 1], X[:, 2 * i + 2]
                f0, fm, f1 = f(*x0, U[2 * i]), f(*xm, U[2 * i + 1]), f(*x1, U[2 * i + 2])
                expected.append(np.concatenate([xm - (x0 + x1) / 2 - h / 8 * (f0 - f1),
                                                x1 - x0 - h / 6 * (f0 + 4 * fm + f1)]))
            midpoints = (b[:-1] + b[1:]) / 2
            assert np.allclose(np.array(nlp.time(T)).ravel(), T * np.array([b[0], midpoints[0], b[1], midpoints[1], b[2]]))
        expected = np.concatenate(expected)
        assert np.allclose(g[:len(expected)], expected, atol=1e-12), scheme
        assert len(g) == len(expected)


def kirk_problem(scheme, degree, n_intervals):
    """min ∫₀¹ u² dt, x'' = u, x(0) = v(0) = 0, x(1) = 1, v(1) = 0 → u* = 6 − 12t, J* = 12."""
    model = ODEModel(["/q/x", "/qdot/x"], ["/control/u"], lambda x, u: ca.vertcat(x[1], u[0]))
    return make_problem(model, [effort_goal(model)], 1.0, {"/q/x": 0.0, "/qdot/x": 0.0},
                        {"/q/x": 1.0, "/qdot/x": 0.0}, n_intervals, scheme, degree)


# Discretization errors at 20 intervals (Kirk) / 16 intervals (Bryson–Ho): (J relative, u max, x max),
# measured; schemes whose polynomials hold the cubic x*(t) of Kirk's problem are exact there. The
# convergence-order test below checks that the low-order errors shrink at the theoretical rate.
KIRK_TOL = {"trapezoidal": (1.2e-2, 0.3, 1e-3), "radau1": (3e-3, 0.35, 0.04), "radau2": (1e-8, 1e-6, 5e-5),
            "hermite_simpson": (1e-8, 1e-6, 1e-7), "radau3": (1e-8, 1e-6, 1e-7), "radau5": (1e-8, 1e-6, 1e-7)}
BH_TOL = {"trapezoidal": (2e-3, 1e-3), "radau1": (3e-2, 2e-2), "radau2": (5e-6, 5e-6),
          "hermite_simpson": (1e-6, 1e-6), "radau3": (1e-6, 1e-6), "radau5": (1e-6, 1e-6)}


@pytest.mark.parametrize("scheme, degree", SCHEMES, ids=IDS)
def test_kirk_minimum_effort_double_integrator(scheme, degree):
    run, sol = _solve(kirk_problem(scheme, degree, 20))
    assert sol.success
    key = scheme if scheme != "radau" else f"radau{degree}"
    tol_J, tol_u, tol_x = KIRK_TOL[key]
    t, u, x = sol.time, sol.get("/control/u"), sol.get("/q/x")
    first = 1 if scheme == "radau" else 0  # Radau's u at t0 repeats the first collocation point
    assert sol.objective == pytest.approx(12.0, rel=tol_J)
    assert np.abs(u[first:] - (6 - 12 * t[first:])).max() < tol_u
    assert np.abs(x - (3 * t**2 - 2 * t**3)).max() < tol_x


def bryson_ho_problem(scheme, degree, n_intervals):
    """min ½∫₀¹ (x² + u²) dt, x' = u, x(0) = 1, x(1) free → u* = −x tanh-law:
    x*(t) = cosh(1 − t)/cosh(1), J* = ½ tanh(1) (Bryson & Ho 1975, §5.2 scalar LQR)."""
    model = ODEModel(["/q/x"], ["/control/u"], lambda x, u: u[0])
    x, z, u, p = model._args
    from ocp.problem.goals import Goal
    goal = Goal("lq", 0.5, "test", integrand=ca.Function("lq", [x, z, u, p], [x[0] ** 2 + u[0] ** 2]))
    return make_problem(model, [goal], 1.0, {"/q/x": 1.0}, {}, n_intervals, scheme, degree)


@pytest.mark.parametrize("scheme, degree", SCHEMES, ids=IDS)
def test_bryson_ho_scalar_lq(scheme, degree):
    run, sol = _solve(bryson_ho_problem(scheme, degree, 16))
    assert sol.success
    J = 0.5 * np.tanh(1.0)
    x_exact = np.cosh(1 - sol.time) / np.cosh(1.0)
    tol_J, tol_x = BH_TOL[scheme if scheme != "radau" else f"radau{degree}"]
    assert sol.objective == pytest.approx(J, rel=tol_J)
    assert np.abs(sol.get("/q/x") - x_exact).max() < tol_x


@pytest.mark.parametrize("scheme, degree, expected_order", [("trapezoidal", 3, 2), ("hermite_simpson", 3, 4),
                                                            ("radau", 1, 1), ("radau", 2, 3), ("radau", 3, 5)],
                         ids=["trapezoidal", "hermite_simpson", "radau1", "radau2", "radau3"])
def test_convergence_order_of_the_objective(scheme, degree, expected_order):
    """Halving the mesh reduces the objective error of the LQ problem by 2^order (margin 0.7)."""
    J = 0.5 * np.tanh(1.0)
    meshes = (4, 8, 16) if expected_order < 5 else (2, 4, 8)
    errors = [abs(_solve(bryson_ho_problem(scheme, degree, n))[1].objective - J) for n in meshes]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders.min() > expected_order - 0.7, (errors, orders)


@pytest.mark.parametrize("scheme, degree, expected_order", [("trapezoidal", 3, 2), ("hermite_simpson", 3, 4),
                                                            ("radau", 1, 1), ("radau", 2, 3), ("radau", 3, 5)],
                         ids=["trapezoidal", "hermite_simpson", "radau1", "radau2", "radau3"])
def test_non_uniform_mesh_converges_at_the_scheme_order(scheme, degree, expected_order):
    """mesh.density [[0, 1], [0.5, 3]]: the second half three times denser (on 16 intervals the
    first four are 1/8 long, the last twelve 1/24). Grid times follow the boundaries, the
    quadrature weights sum to 1, Bryson–Ho's objective error shrinks at the scheme's order as
    the interval count doubles (margin 0.7), and the schemes whose polynomials hold Kirk's cubic
    stay exact on the non-uniform mesh."""
    from ocp.transcription.base import mesh_boundaries

    density = ((0.0, 1.0), (0.5, 3.0))
    b = mesh_boundaries(16, density)
    assert np.allclose(np.diff(b), [1 / 8] * 4 + [1 / 24] * 12)
    run, sol = _solve(bryson_ho_problem(scheme, degree, 16), boundaries=b)
    assert sol.success and np.isclose(run.nlp.quadrature.sum(), 1.0)
    m = run.nlp.layout.n_points // 16
    assert np.allclose(sol.time[::m], b)
    J = 0.5 * np.tanh(1.0)
    meshes = (4, 8, 16)  # interval counts that put a boundary at the density change
    errors = [abs(_solve(bryson_ho_problem(scheme, degree, n), boundaries=mesh_boundaries(n, density))[1].objective - J)
              for n in meshes]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert orders.min() > expected_order - 0.7, (errors, orders)
    if scheme == "hermite_simpson" or (scheme == "radau" and degree >= 2):  # exact objective on Kirk's cubic,
        _, kirk = _solve(kirk_problem(scheme, degree, 16), boundaries=b)       # and x(t) too from degree 3
        assert kirk.objective == pytest.approx(12.0, rel=1e-8)
        if degree >= 3:
            assert np.abs(kirk.get("/q/x") - (3 * kirk.time**2 - 2 * kirk.time**3)).max() < 1e-6


def test_guess_layout_round_trip():
    pb = kirk_problem("hermite_simpson", 3, 5)
    nlp = Transcription(pb, make_scheme("hermite_simpson"), 5).build()
    traj = from_bounds(pb, nlp, linear=True)
    w = to_w(traj, nlp)
    back = nlp.layout.unpack(w)
    assert np.allclose(back["X"], traj.states)
    assert np.allclose(traj.get("/q/x"), np.linspace(0, 1, nlp.layout.n_points))
