"""Initial guesses on the NLP grid: from bounds, linear between initial and final, or from a trajectory."""
from __future__ import annotations

import numpy as np

from .trajectory import Trajectory


def _mid(lo: float, hi: float) -> float:
    if np.isfinite(lo) and np.isfinite(hi):
        return 0.5 * (lo + hi)
    if np.isfinite(lo):
        return max(lo, 0.0)
    if np.isfinite(hi):
        return min(hi, 0.0)
    return 0.0


def from_bounds(problem, nlp, linear: bool = False) -> Trajectory:
    """Midpoints of the bounds (or the model's own default guess for a variable, e.g. low muscle
    activations); with ``linear``, states go linearly from their initial to their final value
    (midpoints of those bounds) where both are given."""
    lay, infos = nlp.layout, problem.infos
    s = nlp.extras["fractions"]
    tf = _mid(*problem.spec.final_time)

    model_guess = getattr(problem.model, "default_guess", lambda name: None)

    def rows(names, n_points, use_endpoints):
        out = np.zeros((len(names), n_points))
        for i, n in enumerate(names):
            info = infos[n]
            mid = _mid(*info.bounds)
            if model_guess(n) is not None and info.bounds[0] <= model_guess(n) <= info.bounds[1]:
                mid = model_guess(n)
            a = _mid(*info.initial) if info.initial is not None else mid
            b = _mid(*info.final) if info.final is not None else mid
            out[i] = a + (b - a) * s if (use_endpoints and linear) else mid
        return out

    X = rows(lay.state_names, lay.n_points, True)
    U = rows(lay.control_names, lay.n_points, False)
    Z = rows(lay.algebraic_names, lay.n_points, False)
    time = problem.spec.initial_time + (tf - problem.spec.initial_time) * s
    return Trajectory(time, lay.state_names, X, lay.control_names, U, lay.algebraic_names, Z)


def to_w(traj: Trajectory, nlp) -> np.ndarray:
    """Pack a trajectory (resampled to the NLP grid, matched by name) into a scaled decision vector."""
    lay = nlp.layout
    tf = float(traj.time[-1])
    grid = np.asarray(nlp.time(tf)).ravel()
    t = traj.resample(grid)

    def rows(names, have_names, values, n_cols, first):
        out = np.zeros((len(names), n_cols))
        for i, n in enumerate(names):
            if n in have_names:
                out[i] = values[have_names.index(n)][first:]
        return out

    first_u = lay.n_points - lay.n_u_points
    X = rows(lay.state_names, t.state_names, t.states, lay.n_points, 0)
    U = rows(lay.control_names, t.control_names, t.controls, lay.n_u_points, first_u)
    Z = rows(lay.algebraic_names, t.algebraic_names, t.algebraics, lay.n_u_points, first_u)
    return lay.pack(X, U, Z, tf if lay.tf_index is not None else None)
