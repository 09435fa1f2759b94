"""Static optimisation: muscle activations frame by frame from the joint moments of a motion.

At every frame ``k`` of prescribed kinematics (``q, q̇, q̈``) with external loads ``W``,
inverse dynamics gives the joint moments ``τ_k``; the muscle forces ``F = a ∘ A_k + P_k`` (per
unit activation ``A`` and passive ``P``: ``A = F0``, ``P = 0`` without physiology; with it the
rigid-tendon De Groote force at activation 1 minus that at 0, and that at 0) and the reserve
torques ``S (f_opt ∘ e)`` must produce them::

    R_kᵀ (a ∘ A_k + P_k) + S (f_opt ∘ e_k) = τ_k          (R = -∂l/∂q, the moment arms)

minimising ``Σ_i w_i x_i^p + Σ_j e_j²`` (polynomial; ``x = a`` or ``F / F0``) or ``s + Σ e²``
with ``x_i <= s`` (min/max criterion, AnyBody's bound formulation). The frames are independent,
so all of them form one block-separable NLP: one CasADi Function of a frame, mapped over the
frames (``Function.map``), solved once by Ipopt; nothing is built per frame in Python.
"""
from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import InputError
from .spec import StaticSettings, StaticSpec


@dataclass
class MotionData:
    """The per-frame numbers of a static problem (N frames, M muscles, n coordinates, SI units)."""

    time: np.ndarray                 # (N,) s
    q: np.ndarray                    # (N, n)
    qdot: np.ndarray
    qddot: np.ndarray
    tau: np.ndarray                  # (N, n) inverse dynamics with the external loads, N m or N
    moment_arms: np.ndarray          # (N, M, n) m or -
    lengths: np.ndarray              # (N, M) muscle–tendon lengths, m
    speeds: np.ndarray               # (N, M) their lengthening speeds, m/s
    per_activation: np.ndarray       # (N, M) N per unit activation
    passive: np.ndarray              # (N, M) N
    wrenches: np.ndarray             # (N, 6, n_bodies) external loads, ground origin and axes


@dataclass
class StaticProblem:
    """A static-optimisation problem ready to solve: model, muscles, reserves and the frames."""

    name: str
    skeleton: object
    muscle_names: tuple[str, ...]
    max_isometric_force: np.ndarray  # (M,) N
    reserves: tuple[tuple[str, float], ...]  # (coordinate, optimal force N m or N)
    settings: StaticSettings
    data: MotionData
    paths: object = None
    solver: dict = field(default_factory=dict)
    #: with ``motion.solution``: that run's muscle forces (N) and activations at the frames (N × M)
    reference_forces: np.ndarray | None = None
    reference_activations: np.ndarray | None = None
    data_source: str = ""

    @property
    def n_frames(self) -> int:
        return len(self.data.time)

    @property
    def reserve_matrix(self) -> np.ndarray:
        """(n, n_reserves): the generalized force of each reserve's unit control (its optimal force
        on its coordinate)."""
        S = np.zeros((self.skeleton.n_q, len(self.reserves)))
        index = {c: i for i, c in enumerate(self.skeleton.coordinate_names)}
        for j, (c, f) in enumerate(self.reserves):
            S[index[c], j] = f
        return S

    def weights(self) -> np.ndarray:
        """Per-muscle weights: the first ``weights`` regex that matches (fullmatch), else 1."""
        out = np.ones(len(self.muscle_names))
        for i, m in enumerate(self.muscle_names):
            for pattern, w in self.settings.weights.items():
                if re.fullmatch(pattern, m):
                    out[i] = w
                    break
        return out


def _per_frame(mapped, N: int) -> np.ndarray:
    """(N, rows, cols) from a mapped Function's output, which stacks each frame's block side by side."""
    return np.stack(np.split(np.asarray(mapped), N, axis=1))


