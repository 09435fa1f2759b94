"""Full-stride gait figures from a half gait cycle (SI units, forces in body weights).

A symmetric half-cycle problem (periodicity with right and left swapped) solves the first half
of the stride; the second half is its mirror image: the right leg then does what the left did,
shifted by the half-cycle duration T. :func:`mirror` builds the stride [0, 2T] that way, and the
figures plot it over % of the gait cycle (so predicted and reference cycles of different
duration compare) against the reference tables, mirrored identically:

* ``stride_grf.png``: vertical and horizontal (ground x axis, the walking direction) ground
  reaction of the right foot over the stride, in body weights, against ``references.grf``
  (columns ``ground_force_r_vx``/``_vy``, as OpenSim's referenceGRF.sto);
* ``stride_joint_angles.png``: right hip, knee and ankle angles and the pelvis tilt (deg) against
  ``references.coordinates``;
* ``stride_joint_reactions.png``: right hip and knee joint reaction magnitudes (body weights).

References come from the problem's ``references:`` mapping or, failing that, from its
``state_tracking`` and ``contact_tracking`` goal files.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .metrics import _up, body_contact_forces, body_weight, output_along
from .plots import pyplot


def mirror(time: np.ndarray, right: np.ndarray, left: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stride (% of the full cycle, 0–100) and the right side's signal over it: the half cycle,
    then the left side's, shifted by the half-cycle duration (the point at 50 % appears once)."""
    T = time[-1] - time[0]
    t = np.concatenate([time, time[1:] + T]) - time[0]
    return 100.0 * t / (2.0 * T), np.concatenate([right, left[1:]])


def references(spec) -> dict[str, Path]:
    """{'coordinates': path, 'grf': path} of the reference tables for this problem (those found)."""
    from ..yamlio import beside

    out = {k: Path(v) for k, v in spec.references.items()}
    for goal, key in (("state_tracking", "coordinates"), ("contact_tracking", "grf")):
        for g in spec.goals:
            if g.type == goal and key not in out:
                out[key] = beside(spec.file, g.params["file"])
    return out


def _foot_grf(feet: dict[str, np.ndarray], side: str) -> np.ndarray:
    """Ground reaction (3, n_points; N) on the bodies ending in ``_<side>``, from
    :func:`body_contact_forces`."""
    return sum(f for body, f in feet.items() if body.endswith(f"_{side}"))


def _sides(template: str, columns) -> tuple[np.ndarray, np.ndarray] | None:
    r, l_ = template.format(side="r"), template.format(side="l")
    return (columns[r], columns[l_]) if r in columns and l_ in columns else None


def _stride_axes(plt, n: int, title: str):
    fig, axes = plt.subplots(n, 1, figsize=(7, 2.2 * n), sharex=True, squeeze=False)
    fig.suptitle(title, fontsize=10)
    return fig, axes[:, 0]


def _finish(plt, fig, axes, folder: Path, name: str) -> Path:
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel("stride (% of the gait cycle)")
    fig.tight_layout()
    path = folder / f"{name}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_stride_figures(run, sol, folder: str | Path) -> list[Path]:
    """The three stride figures above; returns the paths written (joint angles and joint
    reactions only where the model has the right/left coordinates and joints)."""
    from ..io.sto import read_sto, variable_columns

    plt = pyplot()
    folder = Path(folder)
    sk = run.problem.model.skeleton
    refs = references(run.problem.spec)
    bw, up = body_weight(sk), _up(sk)
    out = []
    if sk.spec.contact_spheres:
        feet = body_contact_forces(run, sol)
        fr, fl = _foot_grf(feet, "r"), _foot_grf(feet, "l")
        fig, axes = _stride_axes(plt, 2, "right-foot ground reaction over the stride (mirrored half cycle)")
        ref = None
        if "grf" in refs:
            rt, rc, _ = read_sto(refs["grf"])
            ref = rt, rc
        for ax, label, proj, comp in ((axes[0], "vertical", up, "vy"), (axes[1], "horizontal (x)",
                                                                        np.array([1.0, 0.0, 0.0]), "vx")):
            t, y = mirror(sol.time, proj @ fr / bw, proj @ fl / bw)
            ax.plot(t, y, label="sinew")
            if ref is not None and (pair := _sides("ground_force_{side}_" + comp, ref[1])):
                ts, ys = mirror(ref[0], pair[0] / bw, pair[1] / bw)
                ax.plot(ts, ys, "k--", lw=1, label=refs["grf"].name)
            ax.set_ylabel(f"{label} GRF (BW)")
        out.append(_finish(plt, fig, axes, folder, "stride_grf"))
    names = [n for n in sol.state_names if n.startswith("/q/")]
    rows = [(f"{base}_r", f"/q/{base}_r", f"/q/{base}_l") for base in ("hip_flexion", "knee_angle", "ankle_angle")
            if f"/q/{base}_r" in names and f"/q/{base}_l" in names]
    rows += [(n[3:], n, n) for n in names if n.endswith("_tilt")]
    if rows:
        ref = None
        if "coordinates" in refs:
            rt, rc, header = read_sto(refs["coordinates"])
            ref = rt, variable_columns([n for _, a, b in rows for n in (a, b)], rc, header, sk.spec)
        fig, axes = _stride_axes(plt, len(rows), "right-leg joint angles over the stride (mirrored half cycle: _l after 50 %)")
        for ax, (label, right, left) in zip(axes, rows):
            t, y = mirror(sol.time, np.degrees(sol.get(right)), np.degrees(sol.get(left)))
            ax.plot(t, y, label="sinew")
            if ref is not None and right in ref[1] and left in ref[1]:
                ts, ys = mirror(ref[0], np.degrees(ref[1][right]), np.degrees(ref[1][left]))
                ax.plot(ts, ys, "k--", lw=1, label=refs["coordinates"].name)
            ax.set_ylabel(f"{label} (deg)", fontsize=8)
        out.append(_finish(plt, fig, axes, folder, "stride_joint_angles"))
    joints = {j.name for j in sk.spec.joints}
    pairs = [(base, f"{base}_r", f"{base}_l") for base in ("hip", "knee") if {f"{base}_r", f"{base}_l"} <= joints]
    if pairs:
        fig, axes = _stride_axes(plt, 1, "right-leg joint reaction magnitude over the stride")
        for base, right, left in pairs:
            r = np.linalg.norm(output_along(run, sol, f"joint_reaction/{right}/force_bw"), axis=0)
            lft = np.linalg.norm(output_along(run, sol, f"joint_reaction/{left}/force_bw"), axis=0)
            t, y = mirror(sol.time, r, lft)
            axes[0].plot(t, y, label=base)
        axes[0].set_ylabel("joint reaction (BW)")
        out.append(_finish(plt, fig, axes, folder, "stride_joint_reactions"))
    return out
