"""Muscle paths: muscle–tendon lengths, lengthening speeds and moment arms as CasADi Functions.

:class:`MusclePaths` turns the paths of a model's muscles (:class:`~ocp.model.spec.MuscleSpec`,
read from an OpenSim ``GeometryPath``) into named, cached CasADi Functions of the skeleton's
coordinates ``q``, vectorised over the muscles (row ``i`` is muscle ``i``):

* ``lengths(q) -> l_MT`` (n_muscles × 1, m): path length, OpenSim's ``Muscle::getLength``;
* ``speeds(q, v) -> v_MT`` (n_muscles × 1, m/s, positive = lengthening): ``∂l/∂q · v`` by
  algorithmic differentiation, OpenSim's ``getLengtheningSpeed``;
* ``moment_arms(q) -> r`` (n_muscles × n_q, m or -): ``r = -∂l/∂q`` (OpenSim's sign
  convention, ``Muscle::computeMomentArm`` with every coordinate independent). Columns are
  sinew's coordinates, which are OpenSim's (matched by name).

The path is smooth (C² or better) in ``q`` wherever OpenSim's is, and smooth everywhere else
at the price of documented, bounded deviations (``docs/paths.md``):

Fixed points
    ``PathPoint``: a point fixed on a body. The length is the sum of the distances between
    consecutive points.
Moving points
    ``MovingPathPoint``: each location component is a function (:mod:`ocp.model.functions`) of
    a coordinate. OpenSim clamps the coordinate to its range before evaluating the function;
    sinew does not (the functions continue smoothly), which is identical inside the ranges.
Conditional points
    ``ConditionalPathPoint``: part of the path while its coordinate is in ``range`` (OpenSim:
    ``lo - 1e-5 <= q_c <= hi + 1e-5``). OpenSim's length jumps by ``Δ`` when the point
    switches (``Δ = |A C| + |C B| - |A B| >= 0`` for a point ``C`` between ``A`` and ``B``);
    sinew blends the paths with and without the point with a smooth gate
    ``g = G((q_c - c_lo) / w_lo) G((c_hi - q_c) / w_hi)`` (``G`` the plateau step of
    :func:`plateau_step`: 0 below -1, 1 above 1, C⁴, largest slope :data:`PLATEAU_SLOPE`).
    With gates ``g_k`` (1 for other points) the length is the multilinear blend over all point
    pairs ``(i, j)`` that can be consecutive::

        l = Σ_(i<j) g_i g_j Π_(i<k<j) (1 - g_k) |p_i - p_j|      (k: conditional points only)

    which is exact when the gates are 0 or 1, i.e. outside every switch's band ``[c - w, c +
    w]``. Inside a band, an isolated point gives ``l = l_OpenSim + (g - H) Δ`` (``H``
    OpenSim's step), so the length is within ``Δ / 2`` of OpenSim's, and the moment arm is
    the blend ``g r_on + (1 - g) r_off`` of OpenSim's moment arms with and without the point
    plus the gate's slope term ``Δ ∂g/∂q_c``. Each switch gets its own band
    (:attr:`MusclePaths.switches`): the half-width ``w`` is the smallest (at least
    :data:`CONDITIONAL_WIDTH`, at most :data:`CONDITIONAL_MAX_WIDTH` and half the conditional
    range) for which that slope term stays below :data:`CONDITIONAL_SLOPE` over sampled poses
    of the other coordinates, and the length within ``max(1 mm, Δ / 2)`` of OpenSim's; the band
    is centred on OpenSim's switch ``c = lo - 1e-5`` (or ``hi + 1e-5``), or, where no centred
    band meets both bounds, moved by up to ``0.6 w`` (:meth:`MusclePaths._switch`). A switch at
    or beyond the end of the coordinate's range has its band moved outward so that it does not
    reach into the range (there the point is then exactly on or off, as in OpenSim).
    ``docs/paths.md`` lists the bands of the shipped models and what they achieve against
    OpenSim.
Wraps
    ``PathWrap`` over a ``WrapCylinder``, ``WrapSphere`` or ``WrapEllipsoid``, with the smooth
    geometry of :mod:`ocp.model.wrapping` in the wrap object's frame. OpenSim decides at every
    pose which path segment a wrap object applies to (the first segment within the PathWrap's
    ``range`` whose straight line intersects the object, else the one whose length changes
    least); that choice jumps, so sinew fixes it once per muscle and wrap: the segment (within
    the range) that passes closest to the wrap object at the model's default pose, distances
    measured in the wrap frame relative to the object's size (cylinder: distance to its axis
    segment over the radius; sphere: to the centre over the radius; ellipsoid: in coordinates
    where it is the unit sphere). ``wrap_segments=`` overrides the choice. Several wraps on one
    segment are applied in the order in which their centres project onto the segment at the
    default pose, by a fixed number of unrolled Gauss–Seidel sweeps (``wrap_sweeps``), each
    wrap spanning the gap between the neighbouring wraps' exit/entry points (see
    :meth:`MusclePaths._chain_length`); OpenSim iterates the same way (up to 8 times, until
    the length changes by less than 0.5 mm). OpenSim's finite cylinder ``length`` (no wrap
    when both tangent points lie beyond the cylinder's ends) is not modelled: sinew's cylinder
    is infinite. ``WrapTorus`` is read but not supported here (``NotImplementedError``).

Smoothness of ``|p_i - p_j|``: a distance is not differentiable where two points coincide;
muscle path points never do.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
from collections.abc import Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np

from .skeleton import GROUND, Skeleton
from .spec import MuscleSpec, PathPointSpec, WrapSpec

__all__ = ["CONDITIONAL_MAX_WIDTH", "CONDITIONAL_SLOPE", "CONDITIONAL_TOLERANCE", "CONDITIONAL_WIDTH",
           "MusclePaths", "PLATEAU_SLOPE", "PolynomialPaths", "Switch", "fit_polynomial_paths",
           "muscle_parameters", "plateau_step", "smooth_step"]

#: OpenSim's ConditionalPathPoint tolerance on the ends of its range (rad or m).
CONDITIONAL_TOLERANCE = 1e-5
#: Smallest half-width ``w`` of the smooth gate of a ConditionalPathPoint, by the coordinate's
#: motion type (rad for rotational coordinates, m for translational ones).
CONDITIONAL_WIDTH = {"rotational": 0.01, "translational": 0.001}
#: Largest half-width of a ConditionalPathPoint gate (rad, m).
CONDITIONAL_MAX_WIDTH = {"rotational": 0.5, "translational": 0.05}
#: Largest moment arm (m; or - for a translational coordinate) that a gate's slope may add,
#: ``Δ ∂g/∂q_c`` over the band: 4 mm, 1 mm below the 5 mm that issue 18 allows.
CONDITIONAL_SLOPE = 0.004
#: Poses (besides the default pose) of the other coordinates over which a switch's length jump
#: is sampled to choose its band (:meth:`MusclePaths._jump_tables`).
SWITCH_SAMPLES = 15
#: A band moved off OpenSim's switch is used only if its errors are within this factor of the
#: bounds (see :meth:`MusclePaths._switch`).
SHIFT_ACCEPT = 2.0
#: Switch bands already computed in this process, by a digest of the model and muscles.
_SWITCH_CACHE: dict[str, dict] = {}
#: Fraction of the band taken by each of the plateau step's two smooth ramps.
PLATEAU_RAMP = 0.25
#: Largest slope dG/du of :func:`plateau_step` (septic smoothstep: 35/32).
PLATEAU_SLOPE = 0.5 / (1 - PLATEAU_RAMP)
#: Wrap gates (see :meth:`MusclePaths._wrap_segment`): margin of the "point inside the object"
#: gate (relative to the object's size), half-width of the cylinder-end gate (relative to the
#: cylinder's length) and of the sphere/ellipsoid quadrant-side gate (unit-sphere units).
INSIDE_MARGIN = 0.002
CYLINDER_END_WIDTH = 0.05
QUADRANT_SIDE_WIDTH = 0.1
QUADRANT_SIDE_OFFSET = 0.5
#: Random poses (besides the default pose) used to choose the segment of each PathWrap.
WRAP_SAMPLES = 100


def smooth_step(u):
    """Septic smoothstep: 0 for ``u <= -1``, 1 for ``u >= 1``, C³ (as :mod:`ocp.model.wrapping`).

    Floats / numpy in gives numpy out; CasADi in gives a CasADi expression.
    """
    if isinstance(u, (ca.SX, ca.MX, ca.DM)):
        t = ca.fmin(ca.fmax(0.5 * (u + 1), 0), 1)
    else:
        t = np.clip(0.5 * (np.asarray(u, dtype=float) + 1), 0.0, 1.0)
    return t**4 * (35 - 84 * t + 70 * t**2 - 20 * t**3)


def _ramp_integral(t):
    """∫_0^t of the septic smoothstep in t ∈ [0, 1] (0 at 0, 1/2 at 1)."""
    return t**5 * (7 - 14 * t + 10 * t**2 - 2.5 * t**3)


def plateau_step(u):
    """Plateau step: 0 for ``u <= -1``, 1 for ``u >= 1``, C⁴, with a constant largest slope.

    Its derivative rises over the first :data:`PLATEAU_RAMP` of the band ``[-1, 1]`` as the septic
    smoothstep, stays at :data:`PLATEAU_SLOPE` (2/3, against 35/32 for :func:`smooth_step`) and
    falls symmetrically, so a gate of half-width ``w`` adds at most ``(2/3) Δ / w`` to a moment
    arm. Floats / numpy in gives numpy out; CasADi in gives a CasADi expression.
    """
    rho = PLATEAU_RAMP
    if isinstance(u, (ca.SX, ca.MX, ca.DM)):
        clip = lambda x, a, b: ca.fmin(ca.fmax(x, a), b)  # noqa: E731
    else:
        u = np.asarray(u, dtype=float)
        clip = np.clip
    v = 0.5 * (u + 1)
    rise = rho * _ramp_integral(clip(v / rho, 0.0, 1.0))
    flat = clip(v - rho, 0.0, 1 - 2 * rho)
    fall = rho * (0.5 - _ramp_integral(clip((1 - v) / rho, 0.0, 1.0)))
    return (rise + flat + fall) / (1 - rho)


def plateau_slope(u) -> np.ndarray:
    """dG/du of :func:`plateau_step` (numpy)."""
    rho = PLATEAU_RAMP
    v = 0.5 * (np.asarray(u, dtype=float) + 1)
    t = np.clip(np.minimum(v, 1 - v) / rho, 0.0, 1.0)
    return 0.5 * smooth_step(2 * t - 1) / (1 - rho)


def _interpolate(grid: np.ndarray, x: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Linear interpolation of every row of ``rows`` (sampled on ``grid``) at ``x`` (rows × len(x))."""
    k = np.clip(np.searchsorted(grid, x) - 1, 0, len(grid) - 2)
    t = (x - grid[k]) / (grid[k + 1] - grid[k])
    return rows[:, k] * (1 - t) + rows[:, k + 1] * t


