"""Trajectory (the guess and solution currency) and Solution (a trajectory plus solver facts).

A trajectory holds named rows over grid times: states (n_states × n_points), controls and
algebraics (× n_points; for Radau the first point repeats the first collocation point), and
the final time. Stored as ``.npz`` (never pickled) with the names.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Trajectory:
    time: np.ndarray
    state_names: tuple[str, ...]
    states: np.ndarray
    control_names: tuple[str, ...]
    controls: np.ndarray
    algebraic_names: tuple[str, ...]
    algebraics: np.ndarray

    def get(self, name: str) -> np.ndarray:
        """The values of one variable over time."""
        for names, values in ((self.state_names, self.states), (self.control_names, self.controls),
                              (self.algebraic_names, self.algebraics)):
            if name in names:
                return values[names.index(name)]
        raise KeyError(f"no variable '{name}' in this trajectory")

    def resample(self, time: np.ndarray) -> Trajectory:
        """Linear interpolation onto new times (s), by the normalized time of each trajectory."""
        s_old = (self.time - self.time[0]) / (self.time[-1] - self.time[0])
        s_new = (time - time[0]) / (time[-1] - time[0])

        def interp(a):
            return np.array([np.interp(s_new, s_old, row) for row in a]).reshape(a.shape[0], len(time))
        return replace(self, time=np.asarray(time, float), states=interp(self.states), controls=interp(self.controls),
                       algebraics=interp(self.algebraics))

    def compare_rms(self, other: Trajectory, names=None) -> dict[str, float]:
        """RMS difference per variable after resampling `other` onto this trajectory's times."""
        o = other.resample(self.time)
        names = names or [n for n in self.state_names if n in o.state_names]
        return {n: float(np.sqrt(np.mean((self.get(n) - o.get(n)) ** 2))) for n in names}

    def to_npz(self, path: str | Path, **extra) -> None:
        np.savez(path, time=self.time, state_names=np.array(self.state_names, dtype=str), states=self.states,
                 control_names=np.array(self.control_names, dtype=str), controls=self.controls,
                 algebraic_names=np.array(self.algebraic_names, dtype=str), algebraics=self.algebraics, **extra)

    @classmethod
    def from_npz(cls, path: str | Path) -> Trajectory:
        with np.load(path, allow_pickle=False) as d:
            return cls(d["time"], tuple(d["state_names"].tolist()), d["states"], tuple(d["control_names"].tolist()),
                       d["controls"], tuple(d["algebraic_names"].tolist()), d["algebraics"])


@dataclass(frozen=True)
class Solution(Trajectory):
    """A solved trajectory. When the solver failed it is *sealed*: the values raise on
    access until :meth:`unseal` is called; status, iterations and objective stay readable."""

    success: bool = False
    status: str = ""
    iterations: int = 0
    objective: float = float("nan")
    objective_terms: dict[str, float] = field(default_factory=dict)
    solve_time_s: float = 0.0
    lam_w: np.ndarray | None = None
    lam_g: np.ndarray | None = None
    w: np.ndarray | None = None
    sealed: bool = False
    parameters: dict[str, float] = field(default_factory=dict)
    #: a multi-phase solution: each phase's solution (on absolute time, its own objective terms);
    #: this trajectory is the phases joined. Empty for a single phase.
    phases: tuple[Solution, ...] = ()

    def __repr__(self) -> str:
        return (f"Solution(success={self.success}, status={self.status!r}, iterations={self.iterations}, "
                f"objective={self.objective!r}, sealed={self.sealed})")

    def __getattribute__(self, name):
        if name in ("states", "controls", "algebraics") and object.__getattribute__(self, "sealed"):
            raise RuntimeError(f"the solver failed ({object.__getattribute__(self, 'status')}); this solution is "
                               "sealed: call .unseal() to look at the non-converged values")
        return object.__getattribute__(self, name)

    def unseal(self) -> Solution:
        return self.replace(sealed=False)

    def replace(self, **changes) -> Solution:
        """A copy with `changes` (field values), sealed or not as this one unless `changes` say
        (``dataclasses.replace`` reads every field and so fails on a sealed solution)."""
        from dataclasses import fields

        values = {f.name: object.__getattribute__(self, f.name) for f in fields(self)}
        return Solution(**{**values, **changes})
