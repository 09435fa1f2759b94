"""Run directories of static optimisation (as ``sinew solve`` writes them, docs/static_vs_dynamic.md):
``summary.json``, ``run.yaml``, ``activations.sto`` (``/forceset/<m>/activation`` per muscle,
reserve controls ``/forceset/reserve_<coordinate>``), ``forces.sto`` (muscle forces
``/forceset/<m>`` in N, reserve torques in N m or N, per frame) and ``figures/``."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.results import discard, move_into_place, new_run_dir, write_meta
from ..io.sto import write_sto
from .solve import StaticSolution


def static_summary(sol: StaticSolution, wall_time_s: float) -> dict:
    """summary.json of a static run: status, sizes, times, the largest equilibrium error and the
    per-muscle peak activations and reserves."""
    pb = sol.problem
    eq = sol.equilibrium_error()
    torques = sol.reserve_torques
    out = {
        "problem": pb.name, "kind": "static", "success": sol.success, "status": sol.status,
        "iterations": sol.iterations, "objective": sol.objective, "wall_time_s": wall_time_s,
        "solve_time_s": sol.solve_time_s, "n_frames": pb.n_frames, "time": [float(pb.data.time[0]),
                                                                              float(pb.data.time[-1])],
        "criterion": pb.settings.criterion, "quantity": pb.settings.quantity, "exponent": pb.settings.exponent,
        "physiology": pb.settings.physiology,
        "metrics": {
            "max_equilibrium_error": float(eq.max()),
            "peak_activation": {m: float(v) for m, v in zip(pb.muscle_names, sol.activations.max(axis=0))},
            "peak_normalized_force": {m: float(v) for m, v in zip(pb.muscle_names,
                                                                    sol.normalized_forces().max(axis=0))},
            "reserve_rms": {c: float(np.sqrt(np.mean(torques[:, j] ** 2))) for j, (c, _) in enumerate(pb.reserves)},
            "reserve_peak": {c: float(np.abs(torques[:, j]).max()) for j, (c, _) in enumerate(pb.reserves)},
            "reserve_optimal_force": {c: f for c, f in pb.reserves},
        },
    }
    if pb.reference_forces is not None:  # static optimisation on a dynamic solution's own motion
        F0 = pb.max_isometric_force
        df = (sol.forces - pb.reference_forces) / F0
        da = sol.activations - pb.reference_activations
        out["static_vs_dynamic"] = {
            "solution": pb.data_source, "rms_normalized_force_difference": dict(zip(pb.muscle_names, _rms(df))),
            "rms_activation_difference": dict(zip(pb.muscle_names, _rms(da))),
            "peak_normalized_force_static": dict(zip(pb.muscle_names, (sol.forces / F0).max(axis=0).tolist())),
            "peak_normalized_force_dynamic": dict(zip(pb.muscle_names,
                                                      (pb.reference_forces / F0).max(axis=0).tolist()))}
    return out


def _rms(x: np.ndarray) -> list[float]:
    return np.sqrt(np.mean(x ** 2, axis=0)).tolist()


def _figures(sol: StaticSolution, folder: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    pb, t = sol.problem, sol.problem.data.time
    names = pb.muscle_names
    cols = min(3, len(names))
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.2 * rows), sharex=True, squeeze=False)
    for ax, i in zip(axes.ravel(), range(len(names))):
        ax.plot(t, sol.activations[:, i])
        ax.set_title(names[i], fontsize=9)
        ax.set_ylim(0, 1)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    fig.supxlabel("time (s)")
    fig.supylabel("activation (-)")
    fig.tight_layout()
    fig.savefig(folder / "activations.png", dpi=100)
    plt.close(fig)
    if pb.reserves:
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for j, (c, _) in enumerate(pb.reserves):
            ax.plot(t, sol.reserve_torques[:, j], label=c)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("reserve (N m or N)")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        fig.savefig(folder / "reserves.png", dpi=100)
        plt.close(fig)


def write_static_run(spec, sol: StaticSolution, root: str | Path, wall_time_s: float, figures: bool = True) -> Path:
    """Write the run directory atomically under ``root/<name>/`` (never overwriting); its path."""
    pb = sol.problem
    tmp, final = new_run_dir(root, pb.name)
    try:
        t = pb.data.time
        reserves = {f"/forceset/reserve_{c}": sol.reserve_controls[:, j] for j, (c, _) in enumerate(pb.reserves)}
        write_sto(tmp / "activations.sto", t, {**{f"/forceset/{m}/activation": sol.activations[:, i]
                                                 for i, m in enumerate(pb.muscle_names)}, **reserves},
                  name=f"{pb.name}.activations")
        write_sto(tmp / "forces.sto", t, {**{f"/forceset/{m}": sol.forces[:, i] for i, m in enumerate(pb.muscle_names)},
                                          **{f"/forceset/reserve_{c}": sol.reserve_torques[:, j]
                                             for j, (c, _) in enumerate(pb.reserves)}}, name=f"{pb.name}.forces")
        write_meta(tmp, spec, static_summary(sol, wall_time_s))
        if figures:
            _figures(sol, tmp / "figures")
        return move_into_place(tmp, final)
    except BaseException:
        discard(tmp)
        raise


__all__ = ["static_summary", "write_static_run"]
