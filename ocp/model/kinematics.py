"""Prescribed kinematics from a lab's coordinate table (.mot / .sto): ``q``, ``q̇``, ``q̈`` per frame.

:func:`read_kinematics` matches the table's columns to the model's generalized coordinates (by
coordinate name or OpenSim state path ``/jointset/<j>/<c>/value``), converts rotational
coordinates from degrees when the header says ``inDegrees=yes``, and processes them as
OpenSim's AnalyzeTool and StaticOptimization do (``Storage::pad``, ``Signal::LowpassIIR``,
``GCVSplineSet(5, …)`` with zero error variance; docs/static_vs_dynamic.md):

1. with a low-pass cut-off, pad each column at both ends with half its rows by odd reflection
   about the end values (time extended the same way) and filter it with OpenSim's third-order
   Butterworth recursion (bilinear transform), forward and backward (zero phase), started
   without initial conditions (the first three outputs copy the input), as :func:`lowpass`;
2. speeds: the derivative of the natural quintic spline interpolating the (padded) coordinates
   at its rows; accelerations: the derivative of the natural quintic spline interpolating those
   speeds (as StaticOptimization splines the states again);
3. frames: the table's own rows inside the time window.

The table must be uniformly sampled to be filtered (OpenSim resamples it otherwise). SI
units: s, rad, m.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.sto import read_sto

@dataclass(frozen=True)
class Kinematics:
    """Coordinates, speeds and accelerations at ``time`` (N,): arrays N × n_q, in the order of
    ``coordinate_names`` (rad or m, rad/s or m/s, rad/s² or m/s²)."""

    time: np.ndarray
    coordinate_names: tuple[str, ...]
    q: np.ndarray
    qdot: np.ndarray
    qddot: np.ndarray
    source: str = ""
    lowpass_hz: float | None = None

    @property
    def n_frames(self) -> int:
        return len(self.time)


def coordinate_columns(columns: dict[str, np.ndarray], header: dict[str, str], skeleton, where: str
                       ) -> dict[str, np.ndarray]:
    """{coordinate: values in SI units} for every generalized coordinate of `skeleton`; an input
    error at `where` lists the coordinates the table lacks."""
    spec = skeleton.spec
    joint_of = {c.name: j.name for j in spec.joints for c in j.coordinates}
    motion = {c.name: c.motion for c in spec.coordinates}
    degrees = header.get("inDegrees", "no").strip().lower() == "yes"
    out, missing = {}, []
    for name in skeleton.coordinate_names:
        path = f"/jointset/{joint_of.get(name, '')}/{name}/value"
        if path in columns:  # state paths are in SI units (OpenSim writes them so)
            out[name] = np.asarray(columns[path], dtype=float)
        elif name in columns:
            v = np.asarray(columns[name], dtype=float)
            out[name] = np.deg2rad(v) if degrees and motion[name] == "rotational" else v
        else:
            missing.append(name)
    if missing:
        raise InputError(where, f"the table has no column for the model coordinates {', '.join(missing)} "
                                f"(columns: {', '.join(list(columns)[:12])}{', …' if len(columns) > 12 else ''})")
    return out


def _padded(t: np.ndarray, y: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Time and values with `n` rows added at each end by odd reflection about the end values
    (OpenSim's ``Signal::Pad``: the end row itself is not repeated)."""
    n = min(n, len(t) - 1)
    head_t, tail_t = 2 * t[0] - t[n:0:-1], 2 * t[-1] - t[-2:-n - 2:-1]
    head_y, tail_y = 2 * y[0] - y[n:0:-1], 2 * y[-1] - y[-2:-n - 2:-1]
    return np.concatenate([head_t, t, tail_t]), np.concatenate([head_y, y, tail_y])


