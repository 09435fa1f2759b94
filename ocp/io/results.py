"""Run directories: ``results/<problem>/<timestamp>-<hash>/`` written atomically, never overwritten.

Contents: ``summary.json``, ``solution.npz`` (trajectory + scaled w and multipliers for
warm starts), ``solution.sto`` (OpenSim-readable; OpenSim state names for .osim models),
``run.yaml`` (resolved problem, package versions, git commit), ``ipopt.log``,
``figures/*.png``.
"""
from __future__ import annotations

import datetime
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import yaml

from .sto import write_sto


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


def new_run_dir(root: str | Path, problem: str) -> tuple[Path, Path]:
    """(temporary folder to write into, final folder name) under root/problem/."""
    base = Path(root) / problem
    base.mkdir(parents=True, exist_ok=True)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    digest = hashlib.sha1(f"{stamp}{os.getpid()}{np.random.random()}".encode()).hexdigest()[:7]
    final = base / f"{stamp}-{digest}"
    tmp = Path(tempfile.mkdtemp(prefix=".tmp-", dir=base))
    return tmp, final


def opensim_state_names(model_spec) -> dict[str, str]:
    """sinew variable name → OpenSim state path (/jointset/<joint>/<coordinate>/value|speed)."""
    out = {}
    for j in model_spec.joints:
        for c in j.coordinates:
            out[f"/q/{c.name}"] = f"/jointset/{j.name}/{c.name}/value"
            out[f"/qdot/{c.name}"] = f"/jointset/{j.name}/{c.name}/speed"
    return out


def write_run(tmp: Path, final: Path, run, sol, summary: dict, figures: bool = True) -> Path:
    """Fill the temporary folder and rename it into place (atomic on one filesystem)."""
    spec = run.problem.spec
    sol_values = sol.unseal() if sol.sealed else sol
    sol_values.to_npz(tmp / "solution.npz", w=sol.w, lam_w=sol.lam_w, lam_g=sol.lam_g,
                      success=np.array(sol.success))
    model_spec = run.problem.model.skeleton.spec
    osim = model_spec.source.lower().endswith(".osim")
    rename = opensim_state_names(model_spec) if osim else {}
    cols = {rename.get(n, n): sol_values.get(n) for n in (*sol.state_names, *sol.control_names)}
    write_sto(tmp / "solution.sto", sol_values.time, cols, name=spec.name)
    (tmp / "summary.json").write_text(json.dumps(summary, indent=2))
    run_yaml = {"problem": spec.resolved, "problem_file": spec.file, "versions": package_versions(),
                "git_commit": git_commit(Path(spec.file).resolve().parent)}
    (tmp / "run.yaml").write_text(yaml.safe_dump(run_yaml, sort_keys=False))
    if figures:
        from ..analysis.figures import write_model_figures
        from ..analysis.plots import write_figures
        write_figures(sol_values, tmp / "figures")
        write_model_figures(run, sol_values, tmp / "figures")
    if final.exists():  # never overwrite an earlier run
        final = final.with_name(final.name + "-" + hashlib.sha1(str(tmp).encode()).hexdigest()[:4])
    os.rename(tmp, final)
    return final


def discard(tmp: Path) -> None:
    shutil.rmtree(tmp, ignore_errors=True)
