"""Smooth sphere–half-space contact, as OpenSim 4.6's ``SmoothSphereHalfSpaceForce``.

The equations are those of Simbody's ``SmoothSphereHalfSpaceForceImpl::calcForce``
(Serrancolí et al. 2019), which OpenSim 4.6 wraps, with one change: OpenSim's non-smooth
``std::min(v_rel, 1)`` in the friction law is replaced by a smooth saturation so that the
NLP stays twice continuously differentiable. See ``docs/contact.md``.

Geometry and sign conventions (all vectors in ground axes, SI units)
---------------------------------------------------------------------
``n`` is the unit normal of the half-space **pointing into the half-space**: OpenSim uses
the x axis of the ContactHalfSpace frame, whose x > 0 side is the solid. For a floor with
the orientation of ``2D_gait.osim`` (body-fixed XYZ ``0 0 -pi/2`` on ground) it is
``n = (0, -1, 0)``; see :func:`half_space_normal_from_frame`. With ``c`` the sphere
centre, ``o`` the half-space origin, ``R`` the radius::

    delta = (c - o) . n + R                        indentation (m), > 0 in contact
    p     = c + (R - delta / 2) n                  contact point (m), midway between surfaces
    v     = v_sphere(p) - v_half_space(p)          slip velocity of the material points at p
    v_n   = v . n,  v_t = v - v_n n                (v_n > 0: approaching)

    k       = E^(2/3) / 2
    f_H     = 4/3 k sqrt(R k) (delta^2 + c_f)^(3/4) * (1/2 + 1/2 tanh(b_d delta))
    f_HC    = f_H (1 + 3/2 c v_n) * (1/2 + 1/2 tanh(b_v (v_n + 2 / (3 c))))
    v_slip  = sqrt(|v_t|^2 + c_f),   v_rel = v_slip / v_trans
    mu      = s(v_rel) (mu_d + 2 (mu_s - mu_d) / (1 + v_rel^2)) + mu_v v_slip
    F       = -f_HC n - f_HC mu v_t / v_slip       force on the sphere (N)

OpenSim has ``s(x) = min(x, 1)``; sinew uses (``b_f`` = ``transition_smoothing``)::

    s(x) = x + (1 - x) (1 - tanh(b_f (1 - x))) / 2

which is C-infinity, equals 1 at x = 1, has ``|s''| <= b_f``, and differs from ``min(x, 1)``
by at most ``0.1392 / b_f`` (at ``|x - 1| = 0.64 / b_f``) and by less than
``|x - 1| exp(-2 b_f |x - 1|)`` everywhere: below 6e-7 for ``|x - 1| >= 0.7`` with the
default ``b_f = 10``. The friction force therefore differs from OpenSim's by at most 1.4 %
of ``mu f_HC`` near ``v_slip = v_trans`` and agrees to 1e-6 outside ``0.3 < v_rel < 1.7``.
With ``c = 0`` the Hunt–Crossley factor is 1, as in OpenSim (where ``tanh(+inf) = 1``).

Where the force acts
--------------------
OpenSim applies ``F`` to the sphere's body at the body station coincident with ``p`` and
``-F`` to the half-space's body at the same ground point; it applies no pure torque (the
"torque" record values are the moments of these forces about each body's origin). So
applying the returned ``force`` at the returned ``point`` on the sphere's body reproduces
OpenSim's wrench exactly.

The sphere's material velocity at ``p`` is ``v_c + omega x (p - c)``: it includes the
body's angular velocity ``omega``. Pass ``angular_velocity`` (or use
``contact_function(..., angular_velocity_input=True)``) to match OpenSim for a rotating
body; without it, ``omega = 0`` is assumed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import SimpleNamespace
from typing import Union

import casadi as ca
import numpy as np

ArrayLike = Union[np.ndarray, list, tuple, ca.DM, ca.SX, ca.MX]


@dataclass(frozen=True)
class SmoothContactParameters:
    """Parameters of one smooth sphere–half-space contact element.

    Defaults are OpenSim 4.6's ``SmoothSphereHalfSpaceForce`` property defaults (mostly
    zeros, i.e. a frictionless, undamped and very soft contact); ``2D_gait.osim`` uses
    ``stiffness=3067776, dissipation=2, static_friction=dynamic_friction=0.8,
    viscous_friction=0.5, transition_velocity=0.2``.

    Parameters
    ----------
    radius : float
        Sphere radius ``R`` (m).
    stiffness : float
        Plane-strain modulus ``E`` (N/m^2). OpenSim default 1.
    dissipation : float
        Hunt–Crossley dissipation ``c`` (s/m). OpenSim default 0.
    static_friction, dynamic_friction : float
        Coefficients ``mu_s``, ``mu_d`` (-). OpenSim default 0.
    viscous_friction : float
        Coefficient ``mu_v`` (s/m): friction grows by ``mu_v * v_slip``. OpenSim default 0.
    transition_velocity : float
        Slip speed ``v_trans`` (m/s) at which friction saturates. OpenSim default 0.01.
    constant_contact_force : float
        Regularisation ``c_f`` added under the square roots of ``delta^2`` (m^2) and
        ``|v_t|^2`` (m^2/s^2); OpenSim documents it as "(N)". OpenSim default 1e-5.
    hertz_smoothing : float
        Steepness ``b_d`` (1/m) of the tanh switching the Hertz force on. OpenSim default 300.
    hunt_crossley_smoothing : float
        Steepness ``b_v`` (s/m) of the tanh switching the Hunt–Crossley force off for
        fast separation. OpenSim default 50.
    transition_smoothing : float
        Steepness ``b_f`` (-) of the tanh replacing OpenSim's ``min(v_rel, 1)``; sinew only.
        Larger is closer to OpenSim but has a larger Hessian (``|s''| <= b_f``). Default 10.
    """

    radius: float
    stiffness: float = 1.0
    dissipation: float = 0.0
    static_friction: float = 0.0
    dynamic_friction: float = 0.0
    viscous_friction: float = 0.0
    transition_velocity: float = 0.01
    constant_contact_force: float = 1e-5
    hertz_smoothing: float = 300.0
    hunt_crossley_smoothing: float = 50.0
    transition_smoothing: float = 10.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"SmoothContactParameters.{f.name} must be finite and >= 0, got {value}")
        for name in ("radius", "transition_velocity", "constant_contact_force", "transition_smoothing"):
            if getattr(self, name) <= 0:
                raise ValueError(f"SmoothContactParameters.{name} must be > 0, got {getattr(self, name)}")


def smooth_saturation(x: ArrayLike, smoothing: float) -> ArrayLike:
    """Smooth replacement of ``min(x, 1)``: ``x + (1 - x) (1 - tanh(b (1 - x))) / 2``.

    Parameters
    ----------
    x : float or casadi expression
        Argument (-).
    smoothing : float
        Steepness ``b`` (-); the deviation from ``min(x, 1)`` is at most ``0.1392 / b``.

    Returns
    -------
    float or casadi expression
        Same type as ``x`` (numpy for numpy input).
    """
    tanh = ca.tanh if isinstance(x, (ca.SX, ca.MX, ca.DM)) else np.tanh
    return x + 0.5 * (1 - x) * (1 - tanh(smoothing * (1 - x)))


def half_space_normal_from_frame(rotation_matrix: ArrayLike) -> ArrayLike:
    """Normal of a ContactHalfSpace in ground, as OpenSim/Simbody define it.

    Parameters
    ----------
    rotation_matrix : (3, 3) array or casadi matrix
        Orientation of the ContactHalfSpace frame in ground (columns are its axes), i.e.
        ``R_ground_body @ R_offset_frame @ R(orientation)``.

    Returns
    -------
    (3,) array or (3, 1) casadi matrix
        The frame's x axis in ground (-): the unit normal pointing into the half-space
        (``(0, -1, 0)`` for the floor of ``2D_gait.osim``, orientation ``0 0 -pi/2``).
    """
    if isinstance(rotation_matrix, (ca.SX, ca.MX, ca.DM)):
        return rotation_matrix[:, 0]
    return np.asarray(rotation_matrix, dtype=float)[:, 0].copy()


def sphere_half_space_force(
    params: SmoothContactParameters,
    center: ArrayLike,
    center_velocity: ArrayLike,
    plane_origin: ArrayLike,
    plane_normal: ArrayLike,
    plane_velocity: ArrayLike | None = None,
    angular_velocity: ArrayLike | None = None,
) -> tuple[ArrayLike, ArrayLike]:
    """Contact force on the sphere and the point where it acts.

    Parameters
    ----------
    params : SmoothContactParameters
        Contact parameters.
    center : (3,)
        Sphere centre in ground (m).
    center_velocity : (3,)
        Velocity of the sphere centre in ground (m/s).
    plane_origin : (3,)
        Any point of the half-space boundary plane, in ground (m).
    plane_normal : (3,)
        Normal pointing into the half-space (-), see :func:`half_space_normal_from_frame`;
        it is normalised here.
    plane_velocity : (3,), optional
        Velocity of the half-space's material point at the contact point (m/s); zero if
        omitted (half-space fixed to ground).
    angular_velocity : (3,), optional
        Angular velocity of the sphere's body in ground (rad/s); zero if omitted. OpenSim
        includes it through the velocity of the body station at the contact point.

    Returns
    -------
    force : (3,)
        Force on the sphere's body, ground axes (N). Minus it acts on the half-space.
    point : (3,)
        Contact point in ground (m) where OpenSim applies ``force``: on the sphere's
        centre-to-plane normal, midway between sphere surface and plane.

    Notes
    -----
    Polymorphic: casadi SX/MX inputs give (3, 1) expressions of that type; numeric inputs
    give numpy arrays of shape (3,).
    """
    inputs = [center, center_velocity, plane_origin, plane_normal, plane_velocity, angular_velocity]
    symbolic = [x for x in inputs if isinstance(x, (ca.SX, ca.MX))]
    kind = type(symbolic[0]) if symbolic else ca.DM
    c, vc, o, n, vh, w = (None if x is None else _as_column(x, kind) for x in inputs)

    force, point = _force_and_point(params, c, vc, o, n, vh, w)
    if kind is ca.DM:
        return np.asarray(force, dtype=float).ravel(), np.asarray(point, dtype=float).ravel()
    return force, point


def contact_function(
    params: SmoothContactParameters, name: str = "contact", angular_velocity_input: bool = False
) -> ca.Function:
    """The contact element as a casadi Function built once from SX.

    Parameters
    ----------
    params : SmoothContactParameters
        Contact parameters (baked in as constants).
    name : str
        Name of the Function.
    angular_velocity_input : bool
        If True, a fifth input ``angular_velocity`` (3, rad/s, ground) of the sphere's
        body is appended; needed to match OpenSim when that body rotates.

    Returns
    -------
    casadi.Function
        ``name(center[3] m, center_velocity[3] m/s, plane_origin[3] m, plane_normal[3] -
        [, angular_velocity[3] rad/s]) -> (force[3] N, point[3] m)``, all in ground, with the
        conventions of :func:`sphere_half_space_force` (half-space at rest).
    """
    names = ["center", "center_velocity", "plane_origin", "plane_normal"]
    if angular_velocity_input:
        names.append("angular_velocity")
    symbols = [ca.SX.sym(n, 3) for n in names]
    w = symbols[4] if angular_velocity_input else None
    force, point = sphere_half_space_force(params, *symbols[:4], angular_velocity=w)
    return ca.Function(name, symbols, [force, point], names, ["force", "point"])


def _as_column(x: ArrayLike, kind: type) -> ca.SX | ca.MX | ca.DM:
    """``x`` as a (3, 1) casadi matrix of type ``kind``."""
    if not isinstance(x, (ca.SX, ca.MX, ca.DM)):
        x = ca.DM(np.asarray(x, dtype=float).reshape(3, 1))
    if x.shape != (3, 1):
        x = ca.reshape(x, 3, 1)
    return kind(x)


def _force_and_point(p: SmoothContactParameters, c, vc, o, n, vh, w):
    """Simbody's ``SmoothSphereHalfSpaceForceImpl::calcForce`` with a smooth ``min``."""
    R = p.radius
    n = n / ca.norm_2(n)

    # Indentation and contact point (midway between the two surfaces).
    delta = ca.dot(c - o, n) + R
    point = c + (R - 0.5 * delta) * n

    # Relative velocity of the material points at the contact point.
    v = vc
    if w is not None:
        v = v + ca.cross(w, point - c)
    if vh is not None:
        v = v - vh
    v_normal = ca.dot(v, n)
    v_tangent = v - v_normal * n

    # Hertz force with a tanh switch of the indentation.
    k = 0.5 * p.stiffness ** (2.0 / 3.0)
    f_hertz = (4.0 / 3.0) * k * (R * k) ** 0.5 * ca.sqrt(delta**2 + p.constant_contact_force) ** 1.5
    f_hertz = f_hertz * (0.5 + 0.5 * ca.tanh(p.hertz_smoothing * delta))

    # Hunt–Crossley dissipation, switched off for separation faster than 2 / (3 c).
    if isinstance(p.dissipation, (ca.SX, ca.MX)) or p.dissipation > 0:
        d = p.dissipation
        f_normal = f_hertz * (1 + 1.5 * d * v_normal)
        f_normal = f_normal * (0.5 + 0.5 * ca.tanh(p.hunt_crossley_smoothing * (v_normal + 2.0 / (3.0 * d))))
    else:
        f_normal = f_hertz

    # Friction: static/dynamic (Stribeck-like) and viscous, along the tangential slip.
    v_slip = ca.sqrt(ca.dot(v_tangent, v_tangent) + p.constant_contact_force)
    v_rel = v_slip / p.transition_velocity
    mu_stribeck = p.dynamic_friction + 2 * (p.static_friction - p.dynamic_friction) / (1 + v_rel**2)
    mu = smooth_saturation(v_rel, p.transition_smoothing) * mu_stribeck + p.viscous_friction * v_slip
    f_friction = f_normal * mu

    # Simbody's `force` acts on the half-space; the sphere gets its opposite.
    force_on_half_space = f_normal * n + f_friction * v_tangent / v_slip
    return -force_on_half_space, point


