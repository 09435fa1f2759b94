"""Static against dynamic optimisation on one motion (``kind: compare`` files, ``sinew compare``).

::

    kind: compare
    name: walk_static_vs_dynamic
    dynamic: ../gait/predict_2d.yaml   # a problem file: solved first, as `sinew solve` solves it
    static:                             # static optimisation on the dynamic optimum's own motion
      reserves: {"pelvis_.*": 100.0, lumbar: 1.0}     # and contact forces (docs/static_vs_dynamic.md)
      muscles: {include: ".*"}
      static: {physiology: true, quantity: activation, exponent: 3}
      solver: {tolerance: 1.0e-10}
      time: [0.0, 0.5]                  # s, optional: the frames (grid points) to compare

Anderson & Pandy (2001) asked this of walking: solve a dynamic optimisation, run static
optimisation on its motion and compare the muscle forces. ``sinew compare`` writes a run
directory with ``summary.json`` (both runs' objectives, times, per-muscle RMS and peak
differences of F/F0 and activation, hip, knee and ankle contact forces in body weights),
``report.md`` and ``figures/forces.png``; the dynamic and
static runs are written as usual and named in it.
"""
from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..yamlio import Reader, beside, describe

TOP_KEYS = ("kind", "name", "dynamic", "static")
STATIC_SECTION_KEYS = ("reserves", "muscles", "static", "solver", "time")


@dataclass(frozen=True)
class CompareSpec:
    name: str
    file: str
    dynamic: str                 # the dynamic problem file
    static: Mapping[str, Any]    # the static file's keys besides kind, name, model and motion
    window: tuple[float, float] | None = None
    resolved: Mapping[str, Any] | None = None


def parse_compare(data: Mapping, file: str) -> CompareSpec:
    r = Reader(file)
    data = r.mapping(data, "", TOP_KEYS, required=("dynamic",))
    if data.get("kind", "compare") != "compare":
        r.fail("kind", f"expected compare, got {describe(data.get('kind'))}")
    name = r.name(data.get("name", Path(file).stem), "name")
    dynamic = beside(file, r.name(data["dynamic"], "dynamic"))
    if not dynamic.is_file():
        r.fail("dynamic", f"file not found: {dynamic}")
    static = dict(r.mapping(data.get("static", {}) or {}, "static", STATIC_SECTION_KEYS))
    window = None
    if "time" in static:
        window = tuple(r.vector(static.pop("time"), "static.time", "s", 2))
        if window[0] > window[1]:
            r.fail("static.time", f"start {window[0]} s is after end {window[1]} s")
    return CompareSpec(name, file, str(dynamic), static, window, dict(data))


def load_compare_spec(path: str | Path, overrides: Mapping[str, Any] | None = None) -> CompareSpec:
    from ..problem.spec import read_problem_data

    return parse_compare(read_problem_data(path, overrides), str(path))


def static_spec_for(spec: CompareSpec, model: str, run_dir: str | Path, check_solution: bool = True,
                    external_loads: str | None = None):
    """The :class:`~ocp.static.spec.StaticSpec` of the static side: the dynamic problem's model,
    the dynamic run's motion (``motion.solution``) and, if the dynamic problem applies an
    ExternalLoads file, the same loads; and the compare file's ``static`` keys (errors name the
    compare file)."""
    from .spec import parse_static

    motion: dict[str, Any] = {"solution": str(Path(run_dir).resolve())}
    if external_loads:
        motion["external_loads"] = str(Path(external_loads).resolve())
    if spec.window is not None:
        motion["time"] = list(spec.window)
    data = {"kind": "static", "name": f"{spec.name}_static", "model": model, "motion": motion, **spec.static}
    return parse_static(data, spec.file, check_solution)


def comparison(sol) -> dict:
    """Per-muscle RMS and peak F/F0 and activation of the static solution against the dynamic run."""
    pb = sol.problem
    F0 = pb.max_isometric_force
    fs, fd = sol.forces / F0, pb.reference_forces / F0
    rms = lambda x: np.sqrt(np.mean(x ** 2, axis=0))  # noqa: E731
    return {m: {"rms_force_difference": float(a), "peak_force_static": float(b), "peak_force_dynamic": float(c),
                "rms_activation_difference": float(d)}
            for m, a, b, c, d in zip(pb.muscle_names, rms(fs - fd), fs.max(axis=0), fd.max(axis=0),
                                     rms(sol.activations - pb.reference_activations))}


#: joints whose contact forces a comparison reports (those the model has)
CONTACT_JOINTS = ("hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l")


def joint_contact_forces(sol) -> dict[str, dict[str, np.ndarray]]:
    """{joint: {"static", "dynamic": |force| per frame (body weights)}}: the load through each
    joint of :data:`CONTACT_JOINTS` with the muscles along their paths
    (:func:`ocp.model.joint_loads.joint_reaction_function`), from the static and the dynamic
    muscle forces on the same motion and external loads."""
    from ..model.joint_loads import joint_reaction_function

    pb = sol.problem
    sk, d = pb.skeleton, pb.data
    joints = [j for j in CONTACT_JOINTS if j in {jj.name for jj in sk.spec.joints}]
    if not joints:
        return {}
    N = pb.n_frames
    f = joint_reaction_function(sk, pb.paths, joints, name="compare_joint_reactions").map(N)
    W = np.hstack(list(d.wrenches))
    weight = sk.spec.total_mass * float(np.linalg.norm(sk.spec.gravity))
    out: dict[str, dict[str, np.ndarray]] = {j: {} for j in joints}
    for key, forces in (("static", sol.forces), ("dynamic", pb.reference_forces)):
        # the map stacks each frame's 3 × n_joints block: column k n_joints + j is joint j at frame k
        F = np.asarray(f(d.q.T, d.qdot.T, d.qddot.T, forces.T, W)[0]).reshape(3, len(joints), N, order="F")
        for k, j in enumerate(joints):
            out[j][key] = np.linalg.norm(F[:, k, :], axis=0) / weight
    return out