def _butterworth3(y: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """One pass of OpenSim's ``Signal::LowpassIIR`` recursion (third-order Butterworth by the
    bilinear transform with prewarping; the first three outputs are the inputs)."""
    wa = np.tan(np.pi * cutoff_hz * dt)
    denom = (wa + 1) * (wa * wa + wa + 1)
    a = np.array([1.0, 3.0, 3.0, 1.0]) * wa ** 3 / denom
    b = np.array([3 * wa**3 + 2 * wa**2 - 2 * wa - 3, 3 * wa**3 - 2 * wa**2 - 2 * wa + 3,
                  (wa - 1) * (wa * wa - wa + 1)]) / denom
    out = np.array(y, dtype=float)
    for i in range(3, len(y)):
        out[i] = a @ y[i - 3:i + 1][::-1] - b @ out[i - 3:i][::-1]
    return out


def lowpass(t: np.ndarray, y: np.ndarray, cutoff_hz: float, where: str) -> np.ndarray:
    """`y` (rows at uniform times `t`) low-pass filtered at `cutoff_hz` (Hz) as OpenSim's
    ``Signal::LowpassIIR`` does: :func:`_butterworth3` forward, then backward (zero phase)."""
    dt = np.diff(t)
    if len(t) < 4:
        raise InputError(where, f"low-pass filtering needs at least 4 rows, the table has {len(t)}")
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise InputError(where, "low-pass filtering needs uniformly sampled rows (time steps differ by "
                                f"{np.ptp(dt):.3g} s)")
    nyquist = 0.5 / dt.mean()
    if not 0 < cutoff_hz < nyquist:
        raise InputError(where, f"cut-off {cutoff_hz:g} Hz is not below the Nyquist frequency {nyquist:g} Hz of "
                                f"the table (rows every {dt.mean():g} s)")
    step = (t[-1] - t[0]) / (len(t) - 1)
    return _butterworth3(_butterworth3(y, step, cutoff_hz)[::-1], step, cutoff_hz)[::-1]


def _natural_quintic(t: np.ndarray, Y: np.ndarray, where: str = "the coordinate table"):
    """The natural quintic spline interpolating rows `Y` at `t` (third and fourth derivatives
    zero at both ends): what a GCV spline of degree 5 with zero error variance is."""
    from scipy.interpolate import make_interp_spline

    zero = np.zeros(np.shape(Y)[1:])
    ends = [(3, zero), (4, zero)]
    try:
        return make_interp_spline(t, Y, k=5, bc_type=(ends, ends))
    except ValueError as exc:  # scipy's solve overflowed: steps of very different sizes (e.g. 1e-320 s)
        dt = np.diff(t)
        raise InputError(where, f"cannot spline the coordinates ({exc}): time steps from {dt.min():.3g} to "
                                f"{dt.max():.3g} s") from None


def _finite(values: np.ndarray, step: str, where: str) -> np.ndarray:
    """`values`, unless `step` made some of them overflow (huge numbers in the table)."""
    if not np.all(np.isfinite(values)):
        raise InputError(where, f"{step} the coordinates overflowed to non-finite numbers: the table holds "
                                "values too large for a coordinate (rad or m)")
    return values


def read_kinematics(path: str | Path, skeleton, *, lowpass_hz: float | None = None,
                    window: tuple[float, float] | None = None, where: str | None = None) -> Kinematics:
    """The prescribed kinematics of `skeleton` from a coordinate table (module docstring).

    Parameters
    ----------
    path : str or Path
        ``.mot`` / ``.sto`` table with one column per generalized coordinate.
    skeleton : ocp.model.skeleton.Skeleton
    lowpass_hz : float, optional
        Cut-off (Hz) of the zero-phase low-pass filter; None: no filtering.
    window : (float, float), optional
        Times (s) to keep, inclusive; default the whole table. It must lie inside the table.
    where : str, optional
        Prefix of error locations (default: the file).
    """
    where = where or str(path)
    t, columns, header = read_sto(path)
    if len(t) < 6:
        raise InputError(where, f"need at least 6 rows to spline the coordinates, the table has {len(t)}")
    if not np.all(np.diff(t) > 0):
        raise InputError(where, "the time column is not increasing")
    values = coordinate_columns(columns, header, skeleton, where)
    names = tuple(skeleton.coordinate_names)
    Y = np.column_stack([values[n] for n in names])
    if not np.all(np.isfinite(Y)):
        raise InputError(where, "the coordinate columns hold non-finite numbers")
    lo, hi = (t[0], t[-1]) if window is None else window
    eps = 1e-9 * max(1.0, abs(t[-1]))
    if lo > hi or lo < t[0] - eps or hi > t[-1] + eps:
        raise InputError(where, f"time window [{lo:g}, {hi:g}] s is not inside the table's [{t[0]:g}, {t[-1]:g}] s")
    keep = (t >= lo - eps) & (t <= hi + eps)
    if keep.sum() < 2:
        raise InputError(where, f"time window [{lo:g}, {hi:g}] s holds fewer than 2 rows of the table")
    ts = t
    if lowpass_hz is not None:
        padded = [_padded(t, Y[:, i], len(t) // 2) for i in range(Y.shape[1])]
        ts = padded[0][0]
        Y = _finite(np.column_stack([lowpass(ts, y, lowpass_hz, where) for _, y in padded]), "filtering", where)
    speeds = _finite(_natural_quintic(ts, Y, where)(ts, 1), "differentiating", where)
    accelerations = _finite(_natural_quintic(ts, speeds, where)(ts, 1), "differentiating", where)
    rows = np.searchsorted(ts, t[keep] - eps)  # the frames' rows in the (padded) table
    return Kinematics(t[keep], names, Y[rows], speeds[rows], accelerations[rows], str(path), lowpass_hz)


__all__ = ["Kinematics", "coordinate_columns", "lowpass", "read_kinematics"]