#: sphere quantities that may be symbolic (:func:`contact_forces_function`'s ``parameters``;
#: dissipation only where the model's is > 0): SmoothContactParameters fields, and the centre's
#: body-frame coordinates ``location/x|y|z`` (m)
SYMBOLIC_CONTACT = ("radius", "stiffness", "dissipation", "static_friction", "dynamic_friction",
                    "viscous_friction", "location/x", "location/y", "location/z")


def contact_forces_function(skeleton, name: str = "contact_forces",
                            parameters: Sequence[tuple[int, str]] = ()) -> ca.Function:
    """All contact spheres of a model as one Function of the skeleton state.

    Parameters
    ----------
    skeleton : ocp.model.skeleton.Skeleton
        Its ``spec.contact_spheres`` and ``spec.half_spaces`` are used; each sphere's
        parameters are the model file's, with OpenSim's defaults for the rest.
    name : str
        Name of the Function.
    parameters : sequence of (sphere index, quantity)
        Quantities (:data:`SYMBOLIC_CONTACT`) that become the entries of a third input ``c``,
        in this order (e.g. ``(0, "location/y")``, ``(2, "radius")``).

    Returns
    -------
    casadi.Function
        ``name(q, v) -> (force[3 x n_spheres] N, point[3 x n_spheres] m, wrench[6 x n_bodies])``
        in ground. ``wrench`` holds, per body in ``skeleton.body_names`` order, the contact
        wrenches about the ground origin (``[force; moment]``): each sphere's force acts on the
        sphere's body at its contact point and minus it on the half-space's body. Pass it
        as the ``wrench`` input of ``skeleton.inverse_dynamics`` / ``forward_dynamics``.
    """
    from .skeleton import point_force_wrench

    spec = skeleton.spec
    half_spaces = {h.name: h for h in spec.half_spaces}
    q = ca.SX.sym("q", skeleton.n_q)
    v = ca.SX.sym("v", skeleton.n_q)
    c = ca.SX.sym("c", len(parameters))
    nb = len(skeleton.body_names)
    wrench = ca.SX.zeros(6, nb)
    forces, points = [], []
    for i, sphere in enumerate(spec.contact_spheres):
        hs = half_spaces[sphere.half_space]
        params = SmoothContactParameters(**sphere.parameters)
        mine = {key: c[k] for k, (j, key) in enumerate(parameters) if j == i}
        unknown = sorted(set(mine) - set(SYMBOLIC_CONTACT))
        if unknown:
            raise ValueError(f"contact sphere '{sphere.name}': {unknown} cannot be symbolic; "
                             f"those that can: {', '.join(SYMBOLIC_CONTACT)}")
        if any(key.startswith("location/") for key in mine):
            location = ca.SX(ca.DM(sphere.location))
            for k, axis in enumerate("xyz"):
                location[k] = mine.get(f"location/{axis}", location[k])
            R_body = skeleton.frame_rotation(sphere.body)(q)
            v_body, omega = skeleton.frame_velocity(sphere.body)(q, v)
            center = skeleton.frame_position(sphere.body)(q) + ca.mtimes(R_body, location)
            v_center = v_body + ca.cross(omega, ca.mtimes(R_body, location))
        else:
            center = skeleton.frame_position(sphere.name)(q)
            v_center, omega = skeleton.frame_velocity(sphere.name)(q, v)
        if any(not key.startswith("location/") for key in mine):
            values = {f.name: getattr(params, f.name) for f in fields(params)}
            values.update({key: x for key, x in mine.items() if not key.startswith("location/")})
            params = SimpleNamespace(**values)
        origin = skeleton.frame_position(hs.name)(q)
        normal = half_space_normal_from_frame(skeleton.frame_rotation(hs.name)(q))
        # velocity of the half-space's material point at the contact point: needs the point
        # first, so evaluate with the plane at rest, then (if the plane moves) again.
        force, point = sphere_half_space_force(params, center, v_center, origin, normal,
                                               angular_velocity=omega)
        if hs.body != "ground":
            v_origin, omega_hs = skeleton.frame_velocity(hs.name)(q, v)
            v_plane = v_origin + ca.cross(omega_hs, point - origin)
            force, point = sphere_half_space_force(params, center, v_center, origin, normal,
                                                   plane_velocity=v_plane, angular_velocity=omega)
        w = point_force_wrench(point, force)
        wrench[:, skeleton.body_names.index(sphere.body)] += w
        if hs.body != "ground":
            wrench[:, skeleton.body_names.index(hs.body)] -= w
        forces.append(force)
        points.append(point)
    inputs, names = ([q, v, c], ["q", "v", "c"]) if parameters else ([q, v], ["q", "v"])
    return ca.Function(name, inputs, [ca.horzcat(*forces) if forces else ca.SX(3, 0),
                                      ca.horzcat(*points) if points else ca.SX(3, 0), wrench],
                       names, ["force", "point", "wrench"])


