"""Small explicit ODE models implementing the DynamicsModel protocol, for transcription tests."""
from __future__ import annotations

import casadi as ca
import numpy as np

from ocp.problem.goals import Goal
from ocp.problem.problem import Problem, VariableInfo
from ocp.problem.spec import MeshSpec, ProblemSpec, SolverSpec


class ODEModel:
    """xdot = f(x, u) with named states/controls, no algebraics."""

    def __init__(self, states, controls, f, bounds=None):
        self.state_names, self.control_names = list(states), list(controls)
        self.algebraic_names, self.parameter_names = [], []
        x, u = ca.SX.sym("x", len(states)), ca.SX.sym("u", len(controls))
        z, p = ca.SX.sym("z", 0), ca.SX.sym("p", 0)
        self._args = [x, z, u, p]
        self.dynamics = ca.Function("dynamics", self._args, [f(x, u)], ["x", "z", "u", "p"], ["xdot"])
        self.residual = ca.Function("residual", self._args, [ca.SX(0, 1)], ["x", "z", "u", "p"], ["r"])
        self._bounds = bounds or {}

    def default_bounds(self, name):
        return self._bounds.get(name, (-np.inf, np.inf))

    def output(self, name):
        x, z, u, p = self._args
        for names, vec in ((self.state_names, x), (self.control_names, u)):
            if name in names:
                return ca.Function("out", self._args, [vec[names.index(name)]])
        raise KeyError(name)


def effort_goal(model, weight=1.0):
    x, z, u, p = model._args
    return Goal("effort", weight, "test", integrand=ca.Function("effort", [x, z, u, p], [ca.sumsqr(u)]))


def make_problem(model, goals, t_final, initial, final, n_intervals, scheme, degree=3, bounds=None, t0=0.0):
    spec = ProblemSpec(name="test", file="test", model="", mode="explicit", actuators=(), initial_time=t0,
                       final_time=t_final if isinstance(t_final, tuple) else (t_final, t_final),
                       mesh=MeshSpec(n_intervals, scheme, degree), variables=(), goals=(), constraints=(),
                       solver=SolverSpec(tolerance=1e-10, constraint_tolerance=1e-10, print_level=0))
    infos = {}
    for n in (*model.state_names, *model.control_names):
        b = (bounds or {}).get(n, model.default_bounds(n))
        infos[n] = VariableInfo(n, b, (initial[n],) * 2 if n in initial else None,
                                (final[n],) * 2 if n in final else None, 1.0)
    return Problem(spec, model, infos, tuple(goals), ())
