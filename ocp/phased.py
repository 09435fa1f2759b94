"""Solve a multi-phase problem (ocp/problem/phases.py): one NLP per phase, composed into one.

Each phase is transcribed on its own (:meth:`Problem.transcribe`), wrapped as a CasADi
Function ``(w_k, p) → (f_k, g_k)`` and called on its slice of the composite decision vector
``w = [w_0; w_1; …]``. The composite constraints are ``[g_0; g_1; …; links]``: continuity of the
shared states at each phase boundary (physical units) and equality of optimised design
parameters across phases. NLP parameters ``p`` are shared by all phases.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from itertools import pairwise

import casadi as ca
import numpy as np

from .errors import InputError
from .nlp import NLP, GridCall
from .problem.phases import PhasedSpec
from .problem.problem import build_problem
from .run import Run, ipopt_settings, most_violated, summary
from .solver import Solver, SolverResult
from .trajectory import Solution, Trajectory
from .transcription import transcribe


@dataclass
class PhasedRun:
    """The phases' :class:`Run` objects (each with its own NLP, never solved alone), the composite
    NLP and its solver. ``w_slices``/``g_slices`` locate each phase in the composite vectors."""

    spec: PhasedSpec
    runs: tuple[Run, ...]
    nlp: NLP
    solver: Solver
    w_slices: tuple[slice, ...]
    g_slices: tuple[slice, ...]

    @classmethod
    def build(cls, spec: PhasedSpec, output_file: str | None = None, print_level: int | None = None,
              progress: bool = False) -> PhasedRun:
        t_start = time.perf_counter()
        runs = []
        for ps in spec.phases:
            problem = build_problem(ps)
            runs.append(Run(problem, transcribe(problem), None))
        nlps = [r.nlp for r in runs]
        p_names = nlps[0].p_names
        for name, n in zip(spec.phase_names, nlps):
            if n.p_names != p_names:
                raise InputError(f"{spec.file}: phases.{name}", f"NLP parameters {list(n.p_names)} differ from the "
                                                                 f"first phase's {list(p_names)}")
        sizes = [n.n_variables for n in nlps]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        w = ca.MX.sym("w", int(offsets[-1]))
        p = ca.MX.sym("p", len(p_names))
        w_slices = tuple(slice(int(a), int(b)) for a, b in pairwise(offsets))
        fs, gs, terms, calls = [], [], [], []
        for k, n in enumerate(nlps):
            # each phase's expressions on its slice of w (substituted together, so the per-point
            # calls stay shared nodes of f and g: per-point derivatives work on the composite)
            n_grid = len(n.grid_calls[0].grid) if n.grid_calls else 0
            grid = n.grid_calls[0].grid if n.grid_calls else ()
            exprs = ca.substitute([n.f, n.g, n.objective_terms(n.w, n.p), *grid, *(c.out for c in n.grid_calls)],
                                  [n.w, n.p], [w[w_slices[k]], p])
            fs.append(exprs[0])
            gs.append(exprs[1])
            terms.append(exprs[2])
            phase_grid = tuple(exprs[3:3 + n_grid])
            calls += [GridCall(c.fn, c.extra, out, phase_grid) for c, out in zip(n.grid_calls, exprs[3 + n_grid:])]
        g_sizes = [n.n_constraints for n in nlps]
        g_off = np.concatenate([[0], np.cumsum(g_sizes)]).astype(int)
        g_slices = tuple(slice(int(a), int(b)) for a, b in pairwise(g_off))
        links, labels = _links(spec, nlps, w, w_slices)
        g = ca.vertcat(*gs, *links)
        n_links = len(links)
        nlp = NLP(w=w, p=p, p_names=p_names, p_default=nlps[0].p_default, f=ca.sum1(ca.vertcat(*fs)), g=g,
                  lbw=np.concatenate([n.lbw for n in nlps]), ubw=np.concatenate([n.ubw for n in nlps]),
                  lbg=np.concatenate([*(n.lbg for n in nlps), np.zeros(n_links)]),
                  ubg=np.concatenate([*(n.ubg for n in nlps), np.zeros(n_links)]),
                  layout=None, g_labels=tuple(lab for n in nlps for lab in n.g_labels) + tuple(labels),
                  time=None, objective_terms=ca.Function("objective_terms", [w, p], [ca.vertcat(*terms)]),
                  goal_names=tuple(f"{ph}/{gn}" for ph, n in zip(spec.phase_names, nlps) for gn in n.goal_names),
                  build_time_s=time.perf_counter() - t_start,
                  grid_calls=tuple(calls), threads=nlps[0].threads, phase_names=spec.phase_names, n_links=n_links)
        settings = ipopt_settings(spec.solver, output_file, print_level)
        return cls(spec, tuple(runs), nlp, Solver(nlp, settings, progress=progress), w_slices, g_slices)

    def summary_text(self) -> str:
        parts = [f"{name}: {r.nlp.summary()}" for name, r in zip(self.spec.phase_names, self.runs)]
        return (f"{len(self.runs)} phases, {self.nlp.n_variables} variables, {self.nlp.n_constraints} constraints "
                f"({self.nlp.n_links} links)\n  " + "\n  ".join(parts))

    def default_guess(self) -> list[Trajectory]:
        """Each phase's own default guess (its ``guess:`` settings), in order."""
        return [r.default_guess() for r in self.runs]

    def solve(self, guess: list[Trajectory] | None = None, warm: PhasedSolution | None = None,
              parameters: dict[str, float] | None = None) -> PhasedSolution:
        """Solve from per-phase guesses (default: each phase's own), or warm-start (primal and dual)
        from an earlier solution of the same problem."""
        p = self.runs[0].parameter_vector(parameters)
        if warm is not None:
            result = self.solver.solve(warm.w, warm.lam_w, warm.lam_g, p=p)
        else:
            guess = guess or self.default_guess()
            w0 = np.concatenate([r.initial_w(g) for r, g in zip(self.runs, guess)])
            result = self.solver.solve(w0, p=p)
        return self.solution(result)

    def solution(self, result: SolverResult) -> PhasedSolution:
        """Per-phase solutions on absolute time (each phase starts where the previous ended), each
        with its own objective terms; the solver facts are the composite solve's."""
        out, t_end = [], None
        for r, ws, gs in zip(self.runs, self.w_slices, self.g_slices):
            part = dataclasses.replace(result, w=result.w[ws], lam_w=result.lam_w[ws], lam_g=result.lam_g[gs])
            sol = r.solution(part)
            if t_end is not None:
                sol = sol.replace(time=sol.time - sol.time[0] + t_end)
            t_end = float(sol.time[-1])
            out.append(sol.replace(objective=float(sum(sol.objective_terms.values()))))
        terms = {f"{phase}/{goal}": v for phase, sol in zip(self.spec.phase_names, out)
                 for goal, v in sol.objective_terms.items()}  # = nlp.goal_names, already evaluated per phase
        return PhasedSolution(tuple(out), result, terms)