def place_on_ground(skeleton, names, X: np.ndarray, options: dict) -> None:
    """Shift the ``vertical`` coordinate at every grid point so that the lowest contact sphere
    penetrates the ground plane (through the origin, normal to gravity) by ``penetration`` (m),
    and, with ``horizontal``/``anchor``, the ``horizontal`` coordinate so that the anchor frame
    keeps its initial horizontal position (feet that neither float nor slide). In place."""
    rows = [names.index(f"/q/{c}") if f"/q/{c}" in names else None for c in skeleton.coordinate_names]
    spheres = skeleton.spec.contact_spheres
    if not spheres:
        raise ValueError("guess.ground_contact: the model has no contact spheres")
    g = np.asarray(skeleton.spec.gravity, float)
    up = -g / np.linalg.norm(g)
    iv = names.index(options["vertical"])
    ih = names.index(options["horizontal"]) if "horizontal" in options else None
    horizontal = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    positions = [skeleton.frame_position(sp.name) for sp in spheres]
    anchor = skeleton.frame_position(options["anchor"]) if "anchor" in options else None
    x0 = None
    for k in range(X.shape[1]):
        q = np.array([X[r, k] if r is not None else 0.0 for r in rows])
        low = min(float(up @ np.asarray(f(q)).ravel()) - sp.parameters["radius"] for f, sp in zip(positions, spheres))
        X[iv, k] -= low + options["penetration"]
        if anchor is not None:
            q[rows.index(iv)] = X[iv, k]
            x = float(horizontal @ np.asarray(anchor(q)).ravel())
            x0 = x if x0 is None else x0
            X[ih, k] -= x - x0