def muscle_parameters(muscles, where: str = "muscles"):
    """:class:`~ocp.model.muscles.MuscleParameters` of MuscleSpecs (or of a ModelSpec's muscles)."""
    from .muscles import MuscleParameters

    muscles = getattr(muscles, "muscles", muscles)
    return MuscleParameters.from_records([m.parameter_record() for m in muscles], where=where)


# ---------------------------------------------------------------------------------------------
# Geometry helpers (numpy, for the static wrap-segment choice)
# ---------------------------------------------------------------------------------------------
def _segment_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> float:
    """Smallest distance between segments [a, b] and [c, d] (c == d: a point)."""
    u, v, w = b - a, d - c, a - c
    uu, vv, uv, uw, vw = u @ u, v @ v, u @ v, u @ w, v @ w
    best = np.inf
    candidates = [(0.0, None), (1.0, None), (None, 0.0), (None, 1.0)]
    den = uu * vv - uv * uv
    if den > 1e-18 * max(uu * vv, 1e-300):
        candidates.append(((uv * vw - vv * uw) / den, None))
    for s, t in candidates:
        if s is None:  # fixed t, best s
            s = float(np.clip((uv * t - uw) / uu, 0, 1)) if uu > 0 else 0.0
        s = float(np.clip(s, 0, 1))
        t = float(np.clip((uv * s + vw) / vv, 0, 1)) if vv > 0 else 0.0
        s = float(np.clip((uv * t - uw) / uu, 0, 1)) if uu > 0 else 0.0
        best = min(best, float(np.linalg.norm(a + s * u - c - t * v)))
    return best


def _wrap_closeness(wrap: WrapSpec, p: np.ndarray, s: np.ndarray) -> float:
    """Distance of segment [p, s] (wrap frame) from the wrap object, relative to its size."""
    if wrap.type == "cylinder":
        half = 0.5 * (wrap.length or 0.0)
        return _segment_distance(p, s, np.array([0, 0, -half]), np.array([0, 0, half])) / wrap.radius
    if wrap.type == "sphere":
        return _segment_distance(p, s, np.zeros(3), np.zeros(3)) / wrap.radius
    if wrap.type == "ellipsoid":
        r = np.asarray(wrap.dimensions, dtype=float)
        return _segment_distance(p / r, s / r, np.zeros(3), np.zeros(3))
    r = wrap.outer_radius or 1.0
    return _segment_distance(p, s, np.zeros(3), np.zeros(3)) / r


def _intersects(wrap: WrapSpec, p: np.ndarray, s: np.ndarray) -> bool:
    """Whether segment [p, s] (wrap frame) passes through the wrap object (both ends outside)."""
    if wrap.type == "cylinder":
        a, b = p[:2], s[:2]
        if min(np.linalg.norm(a), np.linalg.norm(b)) <= wrap.radius:
            return False
        d = b - a
        t = float(np.clip(-(a @ d) / max(d @ d, 1e-300), 0, 1))
        z = p[2] + t * (s[2] - p[2])
        return bool(np.linalg.norm(a + t * d) < wrap.radius and abs(z) <= 0.5 * wrap.length)
    scale = np.asarray(wrap.dimensions, dtype=float) if wrap.type == "ellipsoid" else \
        np.full(3, wrap.radius if wrap.type == "sphere" else (wrap.outer_radius or 1.0))
    a, b = p / scale, s / scale
    if min(np.linalg.norm(a), np.linalg.norm(b)) <= 1:
        return False
    return _segment_distance(a, b, np.zeros(3), np.zeros(3)) < 1


def _projection(wrap_origin: np.ndarray, p: np.ndarray, s: np.ndarray) -> float:
    d = s - p
    return float((wrap_origin - p) @ d / max(d @ d, 1e-300))


# ---------------------------------------------------------------------------------------------
# Muscle paths
# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class WrapAssignment:
    """Which path segment a PathWrap applies to in sinew (0-based path point indices)."""

    muscle: str
    wrap_object: str
    segment: tuple[int, int]
    order: int  # position among the wraps of that segment (0 = nearest the first point)