def motion_data(skeleton, paths, muscles, kinematics, wrenches: np.ndarray, physiology: bool,
                passive: bool = True) -> MotionData:
    """Inverse dynamics, moment arms and muscle force coefficients at every frame (mapped Functions)."""
    N, n = kinematics.n_frames, skeleton.n_q
    Q, V, Acc = kinematics.q.T, kinematics.qdot.T, kinematics.qddot.T
    W = np.hstack(list(wrenches))  # 6 × (n_bodies N), as Function.map stacks inputs
    tau = np.asarray(skeleton.inverse_dynamics.map(N)(Q, V, Acc, W)).T
    L, R = paths.lengths_and_moment_arms.map(N)(Q)
    L = np.asarray(L)                                       # M × N
    R = _per_frame(R, N)                                    # N × M × n
    speed = -np.einsum("kmj,kj->km", R, kinematics.qdot).T  # M × N, lengthening positive
    F0 = np.asarray(muscles.params.max_isometric_force, dtype=float)
    if physiology:
        f = muscles.rigid_force.map(N)
        one = np.asarray(f(np.ones_like(L), L, speed)[0])   # tendon force at activation 1
        zero = np.asarray(f(np.zeros_like(L), L, speed)[0])
        per_activation, at_zero = (one - zero).T, zero.T * (1.0 if passive else 0.0)
    else:
        per_activation, at_zero = np.tile(F0, (N, 1)), np.zeros((N, len(F0)))
    return MotionData(kinematics.time, kinematics.q, kinematics.qdot, kinematics.qddot, tau, R, L.T, speed.T,
                      per_activation, at_zero, wrenches)


def build_static(spec: StaticSpec, kinematics=None) -> StaticProblem:
    """Load the model, the motion and the loads of a static problem file and compute its frames;
    `kinematics` (:class:`~ocp.model.kinematics.Kinematics`, e.g. another tool's processed
    coordinates, speeds and accelerations) replaces the file's ``motion.coordinates``."""
    from ..model import load_model
    from ..model.external_loads import read_external_loads
    from ..model.kinematics import read_kinematics
    from ..model.muscles import MuscleSet
    from ..model.paths import MusclePaths, muscle_parameters
    from ..model.skeleton import Skeleton

    model_spec = load_model(spec.model)
    skeleton = Skeleton(model_spec)
    specs = [m for m in model_spec.muscles if re.fullmatch(spec.include, m.name)]
    if not specs:
        raise InputError(f"{spec.file}: muscles.include", f"pattern {spec.include!r} matches no muscle of the model "
                                                          f"({len(model_spec.muscles)} muscles)")
    paths = MusclePaths(skeleton, specs)
    muscles = MuscleSet(muscle_parameters(specs))
    run = None
    if kinematics is None and spec.motion.solution:
        where = f"{spec.file}: motion.solution ({spec.motion.solution})"
        kinematics, run = solution_motion(spec.motion.solution, skeleton, spec.motion.window, where)
    kin = kinematics or read_kinematics(spec.motion.coordinates, skeleton, lowpass_hz=spec.motion.lowpass_hz,
                                        window=spec.motion.window,
                                        where=f"{spec.file}: motion.coordinates ({spec.motion.coordinates})")
    W = np.zeros((kin.n_frames, 6, len(skeleton.body_names)))
    if spec.motion.external_loads:
        where = f"{spec.file}: motion.external_loads ({spec.motion.external_loads})"
        loads = read_external_loads(spec.motion.external_loads, skeleton, where=where)
        loads.check_times(kin.time, where)
        W = W + loads.wrenches(skeleton, kin.time, kin.q)
    if run is not None and model_spec.contact_spheres:  # the run's own ground reactions
        from ..model.contact import contact_forces_function

        wrench = contact_forces_function(skeleton).map(kin.n_frames)(kin.q.T, kin.qdot.T)[2]
        W = W + _per_frame(wrench, kin.n_frames)
    reserves = []
    for c in skeleton.coordinate_names:
        force = next((f for pattern, f in spec.reserves.items() if re.fullmatch(pattern, c)), None)
        if force is not None:
            reserves.append((c, force))
    for pattern in spec.reserves:
        if not any(re.fullmatch(pattern, c) for c in skeleton.coordinate_names):
            raise InputError(f"{spec.file}: reserves.{pattern}", "matches no coordinate of the model; coordinates: "
                                                                 + ", ".join(skeleton.coordinate_names))
    data = motion_data(skeleton, paths, muscles, kin, W, spec.settings.physiology, spec.settings.passive)
    names = tuple(m.name for m in specs)
    forces, acts = run_muscle_forces(run, names, muscles, data) if run is not None else (None, None)
    return StaticProblem(spec.name, skeleton, names, np.asarray(muscles.params.max_isometric_force, dtype=float),
                         tuple(reserves), spec.settings, data, paths, dict(spec.solver), forces, acts,
                         spec.motion.solution or spec.motion.coordinates or "")


