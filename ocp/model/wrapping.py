"""Smooth (C^3 where the geometry allows) muscle-path wrapping over a cylinder, a sphere and
an ellipsoid, as pure CasADi geometry in the wrap surface's own frame.

Each function takes the two path points adjacent to the wrap object, ``P`` (before) and
``S`` (after), expressed in the wrap object's frame (OpenSim's ``WrapCylinder``,
``WrapSphere``, ``WrapEllipsoid`` frames: centre at the origin, cylinder axis = z, ellipsoid
semi-axes along x, y, z), and returns the length of the path ``P -> T1 -> (surface) -> T2 ->
S``: two straight segments tangent to the surface and, between the tangent points ``T1``,
``T2``, a curve on the surface. When the straight segment ``P S`` clears the obstacle (and no
``quadrant`` forces the path round it) the length is ``|P - S|``. See ``docs/wrapping.md``.

The switch (the one place exact wrapping is not smooth)
--------------------------------------------------------
All three surfaces share one construction. ``theta`` is the signed *wrap angle*: the angle
of the arc between the tangent points (for the ellipsoid, in the coordinates where it is the
unit sphere). It is > 0 exactly when the path wraps, < 0 when the segment ``P S`` clears the
obstacle, and 0 at lift-off, where the segment is tangent to the surface. ``W`` is the
wrapped length given by the same closed formula for every ``theta`` (for ``theta < 0`` it is
its analytic continuation, a "negative arc") and ``D = |P - S|``. Then::

    length = D + s(theta / eps) * (W - D)
    s(u)   = 1/2 + (35 u - 35 u^3 + 21 u^5 - 5 u^7) / 32,   u clipped to [-1, 1]

``s`` is the septic smoothstep: 0 for ``u <= -1``, 1 for ``u >= 1``, and its first three
derivatives vanish at both ends, so ``length`` is C^3 in ``P`` and ``S`` and *exact* (to
round-off) for ``|theta| >= eps``. ``eps`` is the ``smoothing`` argument (rad, default
``DEFAULT_SMOOTHING = 0.1``): the half-width of the transition in wrap angle, i.e. the
transition spans ``2 eps`` of arc, ``2 eps R`` of surface path (1 cm for R = 5 cm).

Why this is nearly exact: at lift-off ``W`` and ``D`` are equal *with equal first
derivatives* (the gradient of both with respect to ``P`` is the unit vector from the tangent
point to ``P``), so ``W - D = c theta^2 + O(theta^3)`` on both sides; the exact length
``D + H(theta)(W - D)`` is C^1 with a jump of the second derivative. The smoothed length
differs from it by ``(s - H) (W - D)``, at most ``0.0202 c eps^2`` (``max |s(u) - H(u)| u^2 =
0.0202`` at ``|u| = 0.39``). For a bend between two straight segments of lengths ``a``, ``b``
``c ~ a b / (2 (a + b))``; with path segments of 3-30 cm, ``c <= 7.5 cm`` and the deviation is
``<= 1.5e-5 m`` (15 micrometres) at the default ``eps``; for the ellipsoid (``theta`` in the
mapped problem) up to 2.2e-5 m was measured. Measured values are in the tests and
``docs/wrapping.md``. The Hessian stays bounded as ``eps -> 0``: ``d^2/du^2 [s(u) u^2]`` lies
in ``[-0.50, 2.50]`` against the exact ``{0, 2}``, so making ``eps`` small costs no
conditioning, only a faster change of the Hessian across the band.

Cylinder (``cylinder_wrap``, exact geometry)
--------------------------------------------
Infinite cylinder of radius ``R`` about the z axis (OpenSim's ``length`` property only
limits where OpenSim *draws* the cylinder and aborts wrapping if both tangent points fall
beyond it; here the cylinder is infinite). With ``p``, ``s`` the xy projections, ``rho = |p|``,
``beta_p = acos(R / rho_p)``, ``L_p = sqrt(rho_p^2 - R^2)`` (tangent lengths in projection),
``Delta`` the signed angle swept from ``p`` to ``s`` round the chosen side::

    theta = |Delta| - beta_p - beta_s,   H = L_p + L_s + R theta,   W = sqrt(H^2 + (S_z - P_z)^2)

The geodesic on the cylinder is a helix, and unrolling the tangent plane makes the whole path
one straight line of horizontal length ``H`` and rise ``S_z - P_z``: ``W`` is exact (planar
and helical). ``H >= L_p - R beta_p + L_s - R beta_s >= 0`` (as ``tan b >= b``), so ``W`` is
smooth wherever ``P``, ``S`` are outside the cylinder.

Sphere (``sphere_wrap``, exact geometry)
----------------------------------------
The same planar construction in the great-circle plane through the centre, ``P`` and ``S``
(normal ``N = P x S / |P x S|``), with ``W = L_p + L_s + R theta``: exact.

Ellipsoid (``ellipsoid_wrap``): best plane of a pencil, unrolled iterations
--------------------------------------------------------------------------
With ``A = diag(a, b, c)``, ``P' = A^-1 P``, ``S' = A^-1 S`` the ellipsoid is the unit sphere:
the lift-off test is the sphere's (``theta0``, the wrap angle of the mapped problem, exact),
and the affine map keeps lines tangent to curves tangent. The geodesic itself is not
planar, so sinew uses the *shortest planar wrapping path*. For each plane of the pencil
through the line ``P S`` (one parameter ``psi``; ``psi = 0`` is the plane through the
centre, whose path is the affine image of the great circle), the path straight-tangent-arc-
tangent-straight within that plane is closed-form (tangent points of the mapped section
circle, mapped back) except its elliptic arc, integrated by ``quadrature_nodes``-point
Gauss-Legendre quadrature. The plane is found by unrolled iterations started at ``psi = 0``:

1. ``iterations`` fixed-point steps (cheap, no derivatives): the new plane is the one through
   ``P S`` that contains the ellipsoid normal at the midpoint of the current arc (the
   geodesic's principal normal is the surface normal);
2. ``newton_steps`` damped Newton steps on the length ``l(chi)`` itself,
   ``chi <- chi + tanh(-l' / sqrt(l''^2 + kappa^2))``, ``kappa = 1e-9 |P - S|``.

The plane is parametrised by ``sin(psi) = tanh(chi) / (1 + y0^8)^(1/8)`` (``y0``: offset of
the line from the centre in the centre plane), so every plane of the family cuts the
ellipsoid, and every step is smooth: the result is C^3 like the others. Measured against
geodesics computed in the tests with scipy (shooting on the geodesic ODE from the tangent
point, tangency residual < 1e-12), semi-axes 3-8 cm, path points 1.3-3 semi-axes from the
centre, wrap angles up to 145 degrees between the mapped points, with the defaults (8 + 1):
length error below 1e-7 m in typical cases, 2e-6 m in the hardest (best plane > 60 degrees
from the centre plane), and up to ~2.5e-5 m in near-tie configurations (P, S nearly opposite,
several local shortest paths); gradient (moment-arm) error below 3e-4 of the unit vector.
Without the Newton step errors reach 5e-5 m; the centre plane alone (``iterations=0,
newton_steps=0``) is off by up to 8e-3 m. The planar family cannot follow a strongly twisted
geodesic: for an elongated, cylinder-like ellipsoid and a helical path (rise up to 0.1 m
round a 4 cm radius) the error reaches 2e-5 m. The
quadrature error is below 1e-10 m for axis ratios up to 3 and 1e-8 m up to 5, long (forced)
wraps included. For a sphere the centre plane is optimal and the result is exact.

Cost (SX nodes of the length; of length + gradient + 6x6 Hessian): cylinder 123 / 0.9k,
sphere 218 / 1.4k, ellipsoid 4.9k / 197k with the defaults, 2.4k / 91k without the Newton
step, 0.9k / 27k for the centre plane.

Which side: ``quadrant``
------------------------
``None``/``"all"``: the shorter side (for the sphere and ellipsoid, the short great-circle
arc). The length has an inherent kink where ``P`` and ``S`` are diametrically opposite
(in projection for the cylinder) and the two sides tie. ``"+x"``, ``"-x"``, ``"+y"``, ``"-y"``
(and ``"+z"``/``"-z"`` for sphere and ellipsoid; ``"x"`` means ``"+x"``, case ignored as in
OpenSim): the path goes round the side of that axis. Precisely, angles are measured from
that axis (projected into the wrapping plane) and the path never crosses the opposite
half-line: as if a wall stood behind the obstacle. The path then wraps, the long way if
needed, even when the segment ``P S`` clears the obstacle on the other side; it lifts off
smoothly where the segment clears it on the quadrant's side. A point crossing the wall (the
-x half-plane behind the axis for ``"+x"``) makes the length jump; keep path points off it.

OpenSim's ``WrapCylinder`` also forces such wraps (its "wrapped" result, as opposed to
"mandatoryWrap" when the segment intersects), and agrees with sinew except in one case: with
both points on the wrong side of the quadrant's plane (``x < 0`` for ``"+x"``) it always
wraps the long way round, even when the segment between them does not pass behind the
axis, where sinew goes straight; OpenSim's length instead jumps where the segment's point
closest to the axis crosses that plane. OpenSim's ``WrapSphere`` and ``WrapEllipsoid`` never
wrap when the segment misses them, whatever the quadrant, so a long-way wrap appears there
with a jump at lift-off; sinew's rule is the continuous one. See ``docs/wrapping.md`` for
OpenSim's other conventions (which path segment is wrapped, ``range``, accuracy).

Validity
--------
``P`` and ``S`` must be outside the obstacle (OpenSim returns "insideRadius" and does not
wrap). ``|Delta|`` has a kink where ``P`` and ``S`` lie on one ray from the axis (centre), at
``theta = -beta_p - beta_s``; it is harmless (``s = 0`` there) unless ``beta_p + beta_s < eps``,
i.e. both points within about ``R (1 / cos(eps / 2) - 1)`` of the surface (0.13 % of ``R`` at
the default). The angle between ``P`` and ``S`` uses ``|P x S|`` regularised by
``1e-9 |P| |S|`` (a change below 1e-17 rad where wrapping can be active), the plane normal
falls back on a fixed direction normal to ``S - P`` (weight 1e-15) and the quadrant angles
carry 1e-12 offsets, so that value, gradient and Hessian stay finite when ``P``, ``S`` and
the centre are collinear or the plane is normal to the quadrant axis (tested). Other
singular sets, all inherent to the
geometry: the tie of the two sides (``P``, ``S`` opposite), the quadrant wall, and, with a
quadrant on a sphere/ellipsoid, a wrapping plane perpendicular to the quadrant axis (the
quadrant then does not pick a side).

Tangent points use ``sign(Delta)`` and are only for plotting; the lengths are smooth.
"""