def _figure(sol, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pb = sol.problem
    t, F0, names = pb.data.time, pb.max_isometric_force, pb.muscle_names
    cols = min(3, len(names))
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.2 * rows), sharex=True, squeeze=False)
    for i, ax in enumerate(axes.ravel()):
        if i >= len(names):
            ax.axis("off")
            continue
        ax.plot(t, pb.reference_forces[:, i] / F0[i], label="dynamic")
        ax.plot(t, sol.forces[:, i] / F0[i], "--", label="static")
        ax.set_title(names[i], fontsize=9)
    axes.ravel()[0].legend(fontsize=7)
    fig.supxlabel("time (s)")
    fig.supylabel("muscle force / F0 (-)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_comparison(spec: CompareSpec, sol, dynamic_run: Path, static_run: Path, root: str | Path,
                     times: Mapping[str, float]) -> Path:
    """The comparison run directory under ``root/<name>/`` (atomic, never overwriting)."""
    from ..io.results import discard, move_into_place, new_run_dir, write_meta

    dyn = json.loads((Path(dynamic_run) / "summary.json").read_text())
    per_muscle = comparison(sol)
    contact = joint_contact_forces(sol)
    worst = max(per_muscle, key=lambda m: per_muscle[m]["rms_force_difference"])
    summary = {"problem": spec.name, "kind": "compare", "success": bool(sol.success),
               "dynamic_run": str(dynamic_run), "static_run": str(static_run),
               "dynamic": {k: dyn.get(k) for k in ("status", "objective", "iterations", "wall_time_s", "final_time")},
               "static": {"status": sol.status, "objective": sol.objective, "iterations": sol.iterations,
                          "n_frames": sol.problem.n_frames, "max_equilibrium_error":
                              float(sol.equilibrium_error().max())},
               "times_s": dict(times), "per_muscle": per_muscle,
               "joint_contact_bw": {j: {"peak_static": float(v["static"].max()), "peak_dynamic": float(v["dynamic"].max()),
                                        "rms_difference": float(np.sqrt(np.mean((v["static"] - v["dynamic"]) ** 2)))}
                                    for j, v in contact.items()},
               "largest_rms_force_difference": {"muscle": worst, **per_muscle[worst]}}
    tmp, final = new_run_dir(root, spec.name)
    try:
        write_meta(tmp, spec, summary)
        _figure(sol, tmp / "figures" / "forces.png", f"{spec.name}: muscle forces, dynamic optimum vs static")
        lines = [f"# {spec.name}: static vs dynamic optimisation", ""]
        if not sol.success:
            lines += [f"**FAILED: the static optimisation ended with {sol.status}; the numbers below are its "
                      f"last iterate, not a solution.**", ""]
        lines += [
                 f"Dynamic problem `{spec.dynamic}` ({dyn.get('status')}, objective {dyn.get('objective'):.6g}, "
                 f"{dyn.get('wall_time_s', float('nan')):.1f} s): run `{dynamic_run}`.",
                 f"Static optimisation on its motion and contact forces ({sol.status}, {sol.problem.n_frames} frames, "
                 f"{sol.solve_time_s:.2f} s): run `{static_run}`.", "",
                 "| muscle | RMS Δ(F/F0) | peak F/F0 static | peak F/F0 dynamic | RMS Δ activation |",
                 "|---|---|---|---|---|"]
        lines += [f"| {m} | {v['rms_force_difference']:.4f} | {v['peak_force_static']:.3f} | "
                  f"{v['peak_force_dynamic']:.3f} | {v['rms_activation_difference']:.4f} |" for m, v in per_muscle.items()]
        if contact:
            lines += ["", "Joint contact forces (muscles along their paths, body weights):", "",
                      "| joint | peak static | peak dynamic | RMS difference |", "|---|---|---|---|"]
            lines += [f"| {j} | {v['peak_static']:.2f} | {v['peak_dynamic']:.2f} | {v['rms_difference']:.3f} |"
                      for j, v in summary["joint_contact_bw"].items()]
        if sol.problem.reserves:
            torques = sol.reserve_torques
            lines += ["", "Static reserves (N m or N; the dynamic run's are in its summary.json):", "",
                      "| coordinate | optimal force | RMS | peak |", "|---|---|---|---|"]
            lines += [f"| {c} | {f:g} | {np.sqrt(np.mean(torques[:, j] ** 2)):.3g} | {np.abs(torques[:, j]).max():.3g} |"
                      for j, (c, f) in enumerate(sol.problem.reserves)]
        lines += ["", f"Computation: dynamic {times.get('dynamic_s', float('nan')):.1f} s (its solve, or 0 with "
                      f"--dynamic-run), static {times.get('static_s', float('nan')):.2f} s (build, solve, write).",
                  "", "![forces](figures/forces.png)", ""]
        (tmp / "report.md").write_text("\n".join(lines))
        return move_into_place(tmp, final)
    except BaseException:
        discard(tmp)
        raise


__all__ = ["CompareSpec", "comparison", "load_compare_spec", "parse_compare", "static_spec_for", "write_comparison"]
