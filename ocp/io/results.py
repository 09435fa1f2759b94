"""Run directories: ``results/<problem>/<timestamp>-<hash>/`` written atomically, never overwritten.

Contents: ``summary.json``, ``solution.npz`` (trajectory + scaled w and multipliers for
warm starts), ``solution.sto`` (a MocoTrajectory under OpenSim's names: opensim.MocoTrajectory loads it),
``outputs.sto`` (every model output over time),
``run.yaml`` (resolved problem, package versions, git commit), ``ipopt.log``,
``figures/*.png``.
"""
from __future__ import annotations

import datetime
import hashlib
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import yaml

from .. import interrupt
from .sto import write_moco_trajectory, write_sto


def package_versions() -> dict[str, str]:
    out = {}
    for pkg in ("sinew", "casadi", "pin", "numpy", "scipy"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def git_commit(folder: Path) -> str | None:
    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=folder, timeout=5)
        return r.stdout.strip() or None if r.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


#: the file in a partial run folder naming the process writing it ("<pid> <host>")
OWNER_FILE = ".owner"
#: a partial folder without an owner file (a writer killed between creating it and writing
#: the file) counts as abandoned after this long (s)
UNOWNED_AGE_S = 3600.0


def new_run_dir(root: str | Path, problem: str) -> tuple[Path, Path]:
    """(temporary folder to write into, final folder name) under root/problem/. The temporary
    folder is hidden (``.tmp-*``, never read as a run) and names its owner; partial folders of
    dead owners (runs killed by SIGKILL) are removed first."""
    base = Path(root) / problem
    base.mkdir(parents=True, exist_ok=True)
    remove_stale_partials(base)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    digest = hashlib.sha1(f"{stamp}{os.getpid()}{np.random.random()}".encode()).hexdigest()[:7]
    final = base / f"{stamp}-{digest}"
    tmp = Path(tempfile.mkdtemp(prefix=".tmp-", dir=base))
    (tmp / OWNER_FILE).write_text(f"{os.getpid()} {socket.gethostname()}")
    return tmp, final


def remove_stale_partials(base: Path) -> list[Path]:
    """Remove the partial run folders (``.tmp-*``) under `base` whose writing process is dead:
    on this host and no longer running, or unowned for :data:`UNOWNED_AGE_S`. Returns them."""
    removed, host = [], socket.gethostname()
    for tmp in base.glob(".tmp-*"):
        try:
            pid, _, owner_host = (tmp / OWNER_FILE).read_text().partition(" ")
            stale = owner_host == host and not _alive(int(pid))
        except (OSError, ValueError):
            try:
                stale = time.time() - tmp.stat().st_mtime > UNOWNED_AGE_S
            except OSError:  # removed meanwhile
                continue
        if stale:
            shutil.rmtree(tmp, ignore_errors=True)
            removed.append(tmp)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def _write_trajectory(folder: Path, phase, traj, name: str, meta: dict | None = None, **arrays) -> None:
    """solution.npz (every variable, with the solver vectors in ``arrays``) and solution.sto, a
    MocoTrajectory under OpenSim's names (:func:`ocp.io.sto.write_moco_trajectory`) of a
    trajectory of `phase`'s model."""
    traj.to_npz(folder / "solution.npz", **arrays)
    design = phase.nlp.layout.design_names  # Moco's parameters are design variables, not fixed NLP parameters
    parameters = {k: v for k, v in (getattr(traj, "parameters", None) or {}).items() if k in design}
    write_moco_trajectory(folder / "solution.sto", traj, phase.problem.model.skeleton.spec, name=name,
                          parameters=parameters, meta=meta)
    write_outputs(folder / "outputs.sto", phase, traj, name)


def write_outputs(path: Path, phase, traj, name: str) -> None:
    """outputs.sto: every model output (``dynamics.output`` names: forces, joint reactions,
    positions, muscle quantities, ...; one column per component, SI units) at the grid points."""
    from ..analysis.metrics import model_outputs

    write_sto(path, traj.time, model_outputs(phase.problem.model, traj), name=f"{name} outputs")