from __future__ import annotations

from functools import cache
from typing import NamedTuple

import casadi as ca
import numpy as np

ArrayLike = np.ndarray | list | tuple | float | ca.DM | ca.SX | ca.MX

DEFAULT_SMOOTHING = 0.1
"""Half-width ``eps`` (rad) of the transition between straight and wrapped, in wrap angle."""

ELLIPSOID_ITERATIONS = 8
"""Unrolled fixed-point steps on the wrapping plane of the ellipsoid."""

ELLIPSOID_NEWTON_STEPS = 1
"""Unrolled damped Newton steps on the wrapping plane, after the fixed-point steps."""

REACH_WIDTH = 0.05
"""Half-width (semi-axes, along the quadrant axis) of the ``reach`` rule's smooth clamp."""

ELLIPSOID_QUADRATURE_NODES = 24
"""Gauss-Legendre nodes for the elliptic arc length."""

_QUADRANTS = {"x": (0, 1.0), "+x": (0, 1.0), "-x": (0, -1.0),
              "y": (1, 1.0), "+y": (1, 1.0), "-y": (1, -1.0),
              "z": (2, 1.0), "+z": (2, 1.0), "-z": (2, -1.0)}

_COLLINEAR_GUARD = 1e-9


class WrapPath(NamedTuple):
    """A wrapped path segment (all lengths in m, points in the wrap object's frame).

    ``length`` is the smoothed length ``straight_length + weight * (wrapped_length -
    straight_length)``. ``wrapped_length``, the tangent points and ``surface_length`` belong to
    the wrapped path and are meaningful when ``weight > 0`` (for ``weight == 0`` they are an
    analytic continuation, e.g. a negative ``surface_length``). ``wrap_angle`` is ``theta``:
    the arc angle between the tangent points (> 0 wrapping, < 0 clear; for the ellipsoid, of
    the centre-plane problem mapped to the unit sphere).
    """

    length: ArrayLike
    straight_length: ArrayLike
    wrapped_length: ArrayLike
    weight: ArrayLike
    wrap_angle: ArrayLike
    tangent_point_1: ArrayLike
    tangent_point_2: ArrayLike
    surface_length: ArrayLike