@dataclasses.dataclass(frozen=True)
class Switch:
    """One end of a ConditionalPathPoint's range and the band of its smooth gate.

    ``end`` is ``"lo"`` (the point is on above ``at``) or ``"hi"`` (on below ``at``); ``at`` is
    OpenSim's switch (range end ∓ 1e-5), ``centre`` and ``half_width`` sinew's band (rad or m).
    ``jump_mm`` is the largest length jump Δ sampled in the band (mm), ``excess_mm`` the largest
    amount (mm) by which the moment arm leaves the interval between OpenSim's moment arms with
    and without the point there; ``in_range`` tells whether the switch lies inside the
    coordinate's range.
    """

    muscle: str
    point: str
    coordinate: str
    end: str
    at: float
    centre: float
    half_width: float
    jump_mm: float
    excess_mm: float
    in_range: bool


class MusclePaths:
    """Named, cached CasADi Functions of muscle paths (see the module docstring).

    Parameters
    ----------
    skeleton : Skeleton
        The model's skeleton; path points are on its bodies (or on ground).
    muscles : sequence of MuscleSpec, optional
        Default: all muscles of ``skeleton.spec``.
    conditional_width : float or dict, optional
        A fixed half-width of every ConditionalPathPoint gate, centred on OpenSim's switch: one
        number (rad or m) for all, or a dict by motion type. Default: each switch its own band
        (:attr:`switches`, see the module docstring).
    wrap_smoothing : float, optional
        Half-width (rad of wrap angle) of the straight-to-wrapped transition
        (``ocp.model.wrapping.DEFAULT_SMOOTHING`` by default).
    wrap_segments : mapping, optional
        ``{(muscle, wrap_object): i}``: apply that wrap to the segment from path point ``i`` to
        ``i + 1`` (0-based) instead of the automatic choice.
    wrap_sweeps : int
        Gauss–Seidel sweeps for segments with several wraps (default 3).
    """

    def __init__(self, skeleton: Skeleton, muscles: Sequence[MuscleSpec] | None = None, *,
                 conditional_width: float | Mapping[str, float] | None = None,
                 wrap_smoothing: float | None = None,
                 wrap_segments: Mapping[tuple[str, str], int] | None = None,
                 wrap_sweeps: int = 3):
        self.skeleton = skeleton
        self.muscles: tuple[MuscleSpec, ...] = tuple(skeleton.spec.muscles if muscles is None else muscles)
        self.names: tuple[str, ...] = tuple(m.name for m in self.muscles)
        self.n_muscles = len(self.muscles)
        self.coordinate_names = skeleton.coordinate_names
        self.n_q = skeleton.n_q
        motions = {c.name: c.motion for c in skeleton.spec.coordinates}
        self._adaptive = conditional_width is None
        if conditional_width is None:
            widths = dict(CONDITIONAL_WIDTH)
        elif isinstance(conditional_width, Mapping):
            widths = {**CONDITIONAL_WIDTH, **conditional_width}
        else:
            widths = {k: float(conditional_width) for k in CONDITIONAL_WIDTH}
        self._width = {name: widths[m] for name, m in motions.items()}
        self._max_width = {name: CONDITIONAL_MAX_WIDTH[m] for name, m in motions.items()}
        self.wrap_smoothing = wrap_smoothing
        self.wrap_sweeps = int(wrap_sweeps)
        self.wrap_objects: dict[str, WrapSpec] = {w.name: w for w in skeleton.spec.wrap_objects}
        self._check(wrap_segments or {})
        self.wrap_assignments: tuple[WrapAssignment, ...] = self._assign_wraps(dict(wrap_segments or {}))
        self._cache: dict[str, ca.Function] = {}

    # ------------------------------------------------------------------ checks
    def _check(self, wrap_segments) -> None:
        bodies = {GROUND, *self.skeleton.body_names}
        coords = {c.name for c in self.skeleton.spec.coordinates}
        for m in self.muscles:
            for p in m.path_points:
                if p.body not in bodies:
                    raise KeyError(f"muscle '{m.name}': path point '{p.name}' is on unknown body '{p.body}'")
                for c in p.coordinates:
                    if c not in coords:
                        raise KeyError(f"muscle '{m.name}': path point '{p.name}' uses unknown coordinate '{c}'")
            for w in m.wraps:
                if w.wrap_object not in self.wrap_objects:
                    raise KeyError(f"muscle '{m.name}': unknown wrap object '{w.wrap_object}'")
                if self.wrap_objects[w.wrap_object].type == "torus":
                    raise NotImplementedError(f"muscle '{m.name}': wrapping over the WrapTorus "
                                              f"'{w.wrap_object}' is not supported")
        names = set(self.names)
        for (muscle, wrap), segment in wrap_segments.items():
            if muscle not in names:
                raise KeyError(f"wrap_segments: no muscle '{muscle}'")
            m = self.muscles[self.names.index(muscle)]
            if wrap not in [w.wrap_object for w in m.wraps]:
                raise KeyError(f"wrap_segments: muscle '{muscle}' does not wrap over '{wrap}'")
            if not 0 <= int(segment) < len(m.path_points) - 1:
                raise ValueError(f"wrap_segments: segment {segment} of muscle '{muscle}' is not in "
                                 f"[0, {len(m.path_points) - 2}]")

    # ------------------------------------------------------------------ wrap segments
    @functools.cached_property
    def _body_pose_function(self) -> ca.Function:
        """q -> (origins 3 × n_bodies, rotations 3 × 3 n_bodies) of all bodies, in ground."""
        q = ca.SX.sym("q", self.n_q)
        sk = self.skeleton
        origins = [sk.frame_position(b)(q) for b in sk.body_names]
        rotations = [sk.frame_rotation(b)(q) for b in sk.body_names]
        return ca.Function("body_poses", [q], [ca.hcat(origins), ca.hcat(rotations)])

    def _numeric_poses(self, q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        o, R = (np.asarray(x) for x in self._body_pose_function(q))
        out = {GROUND: (np.zeros(3), np.eye(3))}
        for k, b in enumerate(self.skeleton.body_names):
            out[b] = (o[:, k], R[:, 3 * k:3 * k + 3])
        return out

    def _numeric_point(self, p: PathPointSpec, q: np.ndarray, poses) -> np.ndarray:
        o, R = poses[p.body]
        local = self._local_location(p, lambda c: float(self.coordinate_value(c, q)))
        return o + R @ np.asarray(local, dtype=float).ravel()

    @staticmethod
    def _numeric_wrap_frame(wrap: WrapSpec, poses):
        o, R = poses[wrap.body]
        T = wrap.frame.matrix()
        return o + R @ T[:3, 3], R @ T[:3, :3]

    def _assign_wraps(self, overrides) -> tuple[WrapAssignment, ...]:
        """Which segment each PathWrap applies to (see the module docstring).

        Over the default pose and ``WRAP_SAMPLES`` poses uniform within the coordinate ranges,
        count how often each candidate segment is the first one (in path order, within the
        PathWrap's range) whose straight line intersects the wrap object (OpenSim's
        "mandatory wrap"); the most frequent wins. A wrap that no segment ever intersects
        goes to the segment passing closest to it at the default pose.
        """
        wrapped = [m for m in self.muscles if m.wraps]
        if not wrapped:
            return ()
        sk = self.skeleton
        samples = np.vstack([sk.default_q[None, :], _sample_poses(sk, WRAP_SAMPLES, seed=0)])
        poses = [self._numeric_poses(q) for q in samples]
        out = []
        for m in wrapped:
            points = [[self._numeric_point(p, q, ps) for p in m.path_points] for q, ps in zip(samples, poses)]
            chosen = []
            for w in m.wraps:
                wrap = self.wrap_objects[w.wrap_object]
                lo, hi = w.range if w.range is not None else (0, len(m.path_points) - 1)
                if (m.name, w.wrap_object) in overrides:
                    seg = int(overrides[(m.name, w.wrap_object)])
                else:
                    counts = np.zeros(len(m.path_points) - 1)
                    for pts, ps in zip(points, poses):
                        o, R = self._numeric_wrap_frame(wrap, ps)
                        for i in range(lo, hi):
                            if _intersects(wrap, R.T @ (pts[i] - o), R.T @ (pts[i + 1] - o)):
                                counts[i] += 1
                                break
                    if counts.max() > 0:
                        seg = int(np.argmax(counts))
                    else:
                        o, R = self._numeric_wrap_frame(wrap, poses[0])
                        pts = points[0]
                        scores = [_wrap_closeness(wrap, R.T @ (pts[i] - o), R.T @ (pts[i + 1] - o))
                                  for i in range(lo, hi)]
                        seg = lo + int(np.argmin(scores))
                o, _ = self._numeric_wrap_frame(wrap, poses[0])
                chosen.append((w.wrap_object, seg, _projection(o, points[0][seg], points[0][seg + 1])))
            for seg in sorted({c[1] for c in chosen}):
                on = sorted((c for c in chosen if c[1] == seg), key=lambda c: c[2])
                out += [WrapAssignment(m.name, c[0], (seg, seg + 1), k) for k, c in enumerate(on)]
        return tuple(out)

    # ------------------------------------------------------------------ expressions
    def coordinate_value(self, name: str, q):
        """Value of model coordinate `name` (rad or m) at generalized coordinates `q` (numbers
        or CasADi): ``q[name]``, or ``scale * f(q[independent])`` for a coupled (dependent)
        coordinate (``spec.couplers``)."""
        index = {n: i for i, n in enumerate(self.coordinate_names)}
        if name in index:
            return q[index[name]]
        for cp in getattr(self.skeleton.spec, "couplers", ()):
            if cp.dependent == name:
                return cp.scale * cp.function(self.coordinate_value(cp.independent, q))
        raise KeyError(f"unknown coordinate '{name}'")

    @staticmethod
    def _local_location(p: PathPointSpec, coordinate_value):
        """Location in the body frame (3-vector; CasADi if coordinate_value gives symbols)."""
        if p.kind != "moving":
            return ca.DM(p.location) if not callable(coordinate_value) else np.asarray(p.location)
        comps = []
        for axis in "xyz":
            fn, c = getattr(p, f"{axis}_location"), getattr(p, f"{axis}_coordinate")
            comps.append(fn(coordinate_value(c) if c is not None else 0.0))
        T = p.frame.matrix()
        if all(isinstance(v, float) for v in comps):
            return T[:3, :3] @ np.array(comps) + T[:3, 3]
        v = ca.vertcat(*comps)
        return ca.mtimes(ca.DM(T[:3, :3]), v) + ca.DM(T[:3, 3])

    def _gate(self, i_m: int, k: int, qc):
        """Gate of path point ``k`` of muscle ``i_m`` at its coordinate value ``qc``."""
        lo, hi = self.switches_of[(i_m, k)]
        return (plateau_step((qc - lo.centre) / lo.half_width)
                * plateau_step((hi.centre - qc) / hi.half_width))

    @functools.cached_property
    def switches_of(self) -> dict[tuple[int, int], tuple[Switch, Switch]]:
        """``{(muscle index, point index): (lo switch, hi switch)}`` of every ConditionalPathPoint.

        Computed once per model and muscle set in a process (cached by a digest of the skeleton's
        spec, coordinates, default pose, the muscles and the gate settings)."""
        sk = self.skeleton
        key = hashlib.sha1(repr((sk.spec, sk.coordinates, np.asarray(sk.default_q).tolist(), self.muscles,
                                 self._width, self._max_width, self._adaptive)).encode()).hexdigest()
        if key not in _SWITCH_CACHE:
            if len(_SWITCH_CACHE) >= 64:
                _SWITCH_CACHE.pop(next(iter(_SWITCH_CACHE)))
            _SWITCH_CACHE[key] = self._compute_switches()
        return dict(_SWITCH_CACHE[key])

    def _compute_switches(self) -> dict[tuple[int, int], tuple[Switch, Switch]]:
        found, rows = [], itertools.count()
        for i_m, m in enumerate(self.muscles):
            for k, p in enumerate(m.path_points):
                if p.kind == "conditional":
                    found.append((i_m, k, next(rows) if self._neighbours(m, k) is not None else None))
        tables = self._jump_tables([(self.muscles[i].path_points[k], r) for i, k, r in found])
        return {(i, k): tuple(self._switch(self.muscles[i], self.muscles[i].path_points[k], end, tables.get(r))
                              for end in ("lo", "hi")) for i, k, r in found}

    def _jump_tables(self, points: list[tuple[PathPointSpec, int | None]]) -> dict[int, tuple]:
        """{jump row: (grid of q_c, Δ, ∂Δ/∂q_c)}: the jumps tabulated along each conditional
        coordinate (step 0.01 rad or m, within 2.2 × the largest half-width of each range end)
        at the default pose and :data:`SWITCH_SAMPLES` poses of the other coordinates that the
        jumps depend on (a Latin hypercube over their ranges; the others at their defaults), as
        arrays n_poses × n_grid."""
        if not self._adaptive:
            return {}
        sk = self.skeleton
        by_coordinate: dict[str, list] = {}
        for p, row in points:
            if row is not None and p.coordinate in self.coordinate_names:
                by_coordinate.setdefault(p.coordinate, []).append((p, row))
        q = self._sym
        jumps = self._jump_function(q)
        rng = np.random.default_rng(1)
        probe = _sample_poses(sk, 10, seed=2)
        out = {}
        for name, pts in by_coordinate.items():
            j, reach = self.coordinate_names.index(name), 2.2 * self._max_width[name]
            ends = sorted(v for p, _ in pts for v in p.range)
            grid = np.unique(np.concatenate([np.arange(e - reach, e + reach + 0.01, 0.01) for e in ends]))
            rows = [row for _, row in pts]
            d = jumps[rows]
            dq = ca.jacobian(d, q)
            sens = np.abs(np.asarray(ca.Function("sens", [q], [dq]).map(len(probe))(probe.T)))
            sens = sens.reshape(len(rows), len(probe), self.n_q).max(axis=(0, 1))
            others = [k for k in range(self.n_q) if k != j and sens[k] > 1e-9]
            samples = np.tile(sk.default_q, (SWITCH_SAMPLES + 1, 1))
            for k in others:  # Latin hypercube: each coordinate's range in SWITCH_SAMPLES strata
                lo, hi = sk.coordinates[k].range
                strata = (rng.permutation(SWITCH_SAMPLES) + rng.uniform(size=SWITCH_SAMPLES)) / SWITCH_SAMPLES
                samples[1:, k] = lo + strata * (hi - lo)
            f = ca.Function("jumps", [q], [ca.cse(ca.vertcat(d, dq[:, j]))])
            Q = np.repeat(samples, len(grid), axis=0)
            Q[:, j] = np.tile(grid, len(samples))
            F = np.asarray(f.map(Q.shape[0])(Q.T))
            for k, row in enumerate(rows):
                out[row] = (grid, F[k].reshape(len(samples), -1), F[len(rows) + k].reshape(len(samples), -1))
        return out

    def _coordinate_range(self, name: str) -> tuple[float, float]:
        for c in _generalized(self.skeleton):
            if c.name == name:
                return tuple(map(float, c.range))
        return -np.inf, np.inf

    @property
    def switches(self) -> tuple[Switch, ...]:
        """Every ConditionalPathPoint switch and its gate band (see the module docstring)."""
        return tuple(s for pair in self.switches_of.values() for s in pair)

    @staticmethod
    def _neighbours(m: MuscleSpec, k: int) -> tuple[int, int] | None:
        """Nearest non-conditional path points before and after point ``k`` (None at an end)."""
        before = [i for i in range(k) if m.path_points[i].kind != "conditional"]
        after = [i for i in range(k + 1, len(m.path_points)) if m.path_points[i].kind != "conditional"]
        return (before[-1], after[0]) if before and after else None

    def _jump_function(self, q):
        """Length jumps Δ = |A C| + |C B| - |A B| (m) at q of the conditional points C that have
        non-conditional neighbours A and B (wraps ignored), in path order (CasADi vector)."""
        positions = self._positions(q)
        out = []
        for i_m, m in enumerate(self.muscles):
            for k, p in enumerate(m.path_points):
                nb = self._neighbours(m, k) if p.kind == "conditional" else None
                if nb is not None:
                    A, C, B = positions[i_m][nb[0]], positions[i_m][k], positions[i_m][nb[1]]
                    out.append(ca.norm_2(A - C) + ca.norm_2(C - B) - ca.norm_2(A - B))
        return ca.vertcat(*out) if out else ca.SX(0, 1)

    def _switch(self, m: MuscleSpec, p: PathPointSpec, end: str, table: tuple | None) -> Switch:
        """The band of one end of a ConditionalPathPoint's range (see the module docstring).

        Over the band and the sampled poses of the other coordinates (``table``, see
        :meth:`_jump_tables`) two errors are measured: the moment arm's excess beyond the
        interval between OpenSim's moment arms with and without the point (``r_on - r_off =
        -∂Δ/∂q_c``), against :data:`CONDITIONAL_SLOPE`, and the length error ``|g - H| Δ``,
        against ``max(1 mm, Δ_switch / 2)``. Half-widths ``w`` log-spaced from the smallest to
        the largest allowed are tried with the band centred on OpenSim's switch; the smallest
        that meets both bounds wins. If none does, the centre may also move by up to ``0.6 w``
        to either side of the switch (towards the side where Δ is small, the two paths nearly
        agree), and the band with the smallest largest relative error wins, if that error is
        within :data:`SHIFT_ACCEPT` times the bounds; otherwise (a jump too large for any band,
        such as gait10dof18musc's psoas at 90° of hip extension) the widest centred band.
        """
        at = p.range[0] - CONDITIONAL_TOLERANCE if end == "lo" else p.range[1] + CONDITIONAL_TOLERANCE
        w_min = self._width[p.coordinate]
        w_max = max(w_min, min(self._max_width[p.coordinate], 0.5 * (p.range[1] - p.range[0])))
        lo, hi = self._coordinate_range(p.coordinate)
        in_range = bool(lo < at < hi)
        sign = 1.0 if end == "lo" else -1.0  # the gate rises with sign * (q_c - centre)

        def centre(w, shift=0.0):
            if in_range or not self._adaptive:
                return at - sign * shift * w
            return min(at, lo - w) if end == "lo" else max(at, hi + w)

        def measure(w, shift=0.0):
            """(largest Δ m, largest moment-arm excess m, largest relative length error)."""
            if table is None:  # fixed widths, no neighbours, or a coupled coordinate: not sampled
                return np.nan, np.nan, np.nan
            grid, D_all, dD_all = table
            u = np.linspace(-1, 1, 41)
            band = centre(w, shift) + sign * u * w
            D, dD, at_switch = _interpolate(grid, band, D_all), _interpolate(grid, band, dD_all), \
                _interpolate(grid, np.array([at]), D_all)
            g, g_q = plateau_step(u), sign * plateau_slope(u) / w
            excess = g * -dD - g_q * D  # r - r_off, with r_on - r_off = -∂Δ/∂q_c
            worst = np.maximum(excess - np.maximum(0, -dD), np.minimum(0, -dD) - excess).max()
            on = sign * (band - at) >= 0
            length = (np.abs(g - on) * D / np.maximum(1e-3, at_switch / 2)).max() if in_range else 0.0
            return float(D.max()), max(0.0, float(worst)), float(length)

        def score(w, shift=0.0):
            _, excess, length = measure(w, shift)
            return max(excess / CONDITIONAL_SLOPE, length)

        w, shift = w_min, 0.0
        if self._adaptive and w_max > w_min and table is not None:
            widths = np.geomspace(w_min, w_max, 20)
            met = [c for c in widths if not score(c) > 1]
            if met:
                w = met[0]
            else:
                shifts = np.linspace(-0.6, 0.6, 7) if in_range else [0.0]
                best, w, shift = min((score(c, f), c, f) for c in widths for f in shifts)
                if best > SHIFT_ACCEPT:  # a jump too large for any band: the widest, centred
                    w, shift = w_max, 0.0
        jump, excess, _ = measure(w, shift)
        return Switch(m.name, p.name, p.coordinate, end, at, centre(w, shift), float(w), 1e3 * jump,
                      1e3 * excess, in_range)

    def _wrap_function(self, wrap: WrapSpec, quadrant: str | None, reach: str | None = None) -> tuple[ca.Function, Any]:
        from . import wrapping

        eps = wrapping.DEFAULT_SMOOTHING if self.wrap_smoothing is None else float(self.wrap_smoothing)
        if wrap.type == "cylinder":
            return wrapping.cylinder_wrap_function(quadrant, eps), wrap.radius
        if wrap.type == "sphere":
            return wrapping.sphere_wrap_function(quadrant, eps), wrap.radius
        if wrap.type == "ellipsoid":
            return wrapping.ellipsoid_wrap_function(quadrant, eps, reach=reach), ca.DM(wrap.dimensions)
        raise NotImplementedError(f"wrap object type {wrap.type!r}")

    def _wrap_segment(self, wrap: WrapSpec, P, S):
        """(length, weight, T1, T2) of the path from P to S over one wrap object (wrap frame).

        ``length = |P S| + weight (W - |P S|)`` with ``W`` the wrapped length of
        :mod:`ocp.model.wrapping`; ``weight`` combines the wrapping module's straight/wrapped
        switch with three OpenSim rules, each as a smooth gate:

        * a path point inside the object: no wrap (OpenSim ``insideRadius``); gate on the
          normalised distance ``rho`` of each point from the centre (axis for a cylinder;
          ``|P / radii|`` for an ellipsoid), 0 for ``rho <= 1 + INSIDE_MARGIN``, 1 for
          ``rho >= 1 + 3 INSIDE_MARGIN``;
        * cylinder ends: no wrap when both tangent points lie beyond the cylinder's ends
          (``|z| > length / 2``); gate of half-width ``CYLINDER_END_WIDTH * length``;
        * sphere / ellipsoid quadrant: OpenSim wraps only when the segment intersects the
          object, on the short side if the line's point closest to the centre (in the
          coordinates where the ellipsoid is the unit sphere) lies on the quadrant's side,
          else the other way round; sinew blends the unconstrained (short-side) and the
          quadrant-forced wrapped lengths with a gate of half-width ``QUADRANT_SIDE_WIDTH``
          (unit-sphere units) on that point's coordinate along the quadrant axis; an
          ellipsoid's short-side path also keeps its contact on the quadrant's half
          (``reach``, :func:`ocp.model.wrapping.ellipsoid_wrap_function`).
        """
        quadrant = None if wrap.quadrant == "all" else wrap.quadrant
        f_all, size = self._wrap_function(wrap, None if wrap.type != "cylinder" else quadrant,
                                          reach=quadrant if wrap.type == "ellipsoid" else None)
        if wrap.type == "cylinder":
            def rho(x):
                return ca.norm_2(x[:2]) / wrap.radius

            def push(x, k):
                return ca.vertcat(x[:2] * k, x[2])
        else:
            scale = ca.DM(wrap.dimensions) if wrap.type == "ellipsoid" else ca.DM([wrap.radius] * 3)

            def rho(x):
                return ca.norm_2(x / scale)

            def push(x, k):
                return x * k
        m = INSIDE_MARGIN
        gates, safe = 1, []
        for x in (P, S):
            r = rho(x)
            gates = gates * smooth_step((r - (1 + 2 * m)) / m)
            safe.append(push(x, ca.if_else(r < 1 + m, (1 + m) / r, 1)))
        out = f_all(safe[0], safe[1], size)
        D = ca.norm_2(P - S)
        W, weight, T1, T2 = out[2], out[3], out[5], out[6]
        if wrap.type == "cylinder":
            half = 0.5 * wrap.length
            dz = CYLINDER_END_WIDTH * wrap.length

            def within(z):
                return smooth_step((z + half) / dz) * smooth_step((half - z) / dz)
            gates = gates * (1 - (1 - within(T1[2])) * (1 - within(T2[2])))
        elif quadrant is not None:
            f_q, _ = self._wrap_function(wrap, quadrant)
            out_q = f_q(safe[0], safe[1], size)
            axis, sign = {"x": (0, 1), "-x": (0, -1), "y": (1, 1), "-y": (1, -1), "z": (2, 1),
                          "-z": (2, -1)}[quadrant]
            a, b = safe[0] / scale, safe[1] / scale
            d = b - a
            closest = a - ca.dot(a, d) / ca.dot(d, d) * d
            lam = smooth_step((sign * closest[axis] + QUADRANT_SIDE_OFFSET) / QUADRANT_SIDE_WIDTH)
            W = lam * W + (1 - lam) * out_q[2]
            T1 = lam * T1 + (1 - lam) * out_q[5]
            T2 = lam * T2 + (1 - lam) * out_q[6]
        weight = weight * gates
        return D + weight * (W - D), weight, T1, T2

    def wrapped_segment(self, wrap: WrapSpec, frame, P, S):
        """(length, weight, T1, T2) of the path from P to S (ground, m) over one wrap object whose
        frame has pose ``frame = (origin, rotation)`` in ground: the smoothed length (m), the
        wrap weight (0 straight … 1 wrapped, see :meth:`_wrap_segment`) and the tangent points
        T1 (nearer P) and T2 (nearer S), in ground (m)."""
        o, R = frame
        length, weight, T1, T2 = self._wrap_segment(wrap, ca.mtimes(R.T, P - o), ca.mtimes(R.T, S - o))
        return length, weight, o + ca.mtimes(R, T1), o + ca.mtimes(R, T2)

    def _chain_length(self, P, S, wraps, frames):
        """Length from P to S (ground, 3-vectors) over several wraps in order (Gauss–Seidel).

        As OpenSim, each wrap is applied to the current path: wrap ``k`` spans from the exit
        point ``E_(k-1)`` of the wrap before it (``P`` for the first) to the entry point
        ``F_(k+1)`` of the wrap after it (``S`` for the last; ``S`` in the first sweep), and
        gives its smoothed length ``L_k``, weight ``w_k`` and tangent points ``T1_k``, ``T2_k``.
        Its own entry and exit points are ``F_k = b + w_k (T1_k - b)`` and ``E_k = a + w_k (T2_k -
        a)`` for the span ``a -> b``: an inactive wrap is transparent (``E_k = E_(k-1)``,
        ``F_k = F_(k+1)``). After ``wrap_sweeps`` forward
        sweeps, anchors ``M_k = (E_k + F_(k+1)) / 2`` are put in the middle of the straight gaps
        between consecutive wraps (``M_-1 = P``, ``M_n-1 = S``) and::

            length = Σ_k L_k(M_(k-1), M_k)

        At a fixed point with the wraps fully on or off every anchor lies on a straight part of
        the path, so this is the exact length over all the wraps; a gap point is outside both
        objects (a tangent line lies outside a convex body), which keeps the final evaluation
        away from the "point inside" gate. OpenSim iterates the same way, up to 8 times, until
        the length changes by less than 0.5 mm.
        """
        n = len(wraps)
        objects = [self.wrap_objects[w.wrap_object] for w in wraps]

        def run(k, a, b):
            length, weight, T1, T2 = self.wrapped_segment(objects[k], frames[k], a, b)
            return length, b + weight * (T1 - b), a + weight * (T2 - a)

        if n == 1:
            return run(0, P, S)[0]
        entries, exits = [S] * n, [P] * n
        for _ in range(max(self.wrap_sweeps, 1)):
            for k in range(n):
                a = P if k == 0 else exits[k - 1]
                b = S if k == n - 1 else entries[k + 1]
                _, entries[k], exits[k] = run(k, a, b)
        anchors = [P] + [0.5 * (exits[k] + entries[k + 1]) for k in range(n - 1)] + [S]
        return sum(run(k, anchors[k], anchors[k + 1])[0] for k in range(n))

    @functools.cached_property
    def _sym(self):
        return ca.SX.sym("q", self.n_q)

    def _pose_lookup(self, q):
        """body -> (origin, rotation) in ground at q (CasADi), memoised."""
        sk = self.skeleton
        poses: dict[str, tuple] = {GROUND: (ca.DM.zeros(3), ca.DM.eye(3))}

        def pose(body):
            if body not in poses:
                poses[body] = (sk.frame_position(body)(q), sk.frame_rotation(body)(q))
            return poses[body]
        return pose

    def _positions(self, q, locations: Mapping[tuple[int, int], Any] | None = None, pose=None) -> list[list]:
        """Ground positions (3-vectors, m) of every muscle's path points at q (CasADi)."""
        pose = pose or self._pose_lookup(q)
        out = []
        for i, m in enumerate(self.muscles):
            pts = []
            for j, p in enumerate(m.path_points):
                o, R = pose(p.body)
                local = (locations or {}).get((i, j))
                if local is None:
                    local = self._local_location(p, lambda c: self.coordinate_value(c, q))
                pts.append(o + ca.mtimes(R, local))
            out.append(pts)
        return out

    def segments(self, q, locations: Mapping[tuple[int, int], Any] | None = None) -> list[list[dict]]:
        """The weighted straight or wrapped segments of every muscle's path, in ground (q: SX).

        ``locations`` replaces the body-frame locations of fixed or conditional path points:
        ``{(muscle index, point index): 3-vector (m, CasADi)}`` (see :meth:`parametric`).

        Per muscle, one dict per pair of path points ``(i, j)`` (0-based) that can be
        consecutive: ``weight`` (1, or the product of ConditionalPathPoint gates, see the module
        docstring), ``points`` (their positions, 3-vectors, m), ``bodies`` (their bodies) and
        ``wraps`` (the ``(PathWrapSpec, WrapSpec, (origin, rotation))`` applied to the segment, in
        order, with the wrap frame's pose in ground). The length is
        ``Σ weight × (|p_i p_j| or the wrapped length)``.
        """
        pose = self._pose_lookup(q)

        def wrap_frame(name):
            wrap = self.wrap_objects[name]
            o, R = pose(wrap.body)
            T = wrap.frame.matrix()
            return o + ca.mtimes(R, ca.DM(T[:3, 3])), ca.mtimes(R, ca.DM(T[:3, :3]))

        positions = self._positions(q, locations, pose)
        out = []
        for i_m, m in enumerate(self.muscles):
            pts = positions[i_m]
            gates = [self._gate(i_m, k, self.coordinate_value(p.coordinate, q)) if p.kind == "conditional" else None
                     for k, p in enumerate(m.path_points)]
            by_segment: dict[int, list] = {}
            wraps_of = {w.wrap_object: w for w in m.wraps}
            for a in self.wrap_assignments:
                if a.muscle == m.name:
                    by_segment.setdefault(a.segment[0], []).append((a.order, wraps_of[a.wrap_object]))
            segments = []
            for i, j in itertools.combinations(range(len(pts)), 2):
                between = range(i + 1, j)
                if any(gates[k] is None for k in between):
                    continue  # a non-conditional point lies between: never consecutive
                weight = 1
                for k in (i, j):
                    if gates[k] is not None:
                        weight = weight * gates[k]
                for k in between:
                    weight = weight * (1 - gates[k])
                wraps = [w for seg in range(i, j) for _, w in sorted(by_segment.get(seg, []), key=lambda x: x[0])]
                segments.append({"pair": (i, j), "weight": weight, "points": (pts[i], pts[j]),
                                 "bodies": (m.path_points[i].body, m.path_points[j].body),
                                 "wraps": [(w, self.wrap_objects[w.wrap_object], wrap_frame(w.wrap_object))
                                           for w in wraps]})
            out.append(segments)
        return out

    def _length_expressions(self, q, locations=None) -> list:
        out = []
        for segments in self.segments(q, locations):
            total = 0
            for seg in segments:
                P, S = seg["points"]
                if seg["wraps"]:
                    seg_len = self._chain_length(P, S, [w for w, _, _ in seg["wraps"]],
                                                 [frame for _, _, frame in seg["wraps"]])
                else:
                    seg_len = ca.norm_2(P - S)
                total = total + seg["weight"] * seg_len
            out.append(total)
        return out

    def _function(self, name, build) -> ca.Function:
        if name not in self._cache:
            self._cache[name] = build()
        return self._cache[name]

    @property
    def lengths(self) -> ca.Function:
        """``q -> muscle_tendon_length`` (n_muscles × 1, m)."""
        def build():
            q = self._sym
            l = ca.vertcat(*self._length_expressions(q)) if self.n_muscles else ca.SX(0, 1)
            return ca.Function("muscle_tendon_lengths", [q], [ca.cse(l)], ["q"], ["muscle_tendon_length"])
        return self._function("lengths", build)

    @property
    def speeds(self) -> ca.Function:
        """``(q, v) -> muscle_tendon_velocity`` (n_muscles × 1, m/s, lengthening positive) = ∂l/∂q v."""
        def build():
            q, v = self._sym, ca.SX.sym("v", self.n_q)
            l = self.lengths(q)
            return ca.Function("muscle_tendon_speeds", [q, v], [ca.cse(ca.jtimes(l, q, v))], ["q", "v"],
                               ["muscle_tendon_velocity"])
        return self._function("speeds", build)

    @property
    def moment_arms(self) -> ca.Function:
        """``q -> moment_arms`` (n_muscles × n_q): ``-∂l/∂q`` (m for rotational coordinates, - for
        translational ones), OpenSim's sign convention."""
        def build():
            q = self._sym
            l = self.lengths(q)
            return ca.Function("muscle_moment_arms", [q], [ca.cse(-ca.jacobian(l, q))], ["q"], ["moment_arms"])
        return self._function("moment_arms", build)

    @property
    def lengths_and_moment_arms(self) -> ca.Function:
        """``q -> (muscle_tendon_length, moment_arms)`` in one Function (shared subexpressions)."""
        def build():
            q = self._sym
            l = self.lengths(q)
            return ca.Function("muscle_lengths_moment_arms", [q], [l, -ca.jacobian(l, q)], ["q"],
                               ["muscle_tendon_length", "moment_arms"])
        return self._function("lengths_and_moment_arms", build)

    def parametric(self, points: Sequence[tuple[int, int, int]]) -> ca.Function:
        """``(q, c) -> (muscle_tendon_length, moment_arms)`` with path point coordinates as inputs.

        ``c[k]`` (m, body frame) is coordinate ``axis`` (0 x, 1 y, 2 z) of path point ``point``
        of muscle ``muscle`` for ``points[k] = (muscle, point, axis)`` (0-based indices); only
        fixed and conditional points have a location to replace. Which segment a wrap applies
        to stays the choice made at the nominal locations.
        """
        c = ca.SX.sym("c", len(points))
        locations: dict[tuple[int, int], Any] = {}
        for k, (i, j, axis) in enumerate(points):
            p = self.muscles[i].path_points[j]
            if p.kind == "moving":
                raise ValueError(f"muscle '{self.muscles[i].name}': the moving path point '{p.name}' has no "
                                 f"location to make a parameter")
            loc = locations.setdefault((i, j), ca.SX(ca.DM(p.location)))
            loc[axis] = c[k]
        q = self._sym
        l = ca.vertcat(*self._length_expressions(q, locations)) if self.n_muscles else ca.SX(0, 1)
        return ca.Function("muscle_paths_parametric", [q, c], [ca.cse(l), ca.cse(-ca.jacobian(l, q))],
                           ["q", "c"], ["muscle_tendon_length", "moment_arms"])

    def spanned_coordinates(self, samples: int = 50, tolerance: float = 1e-6, seed: int = 0,
                            poses: np.ndarray | None = None) -> dict[str, tuple[str, ...]]:
        """{muscle: coordinates whose moment arm exceeds `tolerance` (m) at some sampled pose}.

        Poses are uniform within the coordinate ranges (or `poses`, n × n_q).
        """
        P = _sample_poses(self.skeleton, samples, seed) if poses is None else np.asarray(poses, dtype=float)
        R = np.abs(np.asarray(self.moment_arms.map(P.shape[0])(P.T))).reshape(self.n_muscles, P.shape[0], self.n_q)
        big = R.max(axis=1) > tolerance
        return {m: tuple(c for c, on in zip(self.coordinate_names, big[i]) if on) for i, m in enumerate(self.names)}


def _generalized(skeleton: Skeleton):
    """The skeleton's generalized coordinates (CoordinateSpecs; couplers' dependents excluded)."""
    return getattr(skeleton, "coordinates", skeleton.spec.coordinates)


def _sample_poses(skeleton: Skeleton, n: int, seed: int = 0,
                  ranges: Mapping[str, tuple[float, float]] | None = None) -> np.ndarray:
    rng = np.random.default_rng(seed)
    out = np.tile(skeleton.default_q, (n, 1))
    for i, c in enumerate(_generalized(skeleton)):
        lo, hi = (ranges or {}).get(c.name, c.range)
        if c.locked:
            continue
        out[:, i] = rng.uniform(lo, hi, n)
    return out


# ---------------------------------------------------------------------------------------------
# Polynomial surrogate
# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass
class PolynomialPaths:
    """Polynomial muscle–tendon lengths ``l_i(q)`` in the coordinates each muscle spans.

    ``coordinates[i]`` are the names of muscle ``i``'s coordinates, ``exponents[i]`` its
    monomials (one row of exponents per term, in that order), ``coefficients[i]`` the fitted
    coefficients of the monomials of the *scaled* coordinates ``x = (q - centre) / half_width``
    (``centres``, ``half_widths``: per coordinate of the model). Functions as
    :class:`MusclePaths`: ``lengths``, ``speeds``, ``moment_arms`` (``-∂l/∂q`` of the same
    polynomial). ``rmse_length_mm`` / ``rmse_moment_arm_mm`` (per muscle, mm, moment arms over
    the spanned coordinates) and the maxima ``max_length_error_mm`` / ``max_moment_arm_error_mm``
    are measured against the exact paths on validation poses not used for the fit.
    """

    names: tuple[str, ...]
    coordinate_names: tuple[str, ...]
    coordinates: tuple[tuple[str, ...], ...]
    exponents: tuple[np.ndarray, ...]
    coefficients: tuple[np.ndarray, ...]
    centres: np.ndarray
    half_widths: np.ndarray
    degree: int
    rmse_length_mm: dict[str, float] = dataclasses.field(default_factory=dict)
    rmse_moment_arm_mm: dict[str, float] = dataclasses.field(default_factory=dict)
    max_length_error_mm: dict[str, float] = dataclasses.field(default_factory=dict)
    max_moment_arm_error_mm: dict[str, float] = dataclasses.field(default_factory=dict)

    @property
    def n_muscles(self) -> int:
        return len(self.names)

    def _expressions(self, q):
        index = {n: i for i, n in enumerate(self.coordinate_names)}
        out = []
        for coords, E, c in zip(self.coordinates, self.exponents, self.coefficients):
            x = [(q[index[n]] - self.centres[index[n]]) / self.half_widths[index[n]] for n in coords]
            total = 0
            for row, coef in zip(E, c):
                term = float(coef)
                for xi, e in zip(x, row):
                    if e:
                        term = term * xi ** int(e)
                total = total + term
            out.append(total)
        return out

    @functools.cached_property
    def lengths(self) -> ca.Function:
        q = ca.SX.sym("q", len(self.coordinate_names))
        return ca.Function("polynomial_muscle_tendon_lengths", [q], [ca.vertcat(*self._expressions(q))], ["q"],
                           ["muscle_tendon_length"])

    @functools.cached_property
    def speeds(self) -> ca.Function:
        q, v = ca.SX.sym("q", len(self.coordinate_names)), ca.SX.sym("v", len(self.coordinate_names))
        return ca.Function("polynomial_muscle_tendon_speeds", [q, v], [ca.jtimes(self.lengths(q), q, v)],
                           ["q", "v"], ["muscle_tendon_velocity"])

    @functools.cached_property
    def moment_arms(self) -> ca.Function:
        q = ca.SX.sym("q", len(self.coordinate_names))
        return ca.Function("polynomial_moment_arms", [q], [-ca.jacobian(self.lengths(q), q)], ["q"],
                           ["moment_arms"])


def _monomials(n: int, degree: int) -> np.ndarray:
    rows = [e for d in range(degree + 1) for e in itertools.product(range(d + 1), repeat=n) if sum(e) == d]
    return np.array(rows, dtype=int).reshape(-1, n)


def _design(x: np.ndarray, E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Monomial values (n × m) and their derivatives (k × n × m) at scaled points x (n × k)."""
    n, k = x.shape
    V = np.ones((n, len(E)))
    D = np.zeros((k, n, len(E)))
    for t, row in enumerate(E):
        V[:, t] = np.prod(x ** row, axis=1)
        for j in range(k):
            if row[j]:
                r = row.copy()
                r[j] -= 1
                D[j, :, t] = row[j] * np.prod(x ** r, axis=1)
    return V, D


def fit_polynomial_paths(paths: MusclePaths, coordinate_ranges: Mapping[str, tuple[float, float]] | None = None,
                         degree: int = 4, *, samples: int | None = None, validation_samples: int = 500,
                         poses: np.ndarray | None = None, validation_poses: np.ndarray | None = None,
                         use_moment_arms: bool = True, tolerance: float = 1e-6, seed: int = 0) -> PolynomialPaths:
    """Fit polynomial muscle–tendon lengths to `paths` by linear least squares.

    For each muscle, the coordinates it spans (moment arm above `tolerance` m at some sampled
    pose) are found; ``l(q)`` is a polynomial of total degree `degree` in those coordinates,
    scaled to [-1, 1] over `coordinate_ranges` (default: the coordinates' ranges). The fit
    minimises the squared length errors and, with `use_moment_arms`, the squared moment-arm
    errors too (each in m, equally weighted), on `samples` poses uniform in the ranges
    (default: 4 × the largest number of monomials, at least 200) or the given `poses`
    (n × n_q, e.g. poses that respect a coordinate coupling). Moment arms of the surrogate
    are ``-∂l/∂q`` of the same polynomial. The RMSE and largest errors (mm) of lengths and
    moment arms on `validation_samples` fresh poses (or `validation_poses`) are stored on the
    result.
    """
    sk = paths.skeleton
    ranges = {c.name: tuple(c.range) for c in _generalized(sk)}
    ranges.update(coordinate_ranges or {})
    lo = np.array([ranges[n][0] for n in paths.coordinate_names], dtype=float)
    hi = np.array([ranges[n][1] for n in paths.coordinate_names], dtype=float)
    centres, half = 0.5 * (lo + hi), np.maximum(0.5 * (hi - lo), 1e-12)
    if poses is None:
        probe = _sample_poses(sk, 100, seed + 1, ranges)
    else:
        probe = np.asarray(poses, dtype=float)
    spanned = paths.spanned_coordinates(tolerance=tolerance, poses=probe)
    exps = [_monomials(len(spanned[m]), degree) for m in paths.names]
    if poses is None:
        n_fit = samples or max(200, 4 * max((len(e) for e in exps), default=1))
        poses = _sample_poses(sk, n_fit, seed, ranges)
    if validation_poses is None:
        validation_poses = _sample_poses(sk, validation_samples, seed + 2, ranges)
    f = paths.lengths_and_moment_arms
    fm = f.map(poses.shape[0])
    L, R = fm(poses.T)
    L = np.asarray(L).reshape(paths.n_muscles, -1)
    R = np.asarray(R).reshape(paths.n_muscles, poses.shape[0], paths.n_q)
    index = {n: i for i, n in enumerate(paths.coordinate_names)}
    coefficients = []
    for i, m in enumerate(paths.names):
        cols = [index[c] for c in spanned[m]]
        x = (poses[:, cols] - centres[cols]) / half[cols]
        V, D = _design(x, exps[i])
        A, b = [V], [L[i]]
        if use_moment_arms:
            for j, c in enumerate(cols):
                A.append(-D[j] / half[c])
                b.append(R[i, :, c])
        coef, *_ = np.linalg.lstsq(np.vstack(A), np.concatenate(b), rcond=None)
        coefficients.append(coef)
    result = PolynomialPaths(paths.names, paths.coordinate_names, tuple(spanned[m] for m in paths.names),
                             tuple(exps), tuple(coefficients), centres, half, int(degree))
    Lv, Rv = f.map(validation_poses.shape[0])(validation_poses.T)
    Lv = np.asarray(Lv).reshape(paths.n_muscles, -1)
    Rv = np.asarray(Rv).reshape(paths.n_muscles, validation_poses.shape[0], paths.n_q)
    Lp = np.asarray(result.lengths.map(validation_poses.shape[0])(validation_poses.T)).reshape(paths.n_muscles, -1)
    Rp = np.asarray(result.moment_arms.map(validation_poses.shape[0])(validation_poses.T)).reshape(
        paths.n_muscles, validation_poses.shape[0], paths.n_q)
    for i, m in enumerate(paths.names):
        cols = [index[c] for c in spanned[m]]
        dl = (Lp[i] - Lv[i]) * 1e3
        dr = (Rp[i][:, cols] - Rv[i][:, cols]).ravel() * 1e3
        result.rmse_length_mm[m] = float(np.sqrt(np.mean(dl**2)))
        result.max_length_error_mm[m] = float(np.max(np.abs(dl)))
        result.rmse_moment_arm_mm[m] = float(np.sqrt(np.mean(dr**2))) if dr.size else 0.0
        result.max_moment_arm_error_mm[m] = float(np.max(np.abs(dr))) if dr.size else 0.0
    return result