def solution_motion(run_dir, skeleton, window, where: str):
    """(Kinematics at the grid points of a converged ``sinew solve`` run, (trajectory, rows)):
    ``/q``, ``/qdot`` and (implicit dynamics) ``/qddot`` of every coordinate, else q̈ from a
    natural quintic spline through q̇; repeated times (phase joins) are dropped."""
    import json
    from pathlib import Path

    from ..model.kinematics import Kinematics, _natural_quintic
    from ..trajectory import Trajectory

    folder = Path(run_dir)
    summary = folder / "summary.json"
    status = json.loads(summary.read_text()).get("status") if summary.is_file() else None
    if status != "success":
        raise InputError(where, f"the run did not converge (summary.json: status {status}): its motion is no optimum")
    traj = Trajectory.from_npz(folder / "solution.npz")
    names = skeleton.coordinate_names
    missing = [f"/{k}/{c}" for k in ("q", "qdot") for c in names if f"/{k}/{c}" not in traj.state_names]
    if missing:
        raise InputError(where, f"the run has no states {', '.join(missing)} (is it a run of this model?)")
    t, rows = np.unique(traj.time, return_index=True)
    Q = np.column_stack([traj.get(f"/q/{c}")[rows] for c in names])
    V = np.column_stack([traj.get(f"/qdot/{c}")[rows] for c in names])
    if all(f"/qddot/{c}" in traj.algebraic_names for c in names):
        A = np.column_stack([traj.get(f"/qddot/{c}")[rows] for c in names])
    else:
        A = _natural_quintic(t, V)(t, 1)
    lo, hi = (t[0], t[-1]) if window is None else window
    keep = (t >= lo - 1e-12) & (t <= hi + 1e-12)
    if keep.sum() < 2:
        raise InputError(where, f"time window [{lo:g}, {hi:g}] s holds fewer than 2 grid points of the run "
                                f"([{t[0]:g}, {t[-1]:g}] s)")
    kin = Kinematics(t[keep], tuple(names), Q[keep], V[keep], A[keep], str(folder))
    return kin, (traj, rows[keep])


def run_muscle_forces(run, names, muscles, data: MotionData):
    """(forces N, activations) of muscles `names` in a run at the frames: F0 × its normalized
    tendon-force states (elastic tendons), else the rigid-tendon force of its activations at the
    frames' lengths and speeds; (None, None) if the run lacks those muscles."""
    traj, rows = run
    act = [f"/muscle/{m}/activation" for m in names]
    if not all(a in traj.state_names for a in act):
        return None, None
    A = np.column_stack([traj.get(a)[rows] for a in act])
    F0 = np.asarray(muscles.params.max_isometric_force, dtype=float)
    tendon = [f"/muscle/{m}/tendon_force" for m in names]
    if all(f in traj.state_names for f in tendon):
        return np.column_stack([traj.get(f)[rows] for f in tendon]) * F0, A
    N = len(data.time)
    return np.asarray(muscles.rigid_force.map(N)(A.T, data.lengths.T, data.speeds.T)[0]).T, A


@dataclass
class StaticSolution:
    """Per-frame activations, muscle forces and reserves of a static optimisation (SI units)."""

    problem: StaticProblem
    success: bool
    status: str
    iterations: int
    objective: float
    activations: np.ndarray      # (N, M)
    forces: np.ndarray           # (N, M) N
    reserve_controls: np.ndarray  # (N, n_reserves)
    solve_time_s: float

    @property
    def reserve_torques(self) -> np.ndarray:
        """(N, n_reserves) N m or N."""
        return self.reserve_controls * np.array([f for _, f in self.problem.reserves])

    def equilibrium_error(self) -> np.ndarray:
        """(N,) largest |R^T F + reserves − τ| per frame (N m or N)."""
        d = self.problem.data
        tau = np.einsum("kmj,km->kj", d.moment_arms, self.forces) + self.reserve_controls @ self.problem.reserve_matrix.T
        return np.abs(tau - d.tau).max(axis=1)

    def normalized_forces(self) -> np.ndarray:
        return self.forces / self.problem.max_isometric_force