_OUTPUTS = list(WrapPath._fields)


def smooth_step(u: ArrayLike) -> ArrayLike:
    """Septic smoothstep: 0 for ``u <= -1``, 1 for ``u >= 1``, ``s(-u) = 1 - s(u)``.

    ``s(u) = 1/2 + (35 u - 35 u^3 + 21 u^5 - 5 u^7) / 32`` with ``u`` clipped to [-1, 1]
    (the septic smoothstep ``t^4 (35 - 84 t + 70 t^2 - 20 t^3)``, ``t = (u + 1) / 2``);
    ``s'(u) = 35/32 (1 - u^2)^3``, so the first three derivatives vanish at both ends and the
    clipped function is C^3 (the derivative of the clip at its kinks is multiplied by zero).

    Parameters
    ----------
    u : float, array or casadi expression
        Argument (-), e.g. ``theta / eps``.

    Returns
    -------
    Same type as ``u``.
    """
    if isinstance(u, (ca.SX, ca.MX, ca.DM)):
        u = ca.fmin(ca.fmax(u, -1), 1)
    else:
        u = np.clip(np.asarray(u, dtype=float), -1.0, 1.0)
    u2 = u * u
    return 0.5 + u * (35 + u2 * (-35 + u2 * (21 - 5 * u2))) / 32


def _quadrant(quadrant: str | None, allow_z: bool) -> tuple[int, float] | None:
    if quadrant is None:
        return None
    key = str(quadrant).strip().lower()
    if key in ("all", "unassigned"):  # OpenSim's default "Unassigned" means "all"
        return None
    if key not in _QUADRANTS or (key.endswith("z") and not allow_z):
        allowed = "'all', '+x', '-x', '+y', '-y'" + (", '+z', '-z'" if allow_z else "")
        raise ValueError(f"quadrant must be one of {allowed} (or None), got {quadrant!r}")
    return _QUADRANTS[key]


def _switch(theta, wrapped, straight, smoothing):
    weight = smooth_step(theta / smoothing)
    return straight + weight * (wrapped - straight), weight


def _check_smoothing(smoothing: float) -> float:
    smoothing = float(smoothing)
    if not np.isfinite(smoothing) or smoothing <= 0:
        raise ValueError(f"smoothing must be finite and > 0 (rad), got {smoothing}")
    return smoothing


