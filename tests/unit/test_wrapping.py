"""Smooth muscle-path wrapping (ocp/model/wrapping.py) against exact geometry and OpenSim 4.6.

References computed here, independently of the module's formulas: scipy minimisation of the
path length over the tangent points, constrained to keep the segments outside (cylinder,
sphere); tangency by root finding and the arc by adaptive quadrature (the ellipsoid's
symmetry plane); geodesics on the ellipsoid by shooting on the geodesic ODE. OpenSim runs
in a subprocess (its wheel bundles a libcasadi with the casadi wheel's soname, so the two
cannot share a process); without opensim its stored answers are used (tests/opensim_oracle.py).
"""

from __future__ import annotations

import textwrap

import casadi as ca
import numpy as np
import pytest
from ocp.model import wrapping as w
from opensim_oracle import opensim_json
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq, least_squares, minimize
from scipy.spatial.transform import Rotation

EPS = w.DEFAULT_SMOOTHING
RADII = np.array([0.03, 0.05, 0.08])  # m, a general ellipsoid


def _unit(v):
    return v / np.linalg.norm(v)


def _random_point(rng, lo, hi, planar=False, z_range=0.0):
    v = rng.normal(size=3)
    if planar:
        v[2] = 0.0
    v = _unit(v) * rng.uniform(lo, hi)
    if planar and z_range:
        v[2] = rng.uniform(-z_range, z_range)
    return v


# ----------------------------------------------------------------------------- references


def _cylinder_closed_form(P, S, R, sweep):
    """Exact cylinder path for a given swept angle (rad, > 0) between the projections."""
    rp, rs = np.hypot(*P[:2]), np.hypot(*S[:2])
    theta = sweep - np.arccos(R / rp) - np.arccos(R / rs)
    horizontal = np.sqrt(rp**2 - R**2) + np.sqrt(rs**2 - R**2) + R * theta
    return np.hypot(horizontal, S[2] - P[2]), theta


def _short_sweep(p, s):
    return np.arccos(np.clip(_unit(p[:2]) @ _unit(s[:2]), -1, 1))


def _taut_path(length, points_and_normals, x0):
    """Minimise a path length over tangent-point parameters with scipy's SLSQP, subject to
    each straight segment seeing its surface point from outside, ``(X - T).n(T) >= 0``;
    without this the optimum would cut through the obstacle. At the optimum the constraints
    are active: the segments are tangent (not imposed, found)."""
    constraints = [{"type": "ineq", "fun": lambda x, i=i: points_and_normals(x)[i]} for i in range(2)]
    res = minimize(length, x0, method="SLSQP", constraints=constraints,
                   options={"ftol": 1e-15, "maxiter": 500})
    assert res.success or "Singular matrix" in res.message, res.message  # (stalls once converged)
    assert np.all(np.array(points_and_normals(res.x)) > -1e-12)
    return res.fun


def _cylinder_brute_force(P, S, R, T1, T2):
    """Shortest path over the cylinder: straight, helix (geodesic) between two surface
    points (phi, z), straight; from a start perturbed off the module's tangent points."""
    def point(phi, z):
        return np.array([R * np.cos(phi), R * np.sin(phi), z])

    def length(x):
        a, za, dphi, zb = x
        return (np.linalg.norm(P - point(a, za)) + np.hypot(R * dphi, zb - za)
                + np.linalg.norm(point(a + dphi, zb) - S))

    def visibility(x):
        a, za, dphi, zb = x
        Ta, Tb = point(a, za), point(a + dphi, zb)
        return [(P - Ta)[:2] @ Ta[:2], (S - Tb)[:2] @ Tb[:2]]

    phi1, phi2 = np.arctan2(T1[1], T1[0]), np.arctan2(T2[1], T2[0])
    sweep = phi2 - phi1
    sweep = min((sweep + k * 2 * np.pi for k in (-1, 0, 1)), key=abs) if abs(sweep) < 2 * np.pi else sweep
    x0 = np.array([phi1 - 0.03 * np.sign(sweep), T1[2] + 0.004, sweep + 0.06 * np.sign(sweep), T2[2] - 0.003])
    return _taut_path(length, visibility, x0)


def _sphere_brute_force(P, S, R, T1, T2):
    def direction(t, p):
        return np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])

    def angles(T):
        u = _unit(T)
        return [np.arccos(u[2]), np.arctan2(u[1], u[0])]

    def length(x):
        u1, u2 = direction(*x[:2]), direction(*x[2:])
        return (np.linalg.norm(P - R * u1) + R * np.arccos(np.clip(u1 @ u2, -1, 1))
                + np.linalg.norm(R * u2 - S))

    def visibility(x):
        u1, u2 = direction(*x[:2]), direction(*x[2:])
        return [(P - R * u1) @ u1, (S - R * u2) @ u2]

    x0 = np.array(angles(T1) + angles(T2)) + [0.03, -0.04, 0.05, 0.02]
    return _taut_path(length, visibility, x0)


def _ellipse_reference(P, S, a, b, T1, T2, surface_length):
    """Path in the plane z = 0 round the ellipse (a, b): the tangent points from P and S
    solved by root finding (``(X - T(t)).n(t) = 0``, next to the module's), the elliptic arc
    between them by adaptive quadrature."""
    def point(t):
        return np.array([a * np.cos(t), b * np.sin(t), 0.0])

    def normal(t):
        return np.array([np.cos(t) / a, np.sin(t) / b, 0.0])

    def arc(t1, t2):
        return quad(lambda t: np.hypot(a * np.sin(t), b * np.cos(t)), t1, t2,
                    epsabs=1e-14, epsrel=1e-13, limit=200)[0]

    def tangent(X, T):
        t0 = np.arctan2(T[1] / b, T[0] / a) + 0.02  # start off the module's tangent point
        return brentq(lambda t: (X - point(t)) @ normal(t), t0 - 0.3, t0 + 0.3, xtol=1e-15)

    t1, t2 = tangent(P, T1), tangent(S, T2)
    t2 = min((t2 + k * 2 * np.pi for k in (-2, -1, 0, 1, 2)), key=lambda t: abs(abs(arc(t1, t)) - surface_length))
    return np.linalg.norm(P - point(t1)) + abs(arc(t1, t2)) + np.linalg.norm(point(t2) - S)


