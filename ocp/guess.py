"""Initial guesses on the NLP grid: from bounds, linear between initial and final, or from a trajectory."""
from __future__ import annotations

import re

import numpy as np

from .model.contact import place_on_ground
from .trajectory import Trajectory


def _mid(lo: float, hi: float) -> float:
    if np.isfinite(lo) and np.isfinite(hi):
        return 0.5 * (lo + hi)
    if np.isfinite(lo):
        return max(lo, 0.0)
    if np.isfinite(hi):
        return min(hi, 0.0)
    return 0.0


def from_bounds(problem, nlp, linear: bool = False, settings: dict | None = None) -> Trajectory:
    """Midpoints of the bounds (or the model's own default guess for a variable, e.g. low muscle
    activations); with ``linear``, states go linearly from their initial to their final value
    (midpoints of those bounds) where both are given. `settings`: the ``guess:`` mapping to
    apply (default the problem's; a ``guess.starts`` entry gives another)."""
    lay, infos = nlp.layout, problem.infos
    s = nlp.fractions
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
    g = problem.spec.guess if settings is None else settings
    tf = g.get("final_time", tf)
    time = problem.spec.initial_time + (tf - problem.spec.initial_time) * s

    def matching(pattern, names):
        return [i for i, n in enumerate(names) if re.fullmatch(pattern, n)]

    for pattern, value in g.get("initial", {}).items():  # guess-only start values (constant unless `final`)
        X[matching(pattern, lay.state_names)] = value
    for pattern, value in g.get("final", {}).items():  # guess-only end values (linear from the initial value)
        for i in matching(pattern, lay.state_names):
            X[i] = X[i, 0] + (value - X[i, 0]) * s
    knots: dict[int, list[tuple[float, float]]] = {}  # guess-only intermediate values, per state
    for point in g.get("via", []):
        for pattern, value in point["values"].items():
            for i in matching(pattern, lay.state_names):
                knots.setdefault(i, []).append((point["at"], value))
    for i, ks in knots.items():  # piecewise linear: initial -> via values in time order -> final
        ts, vs = zip(*sorted(ks))
        X[i] = np.interp(s, (0.0, *ts, 1.0), (X[i, 0], *vs, X[i, -1]))
    for pattern, value in g.get("values", {}).items():  # constants
        for names, M in ((lay.state_names, X), (lay.control_names, U), (lay.algebraic_names, Z)):
            M[matching(pattern, names)] = value
    if "ground_contact" in g:
        place_on_ground(problem.model.skeleton, lay.state_names, X, g["ground_contact"])
    if g.get("speeds") == "from_coordinates":
        _speeds_from_coordinates(problem.model.skeleton, time, lay.state_names, X, lay.algebraic_names, Z)
    if "/time" in lay.state_names:  # a clock (ocp/dynamics/prescribed.py) is the time itself
        X[lay.state_names.index("/time")] = time
    return Trajectory(time, lay.state_names, X, lay.control_names, U, lay.algebraic_names, Z)


def _speeds_from_coordinates(skeleton, time, state_names, X, algebraic_names, Z) -> None:
    """/qdot/ rows as the time derivative of the /q/ rows, /qddot/ as that of /qdot/ (in place)."""
    for c in skeleton.coordinate_names:
        if f"/q/{c}" in state_names and f"/qdot/{c}" in state_names:
            v = np.gradient(X[state_names.index(f"/q/{c}")], time)
            X[state_names.index(f"/qdot/{c}")] = v
            if f"/qddot/{c}" in algebraic_names:
                Z[algebraic_names.index(f"/qddot/{c}")] = np.gradient(v, time)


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


def from_table(problem, nlp, path) -> Trajectory:
    """A guess from a table's columns (sinew names, OpenSim state paths or coordinate names;
    degrees converted). A table that spans the problem's time window is cut to it (by absolute
    time); speeds (and accelerations) it lacks are the time derivatives of its coordinates (and
    accelerations it lacks, of its speeds); Moco's names are read too (a Moco solution); a
    clock state ``/time`` is the time itself; other variables are 0."""
    from .errors import InputError
    from .io.sto import read_sto, variable_columns

    time, cols, header = read_sto(path)
    lay = nlp.layout
    names = [*lay.state_names, *lay.control_names, *lay.algebraic_names]
    found = variable_columns(names, cols, header, problem.model.skeleton.spec)
    if not found:
        raise InputError(str(path), "no table column matches a variable of the problem (expected sinew names, "
                                    "OpenSim state paths or coordinate names)")
    t0, tf = problem.spec.initial_time, problem.spec.final_time[1]
    if time[0] <= t0 and time[-1] >= tf and (time[0] < t0 or time[-1] > tf):  # cut to the window
        window = np.concatenate([[t0], time[(time > t0) & (time < tf)], [tf]])
        found = {n: np.interp(window, time, v) for n, v in found.items()}
        time = window
    if "/time" in lay.state_names and "/time" not in found:
        found["/time"] = time

    def stack(group):
        return np.array([found.get(n, np.zeros_like(time)) for n in group]).reshape(len(group), len(time))
    X, Z = stack(lay.state_names), stack(lay.algebraic_names)
    if not any(n.startswith("/qdot/") for n in found):
        _speeds_from_coordinates(problem.model.skeleton, time, lay.state_names, X, lay.algebraic_names, Z)
    elif not any(n.startswith("/qddot/") for n in found):  # e.g. an explicit-mode Moco solution: no accelerations
        for n in lay.algebraic_names:
            if n.startswith("/qddot/") and "/qdot/" + n[len("/qddot/"):] in found:
                Z[lay.algebraic_names.index(n)] = np.gradient(found["/qdot/" + n[len("/qddot/"):]], time)
    return Trajectory(time, lay.state_names, X, lay.control_names, stack(lay.control_names), lay.algebraic_names, Z)