# --------------------------------------------------------------------------- cylinder


@cache
def cylinder_wrap_function(quadrant: str | None = None, smoothing: float = DEFAULT_SMOOTHING) -> ca.Function:
    """The cylinder wrap as a casadi Function built once from SX (cached).

    Returns
    -------
    casadi.Function
        ``(P[3] m, S[3] m, radius m) -> (length, straight_length, wrapped_length, weight,
        wrap_angle, tangent_point_1[3], tangent_point_2[3], surface_length)``; see
        :func:`cylinder_wrap_path`.
    """
    q = _quadrant(quadrant, allow_z=False)
    eps = _check_smoothing(smoothing)
    P, S, R = ca.SX.sym("P", 3), ca.SX.sym("S", 3), ca.SX.sym("radius")
    p, s = P[:2], S[:2]
    rho_p, rho_s = ca.norm_2(p), ca.norm_2(s)
    L_p = ca.sqrt(ca.dot(p, p) - R**2)
    L_s = ca.sqrt(ca.dot(s, s) - R**2)
    beta_p, beta_s = ca.atan2(L_p, R), ca.atan2(L_s, R)

    if q is None:  # signed angle from p to s, in (-pi, pi]: the shorter side
        delta = ca.atan2(p[0] * s[1] - p[1] * s[0], ca.dot(p, s))
    else:  # angles from the quadrant axis, cut on the opposite half-line
        e = ca.DM.zeros(2)
        e[q[0]] = q[1]
        f = ca.vertcat(-e[1], e[0])  # z x e
        delta = ca.atan2(ca.dot(s, f), ca.dot(s, e)) - ca.atan2(ca.dot(p, f), ca.dot(p, e))
    sigma = ca.sign(delta)  # +1: counter-clockwise seen from +z
    theta = ca.fabs(delta) - beta_p - beta_s

    rise = S[2] - P[2]
    H = L_p + L_s + R * theta
    wrapped = ca.sqrt(H**2 + rise**2)
    straight = ca.norm_2(P - S)
    length, weight = _switch(theta, wrapped, straight, eps)

    def perp(v):
        return ca.vertcat(-v[1], v[0])

    t1 = R * (R * p + sigma * L_p * perp(p)) / rho_p**2
    t2 = R * (R * s - sigma * L_s * perp(s)) / rho_s**2
    T1 = ca.vertcat(t1, P[2] + rise * L_p / H)
    T2 = ca.vertcat(t2, S[2] - rise * L_s / H)
    surface = R * theta * wrapped / H
    return ca.Function(
        "cylinder_wrap", [P, S, R],
        [length, straight, wrapped, weight, theta, T1, T2, surface],
        ["P", "S", "radius"], _OUTPUTS)


# --------------------------------------------------------------------------- sphere


def _plane_angles(Pv, Sv, q):
    """Centre-plane normal ``N``, swept angle ``|Delta|``, its sign and the bulge direction.

    ``Pv``, ``Sv`` are points relative to the centre. Without quadrant ``Delta`` is the angle
    between them (in [0, pi], counter-clockwise about ``N = P x S / |P x S|``); with a
    quadrant, angles are measured from the quadrant axis projected into the plane, cut on the
    opposite half-line. The bulge direction (unnormalised) points at the middle of the arc.
    """
    rho_p, rho_s = ca.norm_2(Pv), ca.norm_2(Sv)
    c = ca.cross(Pv, Sv)
    c_norm = ca.sqrt(ca.dot(c, c) + (_COLLINEAR_GUARD * rho_p * rho_s) ** 2)
    # Unit normal; where P, S and the centre are collinear (c = 0, no wrap) it falls back on
    # a direction normal to S - P, so that the plane and its derivatives stay defined.
    fallback = ca.cross(Sv - Pv, ca.DM([0.2672612419124244, 0.5345224838248488, 0.8017837257372732]))
    n_raw = c + 1e-15 * rho_p * rho_s * fallback / ca.norm_2(Sv - Pv)
    N = n_raw / ca.norm_2(n_raw)
    if q is None:
        abs_delta = ca.atan2(c_norm, ca.dot(Pv, Sv))
        sigma = 1
        bulge = Pv / rho_p + Sv / rho_s
    else:
        e = ca.DM.zeros(3)
        e[q[0]] = q[1]
        f = ca.cross(N, e)
        # (the 1e-12 offsets change the angles by ~1e-12 rad; they keep the derivatives finite
        # where P, S and the centre are collinear and the plane, hence the axis projection, is
        # undefined: there the path is straight and the weight 0)
        a_p = ca.atan2(ca.dot(Pv, f), ca.dot(Pv, e) + 1e-12 * rho_p)
        a_s = ca.atan2(ca.dot(Sv, f), ca.dot(Sv, e) + 1e-12 * rho_s)
        delta = a_s - a_p
        abs_delta = ca.fabs(delta)
        sigma = ca.sign(delta)
        mid = 0.5 * (a_p + a_s)
        bulge = (ca.cos(mid) * (e - ca.dot(N, e) * N) + ca.sin(mid) * f
                 + 1e-12 * (Pv / rho_p + Sv / rho_s))  # defined if the plane is normal to e
    return N, abs_delta, sigma, bulge


