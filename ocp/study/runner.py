"""``sinew sweep``: a study's chains on a Dask cluster (or in this process), with progress.

* Default: a ``dask.distributed.LocalCluster`` of ``min(chains, cores)`` worker processes,
  one thread each, BLAS threads pinned to 1 (``OMP_NUM_THREADS`` and friends, and CasADi's
  OpenBLAS by the solver). A study with one chain runs in this process (a cluster gains
  nothing there); ``workers=0`` always does.
* ``scheduler="tcp://host:port"``: an existing cluster (dask-jobqueue, dask-kubernetes, …). Its
  workers need sinew installed and the run directory on a shared filesystem.

One Dask task per chain. A task that dies with its worker is retried on another (twice); it
skips the points already written, so no finished point is lost or solved twice.
"""
from __future__ import annotations

import datetime
import hashlib
import logging
import os
import time
from pathlib import Path

import yaml

from ..errors import InputError
from .spec import StudySpec
from .sweep import point_folder, run_chain

#: environment variables that pin BLAS/OpenMP pools to one thread in worker processes
THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")
#: times Dask re-runs a chain whose worker died
RETRIES = 2


def check_study(study: StudySpec):
    """Build the base problem at the first point (every parameter target and the model checked,
    no NLP) and check the sensitivity names; input errors name the file and key. Returns the
    problem."""
    from ..problem.phases import load_spec
    from ..problem.problem import build_problem
    from .sensitivity import check_name

    try:
        problem = build_problem(load_spec(study.problem, study.problem_overrides(study.points[0])))
    except InputError as exc:  # a swept quantity's error names the study's key, not the parameter made of it
        for axis in study.axes:
            if axis.kind == "parameter" and f"parameters.{axis.nlp_name}" in exc.where:
                raise InputError(f"{study.file}: parameters.{axis.path}", f"{exc.message} (in {study.problem})") \
                    from None
        raise
    for name in study.sensitivities:
        check_name(problem, name, f"{study.file}: sensitivities")
    return problem


def new_study_dir(root: str | Path, study: StudySpec) -> Path:
    """``root/<study>/<timestamp>-<hash>/`` with ``study.yaml`` (the study as read and the
    base problem's path)."""
    from ..io.results import package_versions

    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    digest = hashlib.sha1(f"{stamp}{os.getpid()}{time.perf_counter_ns()}".encode()).hexdigest()[:7]
    run_dir = Path(root) / study.name / f"{stamp}-{digest}"
    (run_dir / "points").mkdir(parents=True)
    meta = {"study": study.resolved, "study_file": study.file, "problem_file": study.problem,
            "points": len(study.points), "versions": package_versions()}
    (run_dir / "study.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    return run_dir


def check_resume(study: StudySpec, run_dir: str | Path) -> Path:
    """The run directory of `study` to continue; an input error if it is another study's."""
    run_dir = Path(run_dir)
    meta_file = run_dir / "study.yaml"
    if not meta_file.is_file():
        raise InputError(f"--resume {run_dir}", "not a study run directory (no study.yaml)")
    meta = yaml.safe_load(meta_file.read_text())
    if meta.get("study") != study.resolved:
        raise InputError(f"--resume {run_dir}", f"that run was made from another version of the study "
                                                f"(its study.yaml differs from {study.file})")
    (run_dir / "points").mkdir(exist_ok=True)
    return run_dir


def pending(study: StudySpec, run_dir: str | Path) -> list[tuple[int, ...]]:
    """The chains with a point not yet written."""
    return [c for c in study.chains if any(not (point_folder(run_dir, k) / "summary.json").is_file() for k in c)]


class Progress:
    """One line per change: a bar over the points (# converged, x failed, . to do), the counts
    and the running total of Ipopt iterations."""

    def __init__(self, study: StudySpec, run_dir: Path, stream=None, width: int = 30):
        import sys

        self.study, self.run_dir, self.stream, self.width = study, run_dir, stream or sys.stdout, width
        self._seen: dict[int, tuple[str, int]] = {}
        self._last = None

    def update(self, running: int) -> None:
        import json

        for p in self.study.points:
            if p.index not in self._seen:
                path = point_folder(self.run_dir, p.index) / "summary.json"
                if path.is_file():
                    info = json.loads(path.read_text())
                    self._seen[p.index] = (info["status"], int(info["iterations"]))
        n = len(self.study.points)
        ok = sum(s == "success" for s, _ in self._seen.values())
        failed = len(self._seen) - ok
        line = (ok, failed, running)
        if line == self._last:
            return
        self._last = line
        cells = ["#" if self._seen.get(p.index, ("", 0))[0] == "success" else "x" if p.index in self._seen else "."
                 for p in self.study.points]
        if n > self.width:  # one cell per group of points: the group's worst state
            size = -(-n // self.width)
            cells = ["x" if "x" in g else "." if "." in g else "#" for g in
                     ("".join(cells[i:i + size]) for i in range(0, n, size))]
        its = sum(i for _, i in self._seen.values())
        print(f"[{''.join(cells)}] {len(self._seen)}/{n} points: {ok} converged, {failed} failed, "
              f"{running} chain{'s' if running != 1 else ''} running; {its} iterations", file=self.stream, flush=True)


def run_study(study: StudySpec, run_dir: str | Path, workers: int | None = None, scheduler: str | None = None,
              quiet: bool = False, poll_s: float = 0.5) -> list[str]:
    """Solve every unwritten point of the study into `run_dir`. Returns the errors of chains
    that stopped on an exception (their finished points are kept); input errors are raised."""
    run_dir = Path(run_dir)
    chains = pending(study, run_dir)
    progress = Progress(study, run_dir) if not quiet else None
    if progress:
        progress.update(0)
    if not chains:
        return []
    n = workers if workers is not None else min(len(chains), os.cpu_count() or 1)
    if scheduler is None and (n == 0 or (workers is None and n == 1)):
        errors = []
        for chain in chains:
            try:
                run_chain(study, chain, str(run_dir),
                          on_point=(lambda k, info: progress.update(1)) if progress else None)
            except InputError:
                raise
            except Exception as exc:  # noqa: BLE001 - reported, the other chains go on
                errors.append(f"chain {list(chain)}: {type(exc).__name__}: {exc}")
        if progress:
            progress.update(0)
        return errors
    return _on_dask(study, run_dir, chains, n, scheduler, progress, poll_s)


def _on_dask(study, run_dir, chains, n_workers, scheduler, progress, poll_s) -> list[str]:
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        for var in THREAD_VARIABLES:
            os.environ[var] = "1"
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)
    client = Client(scheduler if scheduler is not None else cluster)
    try:
        tag = run_dir.name
        futures = [client.submit(run_chain, study, chain, str(run_dir), key=f"sinew-{tag}-chain-{i}", pure=False,
                                 retries=RETRIES) for i, chain in enumerate(chains)]
        while not all(f.done() for f in futures):
            if progress:
                progress.update(sum(not f.done() for f in futures))
            time.sleep(poll_s)
        errors = []
        for chain, f in zip(chains, futures):
            if f.status == "error":
                exc = f.exception()
                if isinstance(exc, InputError):
                    raise exc
                errors.append(f"chain {list(chain)}: {type(exc).__name__}: {exc}")
        if progress:
            progress.update(0)
        return errors
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


__all__ = ["Progress", "check_resume", "check_study", "new_study_dir", "pending", "run_study"]
