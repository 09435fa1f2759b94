"""Running a study: continuation chains of points, each point warm-started from the nearest
converged one, on Dask workers or in this process.

A study run directory ``results/<study>/<run-id>/`` holds ``study.yaml`` (the study as read,
versions), ``points/<k>/`` (one ``sinew solve`` run directory per point, written atomically:
a finished point is complete or absent), ``logs/`` (each worker's Ipopt log) and, once the
points are done, ``study.csv``, ``study.json`` and ``figures/`` (ocp/study/results.py).

In each worker process a problem is built once per set of rebuilt keys (points differing
only in NLP parameter values share the NLP, its solvers and its sensitivity Functions). Along a
chain, point k starts from the converged point j of the chain nearest to it on the grid (the
fewest steps along the axes; of equally near ones the latest solved):

* same NLP layout (the same variables and constraint labels): a primal-dual warm start from
  j's ``w``, ``lam_w``, ``lam_g`` with Ipopt's warm-start options (``warm_start`` = j); with
  ``predictor: true``, first moved along j's exact sensitivities towards k's parameter values
  (``w_j + τ dw/dp Δp``, ``λ_j + τ dλ/dp Δp``, τ ≤ 1 keeping 1 % of every distance to the
  bounds) when j computed them in this process;
* another layout (e.g. a swept mesh size): j's trajectory interpolated onto k's grid, a cold
  start (``interpolated from j``) — never a warm start with vectors of another NLP;
* no converged point yet (a chain's head): the problem's own start, as ``sinew solve`` does it
  (mesh continuation and ``guess.starts`` included; ``cold``).

A failed point is written (status failed) and the chain goes on from the nearest converged one.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from .. import interrupt
from .spec import Point, StudySpec

#: this worker process's built problems: (study file, build key) -> (run, sensitivities or None)
_RUNS: dict[tuple, tuple] = {}


def point_folder(run_dir: str | Path, k: int) -> Path:
    return Path(run_dir) / "points" / f"{k:04d}"


def layout_signature(nlp) -> str:
    """A digest of the NLP's layout: variable names and grid sizes, constraint labels. Equal
    digests mean a stored solution's vectors line up with this NLP's."""
    lay = nlp.layout
    h = hashlib.sha1(repr((nlp.n_variables, nlp.n_constraints, lay.state_names, lay.control_names,
                           lay.algebraic_names, lay.n_points, lay.n_u_points, lay.tf_index, lay.design_names)).encode())
    for label in nlp.g_labels:
        h.update(label.encode())
    return h.hexdigest()[:16]


def _spec(study: StudySpec, point: Point):
    from ..problem.phases import load_spec

    return load_spec(study.problem, study.problem_overrides(point))


def _key(study: StudySpec, point: Point) -> tuple:
    return study.file, study.problem, study.build_key(point)


def _build(study: StudySpec, point: Point, log: Path, run=None):
    """(run, sensitivities) for the point's build key: cached, or built now (or `run`, just
    built by a cold solve), with Ipopt's log in `log`."""
    from ..run import Run
    from .sensitivity import Sensitivities

    key = _key(study, point)
    if key not in _RUNS:
        if run is None:
            run = Run.build(_spec(study, point), output_file=str(log), print_level=0)
        wanted = study.sensitivities or study.predictor and any(a.kind == "parameter" for a in study.axes)
        sens = Sensitivities(run, list(study.sensitivities), f"{study.file}: sensitivities") if wanted else None
        _RUNS[key] = (run, sens)
    return _RUNS[key]


def solve_point(study: StudySpec, point: Point, previous, log_dir: Path):
    """Solve one point. `previous` is (solution, point index, layout signature, predictor) of
    the nearest converged point of the chain, or None; the predictor is (dw/dp, dλ_g/dp, the
    parameter values there) or None. Returns (run, sensitivities, solution, warm-start
    note, report for summary.json, Ipopt log text slice)."""
    from ..run import LogSlice, solve_continued

    log = log_dir / f"worker-{os.getpid()}-{abs(hash(study.build_key(point))) % 10**8}.log"
    params = study.parameter_values(point)
    cached = _RUNS.get(_key(study, point))
    report: dict = {}
    if point.start is not None:  # multi-start: this start's guess, cold
        run, sens = _build(study, point, log)
        piece = LogSlice(run.solver.settings.output_file)
        sol = run.solve(guess=run.default_guess(study.starts[point.start]), parameters=params)
        return run, sens, sol, "cold", report, piece
    if previous is None:  # a chain head: as `sinew solve` does it
        spec = _spec(study, point)
        if cached is not None and not (spec.mesh.refine_from or spec.guess.get("starts")):
            run, sens = cached  # an NLP this worker already built
            piece = LogSlice(run.solver.settings.output_file)
            return run, sens, run.solve(parameters=params), "cold", report, piece
        head_log = log_dir / f"worker-{os.getpid()}-point-{point.index:04d}.log"  # a new solver: its own log
        piece = LogSlice(str(head_log))
        new, sol, report = solve_continued(spec, log_dir=log_dir, output_file=str(head_log), print_level=0)
        _, sens = _build(study, point, log, new)  # the first NLP of its kind is kept for the warm starts
        return new, sens, sol, "cold", report, piece
    prev_sol, prev_k, prev_sig, predictor = previous
    run, sens = _build(study, point, log)
    piece = LogSlice(run.solver.settings.output_file)
    if prev_sig == layout_signature(run.nlp) and prev_sol.w is not None:
        start = prev_sol
        if predictor is not None:
            dw, dlam, p_prev = predictor
            step = _axis_values(study, run, params) - p_prev
            tau = _fraction_to_boundary(prev_sol.w, dw @ step, *run.nlp.bounds(run.parameter_vector(params)))
            start = prev_sol.replace(w=prev_sol.w + tau * (dw @ step), lam_g=prev_sol.lam_g + tau * (dlam @ step))
        return run, sens, run.solve(warm=start, parameters=params), str(prev_k), report, piece
    return run, sens, run.solve(guess=prev_sol.unseal(), parameters=params), f"interpolated from {prev_k}", report, piece