@cache
def sphere_wrap_function(quadrant: str | None = None, smoothing: float = DEFAULT_SMOOTHING) -> ca.Function:
    """The sphere wrap as a casadi Function built once from SX (cached).

    Returns
    -------
    casadi.Function
        ``(P[3] m, S[3] m, radius m) -> (length, ..., surface_length)``; see
        :func:`sphere_wrap_path`.
    """
    q = _quadrant(quadrant, allow_z=True)
    eps = _check_smoothing(smoothing)
    P, S, R = ca.SX.sym("P", 3), ca.SX.sym("S", 3), ca.SX.sym("radius")
    rho_p, rho_s = ca.norm_2(P), ca.norm_2(S)
    L_p = ca.sqrt(ca.dot(P, P) - R**2)
    L_s = ca.sqrt(ca.dot(S, S) - R**2)
    N, abs_delta, sigma, _ = _plane_angles(P, S, q)
    theta = abs_delta - ca.atan2(L_p, R) - ca.atan2(L_s, R)
    wrapped = L_p + L_s + R * theta
    straight = ca.norm_2(P - S)
    length, weight = _switch(theta, wrapped, straight, eps)
    T1 = R * (R * P + sigma * L_p * ca.cross(N, P)) / rho_p**2
    T2 = R * (R * S - sigma * L_s * ca.cross(N, S)) / rho_s**2
    return ca.Function(
        "sphere_wrap", [P, S, R],
        [length, straight, wrapped, weight, theta, T1, T2, R * theta],
        ["P", "S", "radius"], _OUTPUTS)


# --------------------------------------------------------------------------- ellipsoid


def _cross2(u, v):
    return u[0] * v[1] - u[1] * v[0]


def _perp2(v):
    return ca.vertcat(-v[1], v[0])


def _ellipsoid_plane(chi, Pm, Sm, d, N, w0, y0, b, sigma, radii):
    """Planar wrapping path in the plane ``chi`` of the pencil through the line ``P' S'``.

    Mapped (unit-sphere) data: ``d`` unit along ``S' - P'``, ``N`` the centre-plane normal,
    ``w0 = N x d``, ``y0 = P'.w0``, ``b`` the bulge direction, ``sigma`` the sense of the
    sweep. The plane is spanned by ``d`` and ``w = cos(psi) w0 + sin(psi) N`` with
    ``sin(psi) = tanh(chi) / (1 + y0^8)^(1/8)``, which keeps ``|y0 sin(psi)| < 1``: every
    plane of the family cuts the sphere. Returns a dict of SX expressions (mapped ``u3``,
    ``v3``: unit vector to ``T1`` and direction of travel there; ``centre``, ``r``: the
    section circle; real ``T1``, ``T2``, arc midpoint ``Xm``; ``theta`` the arc angle).
    """
    bound = (1 + y0**8) ** -0.125
    s_psi = ca.tanh(chi) * bound
    c_psi = ca.sqrt(1 - s_psi**2)
    w = c_psi * w0 + s_psi * N
    n = c_psi * N - s_psi * w0
    # (P' and b lie in the centre plane, normal to N: h = n.P', y = w.P', b.w = cos(psi) b.w0)
    b2 = ca.vertcat(ca.dot(b, d), c_psi * ca.dot(b, w0))
    out = _ellipsoid_section(n, w, -s_psi * y0, y0 * c_psi, b2, Pm, Sm, d, sigma, radii)
    out["bound"] = bound
    return out


def _ellipsoid_section(n, w, h, y, b2, Pm, Sm, d, sigma, radii):
    """The planar path of :func:`_ellipsoid_plane` in the plane through ``P' S'`` with unit
    normal ``n`` (mapped), ``w = n x d``, signed distance ``h = n.P'`` from the centre and
    ``y = w.P'``; ``b2`` is the bulge direction in the plane's (d, w) coordinates (angles are
    cut opposite to it)."""
    r = ca.sqrt(1 - h**2)  # radius of the section circle
    centre = h * n

    # in-plane coordinates (along d, along w) relative to the section centre
    p2 = ca.vertcat(ca.dot(Pm, d), y)
    s2 = ca.vertcat(ca.dot(Sm, d), y)
    a_p = ca.atan2(_cross2(b2, p2), ca.dot(b2, p2))
    a_s = ca.atan2(_cross2(b2, s2), ca.dot(b2, s2))
    rho_p2, rho_s2 = ca.dot(p2, p2), ca.dot(s2, s2)
    L_p, L_s = ca.sqrt(rho_p2 - r**2), ca.sqrt(rho_s2 - r**2)
    beta_p, beta_s = ca.atan2(L_p, r), ca.atan2(L_s, r)
    theta = sigma * (a_s - a_p) - beta_p - beta_s

    u2 = (r * p2 + sigma * L_p * _perp2(p2)) / rho_p2  # unit vector to the tangent point
    v2 = sigma * _perp2(u2)  # direction of travel at T1
    u3 = u2[0] * d + u2[1] * w
    v3 = v2[0] * d + v2[1] * w
    half = 0.5 * theta
    return {
        "r": r, "centre": centre, "u3": u3, "v3": v3, "theta": theta,
        "T1": radii * (centre + r * u3),
        "T2": radii * (centre + r * (ca.cos(theta) * u3 + ca.sin(theta) * v3)),
        "Xm": radii * (centre + r * (ca.cos(half) * u3 + ca.sin(half) * v3)),
    }