def write_meta(tmp: Path, spec, summary: dict) -> None:
    (tmp / "summary.json").write_text(json.dumps(summary, indent=2))
    run_yaml = {"problem": spec.resolved, "problem_file": spec.file, "versions": package_versions(),
                "git_commit": git_commit(Path(spec.file).resolve().parent)}
    (tmp / "run.yaml").write_text(yaml.safe_dump(run_yaml, sort_keys=False))


def write_run(tmp: Path, final: Path, run, sol, summary: dict, figures: bool = True) -> Path:
    """Fill the temporary folder and rename it into place (atomic on one filesystem). A
    multi-phase run writes the joined trajectory (solution.npz with the composite solver
    vectors, solution.sto, figures/ of the whole motion drawn with the first phase's model) and
    one folder per phase, ``phases/<name>/`` (solution.npz, solution.sto)."""
    values = sol.unseal() if sol.sealed else sol
    first = run.phases[0]
    meta = {"objective": sol.objective, "status": sol.status, "success": str(bool(sol.success)).lower(),
            "num_iterations": sol.iterations}
    _write_trajectory(tmp, first, values, run.spec.name, meta, w=sol.w, lam_w=sol.lam_w, lam_g=sol.lam_g,
                      success=np.array(sol.success))
    write_meta(tmp, run.spec, summary)
    for ph, s in zip(run.phases if sol.phases else (), sol.phases):
        folder = tmp / "phases" / ph.name
        folder.mkdir(parents=True)
        _write_trajectory(folder, ph, s.unseal() if s.sealed else s, f"{run.spec.name}.{ph.name}")
    if figures:
        from ..analysis.figures import write_model_figures
        from ..analysis.plots import write_figures
        write_figures(values, tmp / "figures")
        lay = first.nlp.layout
        if values.state_names == lay.state_names and values.control_names == lay.control_names:
            write_model_figures(first, values, tmp / "figures", title=run.spec.name)
    return move_into_place(tmp, final)


def read_run_solution(folder: str | Path):
    """The converged-or-not solution a run directory stores (solution.npz): its trajectory with
    the scaled solver vectors ``w``, ``lam_w``, ``lam_g`` and ``success``, for warm starts."""
    from ..trajectory import Solution, Trajectory

    npz = Path(folder) / "solution.npz"
    traj = Trajectory.from_npz(npz)
    with np.load(npz, allow_pickle=False) as d:
        w, lam_w, lam_g = d["w"], d["lam_w"], d["lam_g"]
        success = bool(d["success"]) if "success" in d else True
    return Solution(traj.time, traj.state_names, traj.states, traj.control_names, traj.controls,
                    traj.algebraic_names, traj.algebraics, success=success, w=w, lam_w=lam_w, lam_g=lam_g)


def fits(nlp, sol) -> bool:
    """Whether a stored solution's solver vectors belong to an NLP of `nlp`'s size (a primal and
    dual warm start is possible)."""
    return sol.w is not None and sol.w.shape == (nlp.n_variables,) and sol.lam_g.shape == (nlp.n_constraints,)


def move_into_place(tmp: Path, final: Path) -> Path:
    """Rename the filled temporary folder to its run name (atomic on one filesystem), dropping
    its owner file; never over an earlier run."""
    interrupt.check()  # a signal swallowed while writing: the partial folder is discarded
    (tmp / OWNER_FILE).unlink(missing_ok=True)
    if final.exists():  # never overwrite an earlier run
        final = final.with_name(final.name + "-" + hashlib.sha1(str(tmp).encode()).hexdigest()[:4])
    os.rename(tmp, final)
    return final


def discard(tmp: Path) -> None:
    shutil.rmtree(tmp, ignore_errors=True)