def _ellipsoid_geodesic(P, S, radii, T1_guess, arc_guess):
    """Shortest path P -> tangent -> geodesic -> tangent -> S by shooting (scipy).

    The first tangent point lies on the horizon of P (ellipsoid points T with
    (T - P).grad = 0, a circle after mapping to the unit sphere); the geodesic
    x'' = -(x'.Q x') Q x / |Q x|^2 starts there along T - P, and its end must see S along
    its tangent. Unknowns: position on the horizon and arc length.
    """
    Q = np.diag(1 / radii**2)
    Pm = P / radii
    centre = Pm / (Pm @ Pm)
    rad = np.sqrt(1 - 1 / (Pm @ Pm))
    e1 = _unit(np.cross(Pm, [0.3, 0.5, 0.7]))
    e2 = np.cross(_unit(Pm), e1)

    def horizon(tau):
        return radii * (centre + rad * (np.cos(tau) * e1 + np.sin(tau) * e2))

    def rhs(_, y):
        x, v = y[:3], y[3:]
        g = Q @ x
        return np.concatenate([v, -(v @ Q @ v) / (g @ g) * g])

    def shoot(z):
        x0 = horizon(z[0])
        y = solve_ivp(rhs, [0, z[1]], np.concatenate([x0, _unit(x0 - P)]), method="DOP853",
                      rtol=1e-13, atol=1e-15).y[:, -1]
        return x0, y[:3], y[3:]

    def residual(z):
        _, xe, ve = shoot(z)
        q = S - xe
        return q - (q @ ve) * ve / (ve @ ve)

    t = T1_guess / radii - centre
    sol = least_squares(residual, [np.arctan2(t @ e2, t @ e1), arc_guess], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.linalg.norm(sol.fun) < 1e-12
    x0, xe, _ = shoot(sol.x)
    return np.linalg.norm(P - x0) + sol.x[1] + np.linalg.norm(S - xe), x0, xe


# ----------------------------------------------------------------------------- smooth step


def test_smooth_step():
    u = ca.SX.sym("u")
    s = w.smooth_step(u)
    derivs = [s]
    for _ in range(3):
        derivs.append(ca.gradient(derivs[-1], u))
    f = ca.Function("f", [u], derivs)
    for end, value in ((-1.0, 0.0), (1.0, 1.0)):
        out = [float(v) for v in f(end)]
        assert out[0] == pytest.approx(value, abs=1e-15)
        assert np.allclose(out[1:], 0.0, atol=1e-12)  # C^3 at the clip
    grid = np.linspace(-1.5, 1.5, 30001)
    values = w.smooth_step(grid)
    assert np.all(np.diff(values) >= -1e-15) and w.smooth_step(0.0) == pytest.approx(0.5)
    assert np.allclose(values + w.smooth_step(-grid), 1.0, atol=1e-14)
    # The deviation constant quoted in the docstring: max |s(u) - H(u)| u^2 = 0.0202.
    assert np.max(np.abs(values - (grid > 0)) * grid**2) == pytest.approx(0.0202, abs=5e-5)


# ----------------------------------------------------------------------------- cylinder


@pytest.mark.parametrize("helical", [False, True])
def test_cylinder_exact_where_wrapping(helical):
    """Planar and helical: the closed form (and brute force) to 1e-12 away from the switch."""
    rng = np.random.default_rng(1 + helical)
    R = 0.035
    checked = brute = 0
    while checked < 150:
        P = _random_point(rng, 1.05 * R, 0.3, planar=True, z_range=0.1 if helical else 0.0)
        S = _random_point(rng, 1.05 * R, 0.3, planar=True, z_range=0.1 if helical else 0.0)
        if not helical:
            S[2] = P[2]
        path = w.cylinder_wrap_path(P, S, R)
        exact, theta = _cylinder_closed_form(P, S, R, _short_sweep(P, S))
        assert path.wrap_angle == pytest.approx(theta, abs=1e-10)  # (arccos near 1 loses digits)
        if theta < EPS:
            continue
        checked += 1
        assert path.weight == 1.0
        assert path.length == pytest.approx(exact, abs=1e-12)
        # tangent points on the surface, segments tangent to it, lengths consistent
        for T, X in ((path.tangent_point_1, P), (path.tangent_point_2, S)):
            assert np.hypot(*T[:2]) == pytest.approx(R, abs=1e-14)
            assert abs((X - T)[:2] @ T[:2]) < 1e-14
        parts = (np.linalg.norm(P - path.tangent_point_1) + path.surface_length
                 + np.linalg.norm(S - path.tangent_point_2))
        assert parts == pytest.approx(path.length, abs=1e-12)
        if brute < 8:  # independent: minimise over the tangent points
            brute += 1
            ref = _cylinder_brute_force(P, S, R, path.tangent_point_1, path.tangent_point_2)
            assert path.length == pytest.approx(ref, abs=1e-10)


def test_cylinder_straight_where_clear():
    rng = np.random.default_rng(3)
    R = 0.04
    n = 0
    while n < 200:
        P = _random_point(rng, 1.05 * R, 0.3, planar=True, z_range=0.1)
        S = _random_point(rng, 1.05 * R, 0.3, planar=True, z_range=0.1)
        path = w.cylinder_wrap_path(P, S, R)
        if path.wrap_angle > -EPS:
            continue
        n += 1
        assert path.weight == 0.0 and path.length == pytest.approx(np.linalg.norm(P - S), abs=1e-15)


def _liftoff_deviation(function, size, P, S_of, angles):
    """Max |smoothed - exact switch| over a sweep, the exact using the same wrapped length."""
    F = function.map(len(angles))
    Ss = np.array([S_of(a) for a in angles]).T
    out = F(np.tile(P[:, None], len(angles)), Ss, np.tile(np.reshape(size, (-1, 1)), len(angles)))
    length, straight, wrapped, _, theta = (np.asarray(v).ravel() for v in out[:5])
    exact = np.where(theta > 0, wrapped, straight)
    band = np.abs(theta) < EPS
    assert band.sum() > 20  # the sweep crosses lift-off
    assert np.array_equal(length[~band], exact[~band])  # exact outside the band
    return np.max(np.abs(length - exact)), theta


def test_cylinder_lift_off_deviation():
    """Near lift-off the smoothed length is within 0.0202 c eps^2 of the exact one (tight),
    c = L_p L_s / (2 (L_p + L_s)): 1.5e-5 m for 30 cm segments, < 0.1 mm for muscles."""
    worst = 0.0
    for R in (0.02, 0.035, 0.05):
        for a in (0.06, 0.3):
            for b in (0.06, 0.3):
                for rise in (0.0, 0.1):
                    P = np.array([-a, 0.0, 0.0])
                    lp, ls = np.sqrt(a**2 - R**2), np.sqrt(b**2 - R**2)
                    bound = 0.0202 * EPS**2 * lp * ls / (2 * (lp + ls))
                    lift_off = np.arccos(R / a) + np.arccos(R / b)  # sweep where theta = 0
                    angles = np.pi - lift_off + np.linspace(-0.15, 0.15, 601)
                    dev, _ = _liftoff_deviation(
                        w.cylinder_wrap_function(), R, P,
                        lambda t, b=b, rise=rise: np.array([b * np.cos(t), b * np.sin(t), rise]), angles)
                    assert dev <= 1.02 * bound
                    worst = max(worst, dev)
    assert 1.3e-5 < worst < 1.6e-5  # measured 1.51e-5 m (a = b = 0.3 m), well below 1e-4


def test_cylinder_quadrant():
    R = 0.04
    # Both points on the +x side and the segment clear: no wrap, as for "all".
    P, S = np.array([0.1, 0.09, 0.0]), np.array([0.1, -0.09, 0.02])
    for q in (None, "+x", "x", "+X", "all"):
        assert w.cylinder_wrap(P, S, R, quadrant=q) == pytest.approx(np.linalg.norm(P - S), abs=1e-15)
    # Both on the -x side: "+x" forces the long way round the +x side (an exact wrap).
    P, S = np.array([-0.1, 0.09, 0.0]), np.array([-0.12, -0.07, 0.03])
    long_sweep = 2 * np.pi - _short_sweep(P, S)
    exact, theta = _cylinder_closed_form(P, S, R, long_sweep)
    path = w.cylinder_wrap_path(P, S, R, quadrant="+x")
    assert path.wrap_angle == pytest.approx(theta, abs=1e-12) and path.length == pytest.approx(exact, abs=1e-12)
    assert path.tangent_point_1[0] > 0.01  # the path leaves P towards the +x side
    assert w.cylinder_wrap(P, S, R, quadrant="-x") == pytest.approx(w.cylinder_wrap(P, S, R), abs=1e-15)
    # Mirror symmetry: "+y" of (x, y, z) is "-y" of (x, -y, z).
    rng = np.random.default_rng(4)
    flip = np.array([1.0, -1.0, 1.0])
    for _ in range(50):
        P = _random_point(rng, 1.1 * R, 0.3, planar=True, z_range=0.05)
        S = _random_point(rng, 1.1 * R, 0.3, planar=True, z_range=0.05)
        assert w.cylinder_wrap(P, S, R, quadrant="+y") == pytest.approx(
            w.cylinder_wrap(flip * P, flip * S, R, quadrant="-y"), abs=1e-14)
    with pytest.raises(ValueError, match="quadrant"):
        w.cylinder_wrap(P, S, R, quadrant="+z")
    with pytest.raises(ValueError, match="quadrant"):
        w.sphere_wrap(P, S, R, quadrant="up")
    with pytest.raises(ValueError, match="smoothing"):
        w.cylinder_wrap(P, S, R, smoothing=0.0)


# ----------------------------------------------------------------------------- sphere


def test_sphere_great_circle_exact():
    rng = np.random.default_rng(5)
    R = 0.04
    checked = brute = 0
    while checked < 150:
        P, S = _random_point(rng, 1.05 * R, 0.3), _random_point(rng, 1.05 * R, 0.3)
        path = w.sphere_wrap_path(P, S, R)
        alpha = np.arccos(np.clip(_unit(P) @ _unit(S), -1, 1))
        theta = alpha - np.arccos(R / np.linalg.norm(P)) - np.arccos(R / np.linalg.norm(S))
        assert path.wrap_angle == pytest.approx(theta, abs=1e-10)  # (arccos near 1 loses digits)
        if theta <= -EPS:
            assert path.length == pytest.approx(np.linalg.norm(P - S), abs=1e-15)
        if theta < EPS:
            continue
        checked += 1
        exact = np.sqrt(P @ P - R**2) + np.sqrt(S @ S - R**2) + R * theta
        assert path.length == pytest.approx(exact, abs=1e-12)
        for T, X in ((path.tangent_point_1, P), (path.tangent_point_2, S)):
            assert np.linalg.norm(T) == pytest.approx(R, abs=1e-14) and abs((X - T) @ T) < 1e-14
        if brute < 8:
            brute += 1
            ref = _sphere_brute_force(P, S, R, path.tangent_point_1, path.tangent_point_2)
            assert path.length == pytest.approx(ref, abs=1e-10)


@pytest.mark.parametrize("quadrant", [None, "+x", "-y"])
def test_sphere_equator_is_the_cylinder(quadrant):
    """In the plane z = 0 the great circle is the cylinder's circle, quadrants included."""
    rng = np.random.default_rng(6)
    R = 0.04
    for _ in range(100):
        P = _random_point(rng, 1.05 * R, 0.3, planar=True)
        S = _random_point(rng, 1.05 * R, 0.3, planar=True)
        c, s = w.cylinder_wrap_path(P, S, R, quadrant=quadrant), w.sphere_wrap_path(P, S, R, quadrant=quadrant)
        assert s.length == pytest.approx(c.length, abs=1e-13)
        if c.weight > 0:
            assert np.allclose(s.tangent_point_1, c.tangent_point_1, atol=1e-13)


# ----------------------------------------------------------------------------- ellipsoid


@pytest.mark.parametrize("quadrant", [None, "+x", "-z"])
def test_ellipsoid_with_equal_radii_is_the_sphere(quadrant):
    rng = np.random.default_rng(7)
    R = 0.04
    for _ in range(60):
        P, S = _random_point(rng, 1.1 * R, 0.2), _random_point(rng, 1.1 * R, 0.2)
        e, s = w.ellipsoid_wrap_path(P, S, [R, R, R], quadrant=quadrant), w.sphere_wrap_path(P, S, R, quadrant=quadrant)
        assert e.length == pytest.approx(s.length, abs=1e-12)
        assert e.wrap_angle == pytest.approx(s.wrap_angle, abs=1e-12)


@pytest.mark.parametrize("quadrant", [None, "+x", "-y"])
def test_ellipsoid_symmetry_plane_exact(quadrant):
    """P, S in the plane z = 0: the equatorial ellipse is a geodesic, the path is planar and
    the result must equal the 2D reference (forced long wraps included)."""
    rng = np.random.default_rng(8)
    a, b = RADII[0], RADII[1]
    checked = 0
    while checked < 6:
        P = _random_point(rng, 0.06, 0.2, planar=True)
        S = _random_point(rng, 0.06, 0.2, planar=True)
        path = w.ellipsoid_wrap_path(P, S, RADII, quadrant=quadrant)
        if path.wrap_angle < EPS:
            continue
        checked += 1
        assert abs(path.tangent_point_1[2]) < 1e-13 and abs(path.tangent_point_2[2]) < 1e-13
        ref = _ellipse_reference(P, S, a, b, path.tangent_point_1, path.tangent_point_2, path.surface_length)
        assert path.length == pytest.approx(ref, abs=1e-9)


ELLIPSOID_CASES = [  # (P, S) in m: wrap angles 0.15-0.7 rad, mapped angle P-S 134-145 deg
    ([0.0108743, -0.0025468, -0.1400965], [-0.0080005, -0.0426195, 0.1012423]),  # the hardest
    ([0.0017694, -0.0323565, 0.1015413], [-0.0273439, -0.0037948, -0.1227914]),
    ([-0.0041806, 0.0649907, -0.0913202], [-0.0065648, -0.0148358, 0.1256041]),
    ([-0.0022717, 0.012929, 0.1054268], [-0.0238939, 0.0378052, -0.1481043]),
    ([-0.0245656, 0.0106949, 0.1211905], [-0.0085174, -0.0403733, -0.1587333]),
    ([0.1089089, -0.0927645, -0.0848765], [-0.0199978, 0.0210947, 0.1058156]),
    ([0.0661422, 0.1761548, 0.1452955], [-0.0079692, -0.0304777, -0.111335]),
    ([-0.0604055, 0.2031143, -0.0497047], [0.0092171, -0.0554955, 0.0974435]),
]


def test_ellipsoid_against_geodesics():
    """Error of the best-plane path vs the geodesic: < 1e-7 m typically, 2e-6 m for the
    hardest of these cases; the centre plane alone is off by millimetres. The gradient (what
    moment arms are made of) is within 3e-4 of the exact one."""
    f = _hessian_function(w.ellipsoid_wrap_function(), RADII)
    errors, centre_plane, gradient_errors = [], [], []
    for P, S in ELLIPSOID_CASES:
        P, S = np.array(P), np.array(S)
        path = w.ellipsoid_wrap_path(P, S, RADII)
        assert path.weight == 1.0
        ref, T1, T2 = _ellipsoid_geodesic(P, S, RADII, path.tangent_point_1, path.surface_length)
        errors.append(path.length - ref)
        centre_plane.append(w.ellipsoid_wrap(P, S, RADII, iterations=0, newton_steps=0) - ref)
        # exact geometry: the gradient is the unit vector from the geodesic's tangent point
        g = np.array(f(np.r_[P, S])[1]).ravel()
        gradient_errors.append(max(np.abs(g[:3] - _unit(P - T1)).max(), np.abs(g[3:] - _unit(S - T2)).max()))
    errors, centre_plane, gradient_errors = np.array(errors), np.array(centre_plane), np.array(gradient_errors)
    assert np.all(errors > -1e-9)  # never shorter than the geodesic (a feasible path)
    # measured: 1.9e-6, 4.6e-7, 3.8e-7, 3.0e-8, 1.0e-8, 1.1e-9, 1.9e-10, 1.4e-10 m
    assert np.max(errors) < 3e-6 and np.median(errors) < 1e-7
    # measured: 2.9e-4, 1.0e-4, 6.0e-5, 1.4e-5, 2.4e-6, 5.1e-7, 1.9e-7, 1.1e-7 (planar family)
    assert np.max(gradient_errors) < 5e-4 and np.median(gradient_errors) < 3e-5
    assert np.max(centre_plane) > 1e-3  # measured 1.65e-3 m


def test_ellipsoid_geodesic_cases_are_valid():
    """The fixed cases above: wrapping, not near-antipodal (not a tie of two sides)."""
    for P, S in ELLIPSOID_CASES:
        Pm, Sm = np.array(P) / RADII, np.array(S) / RADII
        assert np.degrees(np.arccos(_unit(Pm) @ _unit(Sm))) < 146
        assert w.ellipsoid_wrap_path(P, S, RADII).wrap_angle > 0.15


def test_ellipsoid_cylinder_limit():
    """A very long ellipsoid is a cylinder near z = 0: the planar family follows the helix to
    2e-5 m (its documented limitation) and is exact for a planar path."""
    rng = np.random.default_rng(9)
    R = 0.04
    worst = 0.0
    n = 0
    while n < 30:
        P = _random_point(rng, 1.2 * R, 0.2, planar=True, z_range=0.05)
        S = _random_point(rng, 1.2 * R, 0.2, planar=True, z_range=0.05)
        c = w.cylinder_wrap_path(P, S, R)
        if c.wrap_angle < EPS:
            continue
        n += 1
        e = w.ellipsoid_wrap(P, S, [R, R, 1e3])
        worst = max(worst, abs(e - c.length))
        S_flat = np.array([S[0], S[1], P[2]])
        assert w.ellipsoid_wrap(P, S_flat, [R, R, 1e3]) == pytest.approx(
            w.cylinder_wrap(P, S_flat, R), abs=1e-8)
    assert worst < 3e-5  # measured 1.1e-5 m (rise 6.5 cm, 0.85 rad of wrap)


def _arc_samples(P, S, radii, path, n=400, section=False):
    """Points (m) of the elliptic arc of a planar ellipsoid path: the plane through P, S and T1,
    the arc between the tangent points whose length is ``surface_length``; with ``section`` the
    whole section of the ellipsoid by that plane."""
    A = np.asarray(radii, dtype=float)
    Pm, Sm, T1, T2 = (np.asarray(x, dtype=float) / A for x in (P, S, path.tangent_point_1, path.tangent_point_2))
    normal = _unit(np.cross(Sm - Pm, T1 - Pm))
    centre = (normal @ Pm) * normal
    e1 = _unit(T1 - centre)
    e2 = np.cross(normal, e1)
    r = np.linalg.norm(T1 - centre)
    if section:
        t = np.linspace(0, 2 * np.pi, n)
        return (centre + r * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)) * A
    angle = np.arctan2((T2 - centre) @ e2, (T2 - centre) @ e1) % (2 * np.pi)
    arcs = []
    for span in (angle, angle - 2 * np.pi):
        t = np.linspace(0, span, n)
        points = (centre + r * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)) * A
        arcs.append((abs(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)) - path.surface_length), points))
    gap, points = min(arcs, key=lambda a: a[0])
    assert gap < 1e-6
    return points