def _ellipsoid_length(geo, P, S, radii, nodes):
    """``|P - T1| + arc + |T2 - S|``, the elliptic arc by Gauss-Legendre quadrature."""
    x, wq = np.polynomial.legendre.leggauss(nodes)
    theta, u3, v3 = geo["theta"], geo["u3"], geo["v3"]
    arc = 0
    for xi, wi in zip(x, wq):
        t = 0.5 * theta * (1 + xi)
        arc += wi * ca.norm_2(radii * (-ca.sin(t) * u3 + ca.cos(t) * v3))
    arc = 0.5 * theta * geo["r"] * arc
    return ca.norm_2(P - geo["T1"]) + arc + ca.norm_2(S - geo["T2"]), arc


@cache
def ellipsoid_wrap_function(
    quadrant: str | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    iterations: int = ELLIPSOID_ITERATIONS,
    quadrature_nodes: int = ELLIPSOID_QUADRATURE_NODES,
    newton_steps: int = ELLIPSOID_NEWTON_STEPS,
    reach: str | None = None,
) -> ca.Function:
    """The ellipsoid wrap as a casadi Function built once from SX (cached).

    ``reach`` (a quadrant such as ``"z"``, or None) keeps the contact on that half of the
    ellipsoid: see :func:`_reach_side` and :func:`ellipsoid_wrap_path`. It needs
    ``quadrant=None`` (it acts on the short-side path).

    Returns
    -------
    casadi.Function
        ``(P[3] m, S[3] m, radii[3] m) -> (length, ..., surface_length)``; see
        :func:`ellipsoid_wrap_path`.
    """
    q = _quadrant(quadrant, allow_z=True)
    side = _quadrant(reach, allow_z=True)
    if q is not None and side is not None:
        raise ValueError("reach applies to the short-side path: give quadrant=None with it")
    eps = _check_smoothing(smoothing)
    iterations, nodes, newton_steps = int(iterations), int(quadrature_nodes), int(newton_steps)
    if iterations < 0 or newton_steps < 0 or nodes < 2:
        raise ValueError("iterations and newton_steps must be >= 0, quadrature_nodes >= 2")
    P, S, radii = ca.SX.sym("P", 3), ca.SX.sym("S", 3), ca.SX.sym("radii", 3)
    Pm, Sm = P / radii, S / radii
    N, abs_delta, sigma, bulge = _plane_angles(Pm, Sm, q)
    theta0 = (abs_delta - ca.atan2(ca.sqrt(ca.dot(Pm, Pm) - 1), 1)
              - ca.atan2(ca.sqrt(ca.dot(Sm, Sm) - 1), 1))
    d = (Sm - Pm) / ca.norm_2(Sm - Pm)
    w0 = ca.cross(N, d)
    y0 = ca.dot(Pm, w0)
    data = (Pm, Sm, d, N, w0, y0, bulge, sigma, radii)
    straight = ca.norm_2(P - S)
    d_real = (S - P) / straight

    # Fixed point: the plane through P S that contains the surface normal at the arc's
    # midpoint (a property of the geodesic). Its fixed point is close to, not exactly at,
    # the best plane, and it converges slowly when that plane is far from the centre plane:
    # the Newton steps below finish the job.
    chi = ca.SX(0)
    for _ in range(iterations):
        geo = _ellipsoid_plane(chi, *data)
        normal = geo["Xm"] / radii**2  # outward normal direction of the ellipsoid at Xm
        nu = radii * ca.cross(d_real, normal)  # normal of the target plane, mapped
        n_N, n_w = ca.dot(nu, N), ca.dot(nu, w0)  # nu ~ cos(psi) N - sin(psi) w0
        nu_norm = ca.sqrt(n_N**2 + n_w**2 + 1e-30)
        sin_psi = -n_w * n_N / (ca.sqrt(n_N**2 + 1e-30) * nu_norm)  # cos(psi) >= 0
        u = sin_psi / geo["bound"]
        chi = ca.atanh(u / (1 + (u / 0.9995) ** 64) ** (1 / 64))  # smooth clip into (-1, 1)
    # Optional damped Newton polish on the length itself.
    if newton_steps:
        chi_s = ca.SX.sym("chi")
        ell, _ = _ellipsoid_length(_ellipsoid_plane(chi_s, *data), P, S, radii, min(nodes, 8))
        g = ca.gradient(ell, chi_s)
        derivatives = ca.Function("d_length", [chi_s, P, S, radii], [g, ca.gradient(g, chi_s)])
    for _ in range(newton_steps):
        g, hess = derivatives(chi, P, S, radii)
        chi = chi + ca.tanh(-g / ca.sqrt(hess**2 + (1e-9 * straight) ** 2))
    geo = _ellipsoid_plane(chi, *data)
    wrapped, arc = _ellipsoid_length(geo, P, S, radii, nodes)
    T1, T2 = geo["T1"], geo["T2"]
    if side is not None:
        # Faded in from lift-off (theta0 = 0) to 2 eps: at lift-off the wrapped length must meet
        # the straight one with the same slope (the straight/wrapped switch relies on it), and
        # for theta0 <= 0 the path is the analytic continuation of the shortest one. (OpenSim's
        # length jumps there instead.) For theta0 > 0 the line crosses every section of the
        # pencil, so the moved plane's path is a real wrap.
        moved = _reach_side(geo, data, side)
        wrapped_m, arc_m = _ellipsoid_length(moved, P, S, radii, nodes)
        fade = smooth_step(theta0 / eps - 1)
        wrapped, arc = wrapped + fade * (wrapped_m - wrapped), arc + fade * (arc_m - arc)
        T1, T2 = T1 + fade * (moved["T1"] - T1), T2 + fade * (moved["T2"] - T2)
    length, weight = _switch(theta0, wrapped, straight, eps)
    return ca.Function(
        "ellipsoid_wrap", [P, S, radii],
        [length, straight, wrapped, weight, theta0, T1, T2, arc],
        ["P", "S", "radii"], _OUTPUTS)