def _links(spec: PhasedSpec, nlps, w, w_slices) -> tuple[list, list[str]]:
    """Boundary constraints (= 0) and their labels: continuity of the shared states from each
    phase's last grid point to the next phase's first, and equal design parameters."""
    links, labels = [], []
    for k in range(1, len(nlps)):
        a, b = nlps[k - 1].layout, nlps[k].layout
        wa, wb = w[w_slices[k - 1]], w[w_slices[k]]
        between = f"phase {spec.phase_names[k - 1]} to {spec.phase_names[k]}"
        for name in spec.linked(a.state_names, b.state_names):  # X is stored point after point
            ia = (a.n_points - 1) * len(a.state_names) + a.state_names.index(name)
            ib = b.state_names.index(name)
            links.append(wb[ib] * b.scale[ib] - wa[ia] * a.scale[ia])
            labels.append(f"{spec.file}: continuity of '{name}' from {between}")
        for j, name in enumerate(b.design_names):
            if name in a.design_names:
                ia, ib = a.param_offset + a.design_names.index(name), b.param_offset + j
                links.append(wb[ib] * b.scale[ib] - wa[ia] * a.scale[ia])
                labels.append(f"{spec.file}: design parameter '{name}' equal from {between}")
    return links, labels


@dataclass(frozen=True)
class PhasedSolution:
    """The phases' solutions and the composite solver result (for warm starts)."""

    phases: tuple[Solution, ...]
    result: SolverResult
    objective_terms: dict[str, float]

    success = property(lambda self: self.result.success)
    status = property(lambda self: self.result.status)
    iterations = property(lambda self: self.result.iterations)
    objective = property(lambda self: self.result.objective)
    solve_time_s = property(lambda self: self.result.solve_time_s)
    w = property(lambda self: self.result.w)
    lam_w = property(lambda self: self.result.lam_w)
    lam_g = property(lambda self: self.result.lam_g)

    def joined(self) -> Trajectory:
        """The phases joined into one trajectory over the variables all phases share (the first
        phase's order); the first point of each later phase (the boundary, equal to the previous
        end for continuous states) is dropped. Works on failed (sealed) solutions too."""
        sols = [s.unseal() if s.sealed else s for s in self.phases]
        names = [tuple(n for n in getattr(sols[0], group) if all(n in getattr(s, group) for s in sols))
                 for group in ("state_names", "control_names", "algebraic_names")]
        parts = [[] for _ in range(4)]
        for k, s in enumerate(sols):
            keep = slice(0 if k == 0 else 1, None)
            parts[0].append(s.time[keep])
            for i, group in enumerate(names, start=1):
                parts[i].append(np.array([s.get(n)[keep] for n in group]).reshape(len(group), -1))
        return Trajectory(np.concatenate(parts[0]), names[0], np.hstack(parts[1]), names[1], np.hstack(parts[2]),
                          names[2], np.hstack(parts[3]))


def phased_summary(prun: PhasedRun, sol: PhasedSolution, wall_time_s: float) -> dict:
    """summary.json of a multi-phase run: the composite solve and each phase's summary."""
    nlp = prun.nlp
    return {"problem": prun.spec.name, "status": "success" if sol.success else "failed",
            "ipopt_status": sol.status, "iterations": sol.iterations, "objective": sol.objective,
            "objective_terms": sol.objective_terms, "wall_time_s": wall_time_s,
            "nlp_build_time_s": nlp.build_time_s, "solver_init_time_s": prun.solver.init_time_s,
            "solve_time_s": sol.solve_time_s, "n_variables": nlp.n_variables, "n_constraints": nlp.n_constraints,
            "final_time": float(sol.phases[-1].time[-1]), **most_violated(nlp, sol),
            "phases": {name: {**summary(r, s, wall_time_s), "initial_time": float(s.time[0])}
                       for name, r, s in zip(prun.spec.phase_names, prun.runs, sol.phases)}}