REACH_RADII = np.array([0.035, 0.02, 0.02])  # arm26 TRIlonghh


def test_ellipsoid_reach_rule():
    """``reach="z"``: where the shortest path's arc midpoint is on the +z half by more than the
    band, or the segment clears the ellipsoid (wrap angle <= 0, before the rule fades in), the
    path is unchanged (to round-off). Where the midpoint is on the -z half by more than the band
    and the wrap angle is past the fade (2 eps), the path is planar with tangent segments and no
    shorter, its plane cuts the ellipsoid up to the boundary plane z = 0 (through the moved
    contact point), and its arc rises higher than the shortest path's (the arc itself may end
    just below z = 0, as OpenSim's does)."""
    rng = np.random.default_rng(3)
    band = w.REACH_WIDTH * REACH_RADII[2]
    kept = moved = clear = 0
    while kept < 15 or moved < 15 or clear < 15:
        P, S = (_random_point(rng, 1.3, 2.5) * REACH_RADII for _ in range(2))
        free = w.ellipsoid_wrap_path(P, S, REACH_RADII)
        ours = w.ellipsoid_wrap_path(P, S, REACH_RADII, reach="z")
        if free.wrap_angle <= 0:
            clear += 1
            assert ours.length == free.length and ours.wrapped_length == free.wrapped_length
            continue
        if free.wrap_angle < 2 * EPS:
            continue
        arc = _arc_samples(P, S, REACH_RADII, free)
        h = arc[len(arc) // 2, 2]
        if h > band * 1.01:
            kept += 1
            assert ours.length == pytest.approx(free.length, abs=1e-12)
            assert np.allclose(ours.tangent_point_1, free.tangent_point_1, atol=1e-12)
        elif h < -band * 1.01:
            moved += 1
            assert ours.length >= free.length - 1e-12
            T1, T2 = ours.tangent_point_1, ours.tangent_point_2
            for T, X in ((T1, P), (T2, S)):
                assert np.linalg.norm(T / REACH_RADII) == pytest.approx(1, abs=1e-12)
                assert abs(_unit(X - T) @ _unit(T / REACH_RADII**2)) < 1e-9  # tangent segment
            assert abs(np.linalg.det(np.array([S - P, T1 - P, T2 - P]))) < 1e-12  # planar
            assert _arc_samples(P, S, REACH_RADII, ours, n=4000, section=True)[:, 2].max() > -1e-9
            assert _arc_samples(P, S, REACH_RADII, ours)[:, 2].max() > arc[:, 2].max()


def test_ellipsoid_reach_needs_the_short_side():
    with pytest.raises(ValueError, match="quadrant=None"):
        w.ellipsoid_wrap_function("z", EPS, reach="z")
    with pytest.raises(ValueError, match="quadrant"):
        w.ellipsoid_wrap_function(None, EPS, reach="up")


def test_ellipsoid_reach_rule_is_smooth():
    """Across the band and across the fade-in after lift-off the length is continuous and its AD
    gradient is the central difference of the length (C^1; ramp and fade are C^3). First scan:
    a case symmetric about z = 0, where the shortest path flips between the -z and +z sides
    and its midpoint crosses the band within 0.4 mm of P. Second: the contact on the -z half
    while S moves until the segment clears the ellipsoid (wrap angle 0.22 to below 0)."""
    f = w.ellipsoid_wrap_function(None, EPS, reach="z")
    P, S = ca.SX.sym("P", 3), ca.SX.sym("S", 3)
    length = f(P, S, REACH_RADII)[0]
    g = ca.Function("g", [P, S], [length, ca.gradient(length, P), ca.gradient(length, S)])
    band = w.REACH_WIDTH * REACH_RADII[2]
    scans = [[(np.array([-0.06, -0.005, z]), np.array([0.05, 0.01, 0.0])) for z in np.linspace(-0.002, 0.002, 81)],
             [(np.array([-0.06, -0.005, -0.003]), np.array([0.05, 0.01 + t, 0.0])) for t in np.linspace(0.03, 0.05, 81)]]
    for k, scan in enumerate(scans):
        values, slopes, heights, angles = [], [], [], []
        for P0, S0 in scan:
            L, gP, gS = (np.array(x).ravel() for x in g(P0, S0))
            h = 1e-7
            for grad, moved in ((gP, 0), (gS, 1)):
                fd = []
                for e in np.eye(3):
                    plus, minus = [P0, S0], [P0, S0]
                    plus[moved], minus[moved] = plus[moved] + h * e, minus[moved] - h * e
                    fd.append((float(g(*plus)[0]) - float(g(*minus)[0])) / (2 * h))
                assert np.allclose(grad, fd, atol=1e-6), (k, P0, S0, grad, fd)
            free = w.ellipsoid_wrap_path(P0, S0, REACH_RADII)
            angles.append(free.wrap_angle)
            if free.wrap_angle > 0:
                heights.append(_arc_samples(P0, S0, REACH_RADII, free)[200, 2])
            values.append(L[0])
            slopes.append(np.abs(gP).max() + np.abs(gS).max())
        step = max(np.linalg.norm(scan[1][0] - scan[0][0]), np.linalg.norm(scan[1][1] - scan[0][1]))
        assert np.all(np.abs(np.diff(values)) <= 1.1 * max(slopes) * step)  # no jump
        if k == 0:
            assert min(heights) < -band and max(heights) > band  # crosses the band
        else:
            assert max(heights) < -band and max(angles) > 2 * EPS and min(angles) < 0  # crosses the fade


# ----------------------------------------------------------------------------- smoothness


SURFACES = [
    ("cylinder", w.cylinder_wrap_function, 0.04),
    ("sphere", w.sphere_wrap_function, 0.04),
    ("ellipsoid", w.ellipsoid_wrap_function, RADII),
]


@pytest.mark.parametrize("name, function, size", SURFACES, ids=[s[0] for s in SURFACES])
def test_lift_off_deviation(name, function, size):
    """Deviation of the smoothed from the exactly switched length (same wrapped length)."""
    P = np.array([-0.15, 0.02, 0.01])
    dev, _ = _liftoff_deviation(function(), size, P, lambda t: np.array([0.12, t, 0.02]),
                                np.linspace(-0.12, 0.0, 1201))
    assert dev < 1e-4  # 0.1 mm; measured 7.5e-6 (cylinder), 7.4e-6 (sphere), 1.7e-5 m (ellipsoid)


def _hessian_function(function, size):
    x = ca.SX.sym("x", 6)
    out = function(x[:3], x[3:], size)
    return ca.Function("h", [x], [out[0], ca.gradient(out[0], x), ca.hessian(out[0], x)[0], out[4]])


@pytest.mark.parametrize("name, function, size", SURFACES, ids=[s[0] for s in SURFACES])
def test_hessian_continuous_across_lift_off(name, function, size):
    """Along a line of S crossing lift-off the Hessian's largest jump between neighbouring
    samples halves with the step (Lipschitz); with a vanishing smoothing it does not."""
    P = np.array([-0.15, 0.02, 0.01])

    def S(t):
        return np.array([0.12, t, 0.02])

    def jumps(f, t0, step):
        ts = np.arange(t0 - 0.01, t0 + 0.01, step)
        values = [f(np.r_[P, S(t)]) for t in ts]
        H = np.array([np.array(v[2]) for v in values])
        g = np.array([np.array(v[1]).ravel() for v in values])
        assert np.isfinite(H).all() and np.isfinite(g).all()
        return np.abs(np.diff(H, axis=0)).max(), np.abs(np.diff(g, axis=0)).max()

    f = _hessian_function(function(), size)
    lo, hi = -0.12, 0.0  # theta < 0 at lo, > 0 at hi
    assert float(f(np.r_[P, S(lo)])[3]) < 0 < float(f(np.r_[P, S(hi)])[3])
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(f(np.r_[P, S(mid)])[3]) < 0 else (lo, mid)
    t0 = lo
    (h1, g1), (h2, g2) = jumps(f, t0, 2e-4), jumps(f, t0, 1e-4)
    assert h2 / h1 < 0.55 and g2 / g1 < 0.55
    f_exact = _hessian_function(function(smoothing=1e-7), size)
    (e1, _), (e2, _) = jumps(f_exact, t0, 2e-4), jumps(f_exact, t0, 1e-4)
    assert e2 / e1 > 0.9 and e2 > 5 * h2  # exact switching: a jump of the Hessian


def _states(function, size, rng, n_each=4):
    """Random (P, S) wrapping, in the band and clear."""
    found = {"wrap": [], "band": [], "clear": []}
    while min(len(v) for v in found.values()) < n_each:
        P, S = _random_point(rng, 0.09, 0.25), _random_point(rng, 0.09, 0.25)
        theta = float(function(P, S, size)[4])
        kind = "wrap" if theta > EPS else "clear" if theta < -EPS else "band"
        if len(found[kind]) < n_each:
            found[kind].append(np.r_[P, S])
    return [x for v in found.values() for x in v]


@pytest.mark.parametrize("name, function, size", SURFACES, ids=[s[0] for s in SURFACES])
def test_derivatives_match_finite_differences(name, function, size):
    rng = np.random.default_rng(10)
    F = function()
    f = _hessian_function(F, size)
    h = 1e-6
    for x in _states(F, size, rng):
        _, g, H, _ = (np.array(v) for v in f(x))
        g = g.ravel()
        fd_g = np.array([(float(f(x + h * e)[0]) - float(f(x - h * e)[0])) / (2 * h) for e in np.eye(6)])
        fd_H = np.array([(np.array(f(x + h * e)[1]) - np.array(f(x - h * e)[1])).ravel() / (2 * h)
                         for e in np.eye(6)])
        assert np.allclose(g, fd_g, atol=1e-7)
        assert np.allclose(H, fd_H, atol=1e-4 * max(1.0, np.abs(H).max()))


def test_gradient_is_the_direction_from_the_tangent_point():
    """Exact geometry: dL/dP = (P - T1)/|P - T1|, dL/dS = (S - T2)/|S - T2|."""
    rng = np.random.default_rng(11)
    for name, function, size in SURFACES[:2]:
        f = _hessian_function(function(), size)
        F = function()
        for x in _states(F, size, rng)[:4]:  # the wrapping ones
            _, g, _, _ = f(x)
            out = F(x[:3], x[3:], size)
            T1, T2 = np.array(out[5]).ravel(), np.array(out[6]).ravel()
            g = np.array(g).ravel()
            assert np.allclose(g[:3], _unit(x[:3] - T1), atol=1e-12)
            assert np.allclose(g[3:], _unit(x[3:] - T2), atol=1e-12)


@pytest.mark.parametrize("name, function, size", SURFACES, ids=[s[0] for s in SURFACES])
def test_degenerate_configurations_have_finite_derivatives(name, function, size):
    """P, S and the centre collinear (wrapping plane undefined), and a wrapping plane normal
    to the quadrant axis (no side preferred): value, gradient and Hessian stay finite."""
    cases = [([0.1, 0.0, 0.0], [0.2, 0.0, 0.0]), ([0.1, 0.0, 0.01], [0.2, 0.0, 0.05]),
             ([0.1, 0.0, 0.05], [0.12, 0.0, -0.06]), ([0.1, 0.0, 0.05], [-0.12, 0.0, -0.06])]
    for quadrant in (None, "+x", "-y") + (("+z",) if name != "cylinder" else ()):
        f = _hessian_function(function(quadrant), size)
        for P, S in cases:
            assert all(np.isfinite(np.array(v)).all() for v in f(np.r_[P, S])), (quadrant, P, S)


# ----------------------------------------------------------------------------- API


def test_polymorphic_inputs():
    P, S = [-0.1, 0.02, 0.01], np.array([0.12, -0.01, 0.03])
    for fn, size in ((w.cylinder_wrap, 0.04), (w.sphere_wrap, 0.04), (w.ellipsoid_wrap, RADII)):
        value = fn(P, S, size)
        assert isinstance(value, float) and value > np.linalg.norm(np.array(P) - S)
        assert float(fn(ca.DM(P), ca.DM(S), ca.DM(size))) == value
        for sym in (ca.SX, ca.MX):
            p, s = sym.sym("p", 3), sym.sym("s", 3)
            r = sym.sym("r", np.size(size))
            expr = fn(p, s, r)
            assert isinstance(expr, sym)
            f = ca.Function("f", [p, s, r], [expr])
            assert float(f(P, S, size)) == pytest.approx(value, abs=1e-15)
    path = w.ellipsoid_wrap_path(np.array(P).reshape(3, 1), S, list(RADII))
    assert path.tangent_point_1.shape == (3,) and isinstance(path.weight, float)


# ----------------------------------------------------------------------------- OpenSim

# Reads a JSON list of cases on stdin; writes, per case, the wrap object's pose in ground
# (it is attached to ground) and, per value of the pin joint's coordinate, the PathSpring
# length and the current path points in ground (origin, [wrap point 1, wrap point 2,]
# insertion; the insertion is on the rotating body).
OPENSIM_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import opensim as osim

    def vec(v):
        return [v.get(i) for i in range(3)]

    def run(case):
        model = osim.Model()
        ground = model.getGround()
        body = osim.Body("arm", 1.0, osim.Vec3(0), osim.Inertia(0.01, 0.01, 0.01))
        model.addBody(body)
        model.addJoint(osim.PinJoint("pin", ground, osim.Vec3(0), osim.Vec3(0),
                                     body, osim.Vec3(0), osim.Vec3(0)))
        if case["kind"] == "cylinder":
            obj = osim.WrapCylinder()
            obj.set_radius(case["radius"])
            obj.set_length(case["length"])
        elif case["kind"] == "sphere":
            obj = osim.WrapSphere()
            obj.set_radius(case["radius"])
        else:
            obj = osim.WrapEllipsoid()
            obj.set_dimensions(osim.Vec3(*case["radii"]))
        obj.setName("wrap")
        obj.set_translation(osim.Vec3(*case["translation"]))
        obj.set_xyz_body_rotation(osim.Vec3(*case["rotation"]))
        obj.set_quadrant(case["quadrant"])
        ground.addWrapObject(obj)
        spring = osim.PathSpring("spring", 0.1, 10.0, 0.0)
        path = spring.updGeometryPath()
        path.appendNewPathPoint("origin", ground, osim.Vec3(*case["origin"]))
        path.appendNewPathPoint("insertion", body, osim.Vec3(*case["insertion"]))
        path.addPathWrap(obj)
        model.addForce(spring)
        state = model.initSystem()
        X = obj.getTransform()
        coord = model.getCoordinateSet().get(0)
        states = []
        for q in case["angles"]:
            coord.setValue(state, q)
            model.realizePosition(state)
            points = path.getCurrentPath(state)
            states.append({"q": q, "length": spring.getLength(state),
                           "points": [vec(points.get(i).getLocationInGround(state))
                                      for i in range(points.getSize())]})
        return {"R": [[X.R().get(i, j) for j in range(3)] for i in range(3)],
                "p": vec(X.p()), "states": states}

    json.dump([run(case) for case in json.load(sys.stdin)], sys.stdout)
    """
)

OPENSIM_ANGLES = list(np.linspace(-1.0, 1.75, 12))
WRAP_TRANSLATION = np.array([0.01, -0.02, 0.005])  # m
WRAP_ROTATION = np.array([0.3, -0.2, 0.5])  # rad, OpenSim's xyz_body_rotation (body-fixed X-Y-Z)


def _wrap_to_ground(X):
    return Rotation.from_euler("XYZ", WRAP_ROTATION).as_matrix() @ np.asarray(X) + WRAP_TRANSLATION


SPHERE_CASES = [  # (P, S) in the sphere's frame (m), R = 4 cm
    ([-0.11, 0.05, 0.03], [0.12, -0.03, -0.02]),
    ([0.02, 0.15, -0.04], [-0.01, -0.09, 0.06]),
    ([0.06, -0.04, 0.12], [-0.05, 0.03, -0.16]),
    ([-0.08, -0.09, -0.01], [0.1, 0.07, 0.02]),
]


@pytest.fixture(scope="module")
def opensim_results():
    cases = [{"kind": "cylinder", "radius": 0.04, "length": 1.0, "translation": [0.01, 0.005, 0.0],
              "rotation": [0.0, 0.0, 0.3], "quadrant": quadrant, "origin": [-0.2, 0.06, 0.0],
              "insertion": [0.25, 0.0, rise], "angles": OPENSIM_ANGLES + ([2.25] if quadrant == "-y" else [])}
             for quadrant in ("all", "+y", "-y") for rise in (0.0, 0.07)]
    # Sphere and ellipsoid, shifted and tilted; the cases' points (given in the wrap frame)
    # are placed in ground, insertion at coordinate 0 (body frame = ground).
    for kind, size, points in (("sphere", {"radius": 0.04}, SPHERE_CASES),
                               ("ellipsoid", {"radii": list(RADII)}, ELLIPSOID_CASES)):
        for P, S in points:
            cases.append({"kind": kind, **size, "translation": list(WRAP_TRANSLATION),
                          "rotation": list(WRAP_ROTATION), "quadrant": "all", "angles": [0.0],
                          "origin": list(_wrap_to_ground(P)), "insertion": list(_wrap_to_ground(S))})
    return cases, opensim_json(OPENSIM_SCRIPT, cases, timeout=120, skip_import_errors=False)


def _opensim_frame_points(result, state):
    R, p = np.array(result["R"]), np.array(result["p"])
    points = np.array(state["points"])
    return R, p, points, R.T @ (points[0] - p), R.T @ (points[-1] - p)  # P, S in the wrap frame


def test_cylinder_against_opensim(opensim_results):
    """PathSpring over a WrapCylinder: OpenSim's WrapCylinder is exact in the planar case
    (agreement to 1e-12 away from the switch, tangent points included); for a helical path
    it only makes the segments tangent to within 0.1 degree, so it is longer than the exact
    geodesic by 2e-9 m at 0.1 rad of wrap, 2e-7 m at 0.6 rad, 6e-6 m at 1.1 rad."""
    cases, results = opensim_results
    wrapped = 0
    for case, result in zip(cases, results):
        if case["kind"] != "cylinder":
            continue
        planar = case["insertion"][2] == 0.0
        for state in result["states"]:
            R, p, points, P, S = _opensim_frame_points(result, state)
            ours = w.cylinder_wrap_path(P, S, case["radius"], quadrant=case["quadrant"])
            if abs(ours.wrap_angle) < EPS:
                continue
            if case["quadrant"] == "-y" and state["q"] > 2:
                # Both points on the +y side of a "-y" cylinder: OpenSim wraps the long way
                # round -y; sinew's wall rule (never cross the +y half-plane) does not.
                assert len(points) == 4 and ours.weight == 0.0
                assert state["length"] > ours.length + 0.3
                continue
            assert (len(points) == 4) == (ours.weight == 1.0)
            if ours.weight == 0.0 or planar:
                assert ours.length == pytest.approx(state["length"], abs=1e-12)
            else:
                gap = state["length"] - ours.length  # OpenSim's helix is not quite taut
                assert -1e-12 < gap < (1e-6 if ours.wrap_angle < 0.7 else 1e-5 if ours.wrap_angle < 1.2 else 1e-3)
            if ours.weight == 1.0:
                wrapped += 1
                if planar:
                    T1, T2 = R @ ours.tangent_point_1 + p, R @ ours.tangent_point_2 + p
                    assert np.allclose(points[1], T1, atol=1e-12) and np.allclose(points[2], T2, atol=1e-12)
    assert wrapped >= 20


def test_sphere_and_ellipsoid_against_opensim(opensim_results):
    """OpenSim's WrapSphere is exact (agreement to 1e-12, tangent points included). Its
    WrapEllipsoid picks the wrapping plane heuristically ("hybrid" fan/axial method): never
    shorter than the geodesic, up to 0.6 mm longer in these cases, where sinew is within
    2e-6 m of the geodesic."""
    cases, results = opensim_results
    gaps = []
    for case, result in zip(cases, results):
        if case["kind"] == "cylinder":
            continue
        (state,) = result["states"]
        R, p, points, P, S = _opensim_frame_points(result, state)
        # OpenSim's pose of the wrap frame: translation, then body-fixed X-Y-Z rotation
        assert np.allclose(R, Rotation.from_euler("XYZ", WRAP_ROTATION).as_matrix(), atol=1e-15)
        assert np.allclose(p, WRAP_TRANSLATION, atol=1e-15)
        if case["kind"] == "sphere":
            ours = w.sphere_wrap_path(P, S, case["radius"])
            assert ours.weight == 1.0 and len(points) == 4
            assert ours.length == pytest.approx(state["length"], abs=1e-12)
            assert np.allclose(points[1], R @ ours.tangent_point_1 + p, atol=1e-12)
            assert np.allclose(points[2], R @ ours.tangent_point_2 + p, atol=1e-12)
        else:
            ours = w.ellipsoid_wrap_path(P, S, case["radii"])
            assert ours.weight == 1.0 and len(points) == 4
            gaps.append(state["length"] - ours.length)
    gaps = np.array(gaps)
    assert len(gaps) == len(ELLIPSOID_CASES)
    assert np.all(gaps > -3e-8) and 1e-4 < np.max(gaps) < 1e-3  # measured max 5.9e-4 m


def _quadrant_cases() -> list[tuple[np.ndarray, np.ndarray]]:
    """60 random (P, S) in the frame of an ellipsoid with TRIlonghh's radii, wrapping past the
    reach rule's fade (wrap angle >= 2 eps)."""
    rng = np.random.default_rng(11)
    out = []
    while len(out) < 60:
        P, S = (_random_point(rng, 1.3, 2.5) * REACH_RADII for _ in range(2))
        if w.ellipsoid_wrap_path(P, S, REACH_RADII).wrap_angle >= 2 * EPS:
            out.append((P, S))
    return out


def test_ellipsoid_quadrant_against_opensim():
    """WrapEllipsoid with quadrant z, 60 random wrapping cases. With the shortest path's contact
    (arc midpoint) on the +z half by more than 1 mm, sinew's path is the shortest one and agrees
    with OpenSim as an unconstrained ellipsoid does (measured median 0.002 mm, max 0.52 mm, 31
    cases). With it on the -z half by more than 1 mm (26 cases) OpenSim moves the contact point
    of its plane to the active side, and its path is longer than the shortest by a median 4.6 mm
    (max 41 mm). The reach rule imitates OpenSim's "fan" mode only: the gap falls to a median
    1.8 mm (max 17 mm). Part of what is left is OpenSim's "Frans" mode, which reflects the
    contact point fully instead of moving it to the boundary plane."""
    pairs = _quadrant_cases()
    cases = [{"kind": "ellipsoid", "radii": list(REACH_RADII), "translation": list(WRAP_TRANSLATION),
              "rotation": list(WRAP_ROTATION), "quadrant": "z", "angles": [0.0],
              "origin": list(_wrap_to_ground(P)), "insertion": list(_wrap_to_ground(S))} for P, S in pairs]
    results = opensim_json(OPENSIM_SCRIPT, cases, timeout=120, skip_import_errors=False)
    allowed, forbidden = [], []
    for (P, S), result in zip(pairs, results):
        (state,) = result["states"]
        assert len(state["points"]) == 4  # OpenSim wraps too
        free = w.ellipsoid_wrap_path(P, S, REACH_RADII)
        ours = w.ellipsoid_wrap_path(P, S, REACH_RADII, reach="z")
        h = _arc_samples(P, S, REACH_RADII, free)[200, 2]
        if h > 1e-3:
            assert ours.length == pytest.approx(free.length, abs=1e-15)
            allowed.append(abs(state["length"] - ours.length))
        elif h < -1e-3:
            forbidden.append((abs(state["length"] - free.length), abs(state["length"] - ours.length)))
    allowed, forbidden = np.array(allowed), np.array(forbidden)
    assert len(allowed) >= 25 and len(forbidden) >= 20
    assert np.median(allowed) < 1e-5 and allowed.max() < 1.5e-3
    free_gap, reach_gap = forbidden.T
    assert np.median(reach_gap) < 0.5 * np.median(free_gap) and reach_gap.max() < 0.5 * free_gap.max()
    assert np.median(reach_gap) < 3e-3