def _ramp(h, width):
    """Smooth ``max(h, 0)``: 0 for ``h <= -width``, ``h`` for ``h >= width``, C^3 (the integral
    of :func:`smooth_step` times ``width``)."""
    u = h / width
    uc = ca.fmin(ca.fmax(u, -1), 1)
    u2 = uc * uc
    poly = u2 * (17.5 + u2 * (-8.75 + u2 * (3.5 - 0.625 * u2))) / 32
    return width * ((uc + 1) / 2 + poly - 11.625 / 32 + ca.fmax(u - 1, 0))


def _reach_side(geo, data, side):
    """The planar path ``geo`` moved, if its contact lies on the wrong half, to a contact on the
    boundary plane (the ``reach`` rule of :func:`ellipsoid_wrap_function`).

    The contact is the arc midpoint ``Xm``; ``h = sign * Xm[axis]`` (mapped, semi-axes). The new
    contact point is ``Xm`` with that coordinate replaced by ``sign * ramp(h)`` (:func:`_ramp`,
    half-width ``REACH_WIDTH``), put on the surface along its mapped radius, and the path is the
    planar one in the plane through ``P S`` and that point. For ``h >= REACH_WIDTH`` (contact on
    the allowed half) that is ``geo`` itself. OpenSim's WrapEllipsoid does the like for a
    constrained ellipsoid: it moves the contact point that defines its plane to the active side,
    back to the boundary plane when it uses its "fan" construction.
    """
    axis, sign = side
    Pm, Sm, d, sigma, radii = data[0], data[1], data[2], data[7], data[8]
    X = geo["Xm"] / radii  # mapped
    h = sign * X[axis]
    moved = ca.vertcat(*[sign * _ramp(h, REACH_WIDTH) if k == axis else X[k] for k in range(3)])
    C = moved / ca.norm_2(moved)
    n = ca.cross(d, C - Pm)
    n = -n / ca.norm_2(n)  # C on the -w side of the line, where _ellipsoid_section puts the arc
    w = ca.cross(n, d)
    # bulge -w: angles are cut at +w, the section's point farthest on the other side of the
    # line from the arc, never on it
    return _ellipsoid_section(n, w, ca.dot(n, Pm), ca.dot(Pm, w), ca.DM([0, -1]), Pm, Sm, d, sigma, radii)


# --------------------------------------------------------------------------- public API


def _call(function: ca.Function, P: ArrayLike, S: ArrayLike, size: ArrayLike, n_size: int) -> WrapPath:
    args = [P, S, size]
    symbolic = [x for x in args if isinstance(x, (ca.SX, ca.MX))]
    kind = type(symbolic[0]) if symbolic else ca.DM
    cols = []
    for x, n in zip(args, (3, 3, n_size)):
        if not isinstance(x, (ca.SX, ca.MX, ca.DM)):
            x = ca.DM(np.asarray(x, dtype=float).reshape(n, 1) if n > 1 else float(x))
        if x.shape != (n, 1):
            x = ca.reshape(x, n, 1)
        cols.append(kind(x))
    out = function(*cols)
    if kind is ca.DM:
        out = [float(v) if v.numel() == 1 else np.asarray(v, dtype=float).ravel() for v in out]
    return WrapPath(*out)