def _frame_function(pb: StaticProblem) -> tuple[ca.Function, int, int]:
    """(frame Function (v, d) -> (objective, g), variables per frame, data per frame)."""
    M, n, nr = len(pb.muscle_names), pb.skeleton.n_q, len(pb.reserves)
    s = pb.settings
    minmax = s.criterion == "minmax"
    v = ca.SX.sym("v", M + nr + (1 if minmax else 0))
    a, e = v[:M], v[M:M + nr]
    d = ca.SX.sym("d", n + M * n + 2 * M)
    tau, R = d[:n], ca.reshape(d[n:n + M * n], M, n)
    A, P = d[n + M * n:n + M * n + M], d[n + M * n + M:]
    F = a * A + P
    g = [ca.mtimes(R.T, F) + ca.mtimes(ca.DM(pb.reserve_matrix), e) - tau]
    x = a if s.quantity == "activation" else F / ca.DM(pb.max_isometric_force)
    reserve_cost = ca.sumsqr(e)
    if minmax:
        objective = v[-1] + reserve_cost
        g.append(x - v[-1])
    else:
        p = s.exponent
        power = x ** 2 if p == 2 else (x ** 2 + 1e-12) ** (p / 2)
        objective = ca.dot(ca.DM(pb.weights()), power) + reserve_cost
    f = ca.Function("static_frame", [v, d], [objective, ca.vertcat(*g)], ["v", "d"], ["objective", "g"])
    return f, v.numel(), d.numel()


def _frame_data(pb: StaticProblem) -> np.ndarray:
    """(n_data, N): per frame [τ; vec(R) (column-major, M × n); A; P]."""
    d = pb.data
    cols = [np.concatenate([d.tau[k], d.moment_arms[k].ravel(order="F"), d.per_activation[k], d.passive[k]])
            for k in range(len(d.time))]
    return np.column_stack(cols)


def solve_static(pb: StaticProblem) -> StaticSolution:
    """Solve all frames as one NLP (module docstring)."""
    f, nv, nd = _frame_function(pb)
    N, M, nr = pb.n_frames, len(pb.muscle_names), len(pb.reserves)
    minmax = pb.settings.criterion == "minmax"
    V, D = ca.SX.sym("V", nv, N), ca.SX.sym("D", nd, N)
    obj, G = f.map(N)(V, D)
    n = pb.skeleton.n_q
    lbg_frame = np.concatenate([np.zeros(n), np.full(M, -np.inf)]) if minmax else np.zeros(n)
    ubg_frame = np.zeros(len(lbg_frame))
    lo, hi = pb.settings.activation_bounds
    lbv = np.concatenate([np.full(M, lo), np.full(nr, -np.inf), [0.0] if minmax else []])
    ubv = np.concatenate([np.full(M, hi), np.full(nr, np.inf), [np.inf] if minmax else []])
    x0 = np.concatenate([np.full(M, min(max(0.1, lo), hi)), np.zeros(nr), [1.0] if minmax else []])
    opts = {"ipopt.tol": pb.solver.get("tolerance", 1e-10),
            "ipopt.constr_viol_tol": pb.solver.get("constraint_tolerance", 1e-10),
            "ipopt.max_iter": pb.solver.get("max_iterations", 1000),
            "ipopt.print_level": pb.solver.get("print_level", 0), "print_time": False,
            "ipopt.linear_solver": pb.solver.get("linear_solver", "mumps"), "ipopt.sb": "yes"}
    solver = ca.nlpsol("static_optimisation", "ipopt", {"x": ca.vec(V), "p": ca.vec(D), "f": ca.sum2(obj),
                                                        "g": ca.vec(G)}, opts)
    t0 = time.perf_counter()
    r = solver(x0=np.tile(x0, N), p=_frame_data(pb).ravel(order="F"), lbx=np.tile(lbv, N), ubx=np.tile(ubv, N),
               lbg=np.tile(lbg_frame, N), ubg=np.tile(ubg_frame, N))
    elapsed = time.perf_counter() - t0
    stats = solver.stats()
    X = np.asarray(r["x"]).reshape(nv, N, order="F").T
    a, e = X[:, :M], X[:, M:M + nr]
    d = pb.data
    return StaticSolution(pb, bool(stats["success"]), str(stats["return_status"]), int(stats["iter_count"]),
                          float(r["f"]), a, a * d.per_activation + d.passive, e, elapsed)


__all__ = ["MotionData", "StaticProblem", "StaticSolution", "build_static", "motion_data", "solve_static"]