def _fraction_to_boundary(w, step, lower, upper, keep: float = 0.99) -> float:
    """The largest fraction (≤ 1) of `step` from `w` that keeps `keep` of every distance to the
    bounds (a predictor step that crosses bounds would be clipped into an inconsistent point)."""
    import numpy as np

    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(step > 0, (upper - w) / step, np.where(step < 0, (lower - w) / step, np.inf))
    return float(min(1.0, keep * np.nanmin(frac, initial=np.inf)))


def _axis_indices(study: StudySpec, run) -> list[int]:
    """The NLP parameter axes' indices into the run's ``p``, in axis order."""
    return [run.nlp.p_names.index(a.nlp_name) for a in study.axes if a.kind == "parameter"]


def _axis_values(study: StudySpec, run, params: dict):
    """The NLP parameter axes' values at a point, in axis order."""
    return run.parameter_vector(params)[_axis_indices(study, run)]


def _sensitivity_entry(study: StudySpec, point: Point, run, sens, sol) -> tuple[dict, tuple | None]:
    """(summary.json ``study.sensitivity``: the expressions' values and, per parameter axis,
    their derivatives ``d(<expr>)/d(<column>)``; the predictor (dw/dp, dλ_g/dp, axis values)
    for the next points, or None)."""
    if sens is None or not sol.success:
        return {}, None
    axes = [a for a in study.axes if a.kind == "parameter"]
    params = study.parameter_values(point)
    r = sens.at(sol, run.parameter_vector(params), _axis_indices(study, run), primal=study.predictor)
    derivs = {f"d({name})/d({a.column})": float(d[j]) for name, d in r.derivatives.items()
              for j, a in enumerate(axes)}
    entry = {"values": r.values, "derivatives": derivs, "error": r.error, "active_bounds": r.n_active_bounds,
             "active_constraints": r.n_active_constraints}
    predictor = (r.dw, r.dlam_g, _axis_values(study, run, params)) if r.dw is not None and axes else None
    return entry, predictor


def _nearest(study: StudySpec, point: Point, solved: dict[int, tuple]):
    """The solved point nearest to `point` on the grid (L1 steps; ties: the latest solved)."""
    if not solved:
        return None
    _, j = min(enumerate(solved), key=lambda t: (sum(abs(a - b) for a, b in zip(study.points[t[1]].grid, point.grid)),
                                                 -t[0]))
    return solved[j]


def run_chain(study: StudySpec, chain: Sequence[int], run_dir: str,
              on_point: Callable[[int, dict], None] | None = None) -> list[int]:
    """Solve a chain's points in order (a Dask task, or called in-process), writing each one
    atomically to ``points/<k>/``. Points already written (a resumed study or a retried task)
    are skipped, and a converged one among them is the next point's warm start. Returns the
    chain's point indices."""
    from ..io.results import read_run_solution, write_run
    from ..run import summary

    run_dir = Path(run_dir)
    log_dir = run_dir / "logs"
    log_dir.mkdir(parents=True, exist_ok=True)
    solved: dict[int, tuple] = {}  # converged points of this chain: k -> (solution, k, layout, predictor)
    for k in chain:
        point = study.points[k]
        folder = point_folder(run_dir, k)
        if (folder / "summary.json").is_file():
            info = json.loads((folder / "summary.json").read_text())
            if info.get("status") == "success":
                solved[k] = (read_run_solution(folder), k, info.get("study", {}).get("layout"), None)
            continue
        previous = _nearest(study, point, solved) if study.warm_start else None
        for stale in folder.parent.glob(f".tmp-{k:04d}-*"):  # a killed attempt's partial files
            shutil.rmtree(stale, ignore_errors=True)
        t0 = time.perf_counter()
        run, sens, sol, warm, report, piece = solve_point(study, point, previous, log_dir)
        if interrupt.stop_requested():  # SIGINT/SIGTERM in this process: the point stays unsolved (--resume)
            raise interrupt.Interrupted(interrupt.received())
        entry, predictor = _sensitivity_entry(study, point, run, sens, sol)
        info = {**summary(run, sol, time.perf_counter() - t0), **report}
        info["study"] = {"point": k, "values": dict(zip([a.column for a in study.axes], point.values)),
                         "start": point.start, "warm_start": warm, "layout": layout_signature(run.nlp),
                         "sensitivity": entry}
        tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{k:04d}-", dir=folder.parent))
        try:
            piece.copy_to(tmp / "ipopt.log")
            write_run(tmp, folder, run, sol, info, figures=study.figures)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        if sol.success:
            solved[k] = (sol, k, info["study"]["layout"], predictor if study.predictor else None)
        if on_point is not None:
            on_point(k, info)
    return list(chain)