def cylinder_wrap_path(P: ArrayLike, S: ArrayLike, radius: ArrayLike, *, quadrant: str | None = None,
                       smoothing: float = DEFAULT_SMOOTHING) -> WrapPath:
    """Path ``P -> T1 -> helix -> T2 -> S`` over an infinite cylinder about the z axis.

    Parameters
    ----------
    P, S : (3,)
        Path points before and after the cylinder, in the cylinder's frame (m); both outside
        the cylinder.
    radius : float or casadi scalar
        Cylinder radius ``R`` (m).
    quadrant : str, optional
        ``None``/``"all"`` (shorter side) or ``"+x"``, ``"-x"``, ``"+y"``, ``"-y"``
        (OpenSim's ``quadrant``; see the module docstring).
    smoothing : float
        Half-width ``eps`` (rad) of the straight-to-wrapped transition in wrap angle.

    Returns
    -------
    WrapPath
        floats / numpy arrays for numeric input, casadi expressions otherwise.
    """
    return _call(cylinder_wrap_function(quadrant, float(smoothing)), P, S, radius, 1)


def cylinder_wrap(P: ArrayLike, S: ArrayLike, radius: ArrayLike, *, quadrant: str | None = None,
                  smoothing: float = DEFAULT_SMOOTHING) -> ArrayLike:
    """Smoothed length (m) of the path from ``P`` to ``S`` over a cylinder; see
    :func:`cylinder_wrap_path`."""
    return cylinder_wrap_path(P, S, radius, quadrant=quadrant, smoothing=smoothing).length


def sphere_wrap_path(P: ArrayLike, S: ArrayLike, radius: ArrayLike, *, quadrant: str | None = None,
                     smoothing: float = DEFAULT_SMOOTHING) -> WrapPath:
    """Path ``P -> T1 -> great circle -> T2 -> S`` over a sphere centred at the origin.

    Parameters as :func:`cylinder_wrap_path`; ``quadrant`` may also be ``"+z"``, ``"-z"``.
    """
    return _call(sphere_wrap_function(quadrant, float(smoothing)), P, S, radius, 1)


def sphere_wrap(P: ArrayLike, S: ArrayLike, radius: ArrayLike, *, quadrant: str | None = None,
                smoothing: float = DEFAULT_SMOOTHING) -> ArrayLike:
    """Smoothed length (m) of the path from ``P`` to ``S`` over a sphere; see
    :func:`sphere_wrap_path`."""
    return sphere_wrap_path(P, S, radius, quadrant=quadrant, smoothing=smoothing).length


def ellipsoid_wrap_path(P: ArrayLike, S: ArrayLike, radii: ArrayLike, *, quadrant: str | None = None,
                        smoothing: float = DEFAULT_SMOOTHING, iterations: int = ELLIPSOID_ITERATIONS,
                        quadrature_nodes: int = ELLIPSOID_QUADRATURE_NODES,
                        newton_steps: int = ELLIPSOID_NEWTON_STEPS, reach: str | None = None) -> WrapPath:
    """Shortest planar wrapping path over an ellipsoid ``x^2/a^2 + y^2/b^2 + z^2/c^2 = 1``.

    Parameters
    ----------
    P, S : (3,)
        Path points in the ellipsoid's frame (m), outside it.
    radii : (3,)
        Semi-axes ``a, b, c`` (m): OpenSim's ``WrapEllipsoid.dimensions``.
    quadrant : str, optional
        As :func:`sphere_wrap_path`.
    smoothing : float
        Half-width (rad) of the transition, in the wrap angle of the problem mapped to the
        unit sphere.
    iterations : int
        Unrolled fixed-point steps on the wrapping plane (plane through ``P S`` containing
        the surface normal at the arc midpoint), started at the centre plane.
    quadrature_nodes : int
        Gauss-Legendre nodes for the elliptic arc (the Newton steps use at most 8).
    newton_steps : int
        Unrolled damped Newton steps on the length after the fixed-point steps. With
        ``iterations=0, newton_steps=0`` the path lies in the centre plane (the affine image
        of the great circle; errors up to ~8 mm). The default 8 + 1 costs ~4900 SX nodes,
        without the Newton step ~2400; see the module docstring for the accuracy of each.
    reach : str, optional
        A quadrant (``"z"``, ``"-y"``, ...) whose half must hold the contact: where the arc
        midpoint lies on the other half, the path turns to the plane through a contact point on
        the boundary plane, as OpenSim's constrained WrapEllipsoid does (:func:`_reach_side`).

    Returns
    -------
    WrapPath
        ``surface_length`` is the elliptic arc; ``wrap_angle`` the mapped centre-plane angle.
    """
    function = ellipsoid_wrap_function(quadrant, float(smoothing), int(iterations), int(quadrature_nodes),
                                       int(newton_steps), reach)
    return _call(function, P, S, radii, 3)


def ellipsoid_wrap(P: ArrayLike, S: ArrayLike, radii: ArrayLike, *, quadrant: str | None = None,
                   smoothing: float = DEFAULT_SMOOTHING, iterations: int = ELLIPSOID_ITERATIONS,
                   quadrature_nodes: int = ELLIPSOID_QUADRATURE_NODES,
                   newton_steps: int = ELLIPSOID_NEWTON_STEPS) -> ArrayLike:
    """Smoothed length (m) of the path from ``P`` to ``S`` over an ellipsoid; see
    :func:`ellipsoid_wrap_path`."""
    return ellipsoid_wrap_path(P, S, radii, quadrant=quadrant, smoothing=smoothing,
                               iterations=iterations, quadrature_nodes=quadrature_nodes,
                               newton_steps=newton_steps).length
