"""Hill-type muscles (De Groote 2016) on their paths as a component.

States ``/muscle/<m>/activation`` and, with an elastic tendon, ``/muscle/<m>/tendon_force``
(normalized); controls ``/control/<m>/excitation`` and, for the implicit tendon,
``/control/<m>/tendon_force_derivative`` (1/s). Generalized forces ``R(q)ᵀ F_T`` with the
moment arms ``R = −∂l/∂q`` of the path lengths ``l(q)`` (exact paths or the polynomial
surrogate). The implicit tendon adds the fibre–tendon equilibrium as a residual.

Muscle properties ``muscle/<m>/<property>`` (:data:`ocp.model.muscles.SYMBOLIC_PROPERTIES`,
SI units, e.g. ``muscle/soleus_r/tendon_slack_length``) may be NLP parameters or design
variables: the muscle equations then take them as symbols (exact derivatives, no rebuild).
So may the body-frame coordinates (m) of fixed and conditional path points,
``muscle/<m>/path/<point>/<x|y|z>`` (exact paths only; e.g. an attachment to design): lengths
and moment arms then come from :meth:`ocp.model.paths.MusclePaths.parametric`.
"""
from __future__ import annotations

import functools
import re

import casadi as ca

from ..errors import InputError
from ..model.muscles import OUTPUT_NAMES, SYMBOLIC_PROPERTIES
from .component import Base, Declaration, Equations, Outputs, System, Variable

#: default bounds of muscle variables: activation and excitation (-), normalized tendon force
#: (-, OpenSim's [0, 5]), its derivative (1/s, Moco's [-50, 50])
MUSCLE_BOUNDS = {"activation": (0.01, 1.0), "excitation": (0.01, 1.0), "tendon_force": (0.0, 5.0),
                 "tendon_force_derivative": (-50.0, 50.0)}
#: default guesses: low activation and excitation, small normalized tendon force, no change
MUSCLE_GUESS = {"activation": 0.05, "excitation": 0.05, "tendon_force": 0.1, "tendon_force_derivative": 0.0}


class Muscles(Base):
    """The selected muscles of the model (:class:`ocp.problem.spec.MuscleOptions`)."""

    name = "muscles"

    def __init__(self, skeleton, options, where: str = "", fit_ranges: dict | None = None):
        from ..model.muscles import MuscleSet
        from ..model.paths import MusclePaths, muscle_parameters

        self.skeleton = skeleton
        specs = [m for m in skeleton.spec.muscles if re.fullmatch(options.include, m.name)]
        if not specs:
            raise InputError(f"{where}dynamics.muscles.include", f"pattern {options.include!r} matches no muscle of the "
                                                                  f"model (muscles: {len(skeleton.spec.muscles)})")
        self.tendon = options.tendon
        self.paths = MusclePaths(skeleton, specs)
        if options.paths == "polynomial":  # fitted over the coordinates' ranges (docs/paths.md)
            from ..model.paths import fit_polynomial_paths
            self.paths = fit_polynomial_paths(self.paths, fit_ranges or {}, degree=options.polynomial_degree)
        self.muscles = MuscleSet(muscle_parameters(specs))
        self.values: dict = {}
        #: ((muscle, point, axis), parameter symbol) of the path point coordinates that are parameters
        self.point_parameters: list = []
        self._metabolic_rates: dict | None = None  # built on first use (ocp/model/metabolics.py)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.muscles.names)

    def declare(self) -> Declaration:
        def block(kind, var):
            return tuple(Variable(f"/{kind}/{m}/{var}", MUSCLE_BOUNDS[var], MUSCLE_GUESS[var]) for m in self.names)

        states = block("muscle", "activation") + (block("muscle", "tendon_force") if self.tendon != "rigid" else ())
        controls = block("control", "excitation") + (
            block("control", "tendon_force_derivative") if self.tendon == "implicit" else ())
        params = self.muscles.params
        targets = {f"muscle/{m}/{prop}": float(getattr(params, prop)[i])
                   for prop in SYMBOLIC_PROPERTIES for i, m in enumerate(self.names)}
        targets.update({t: value for t, (_, value) in self._point_targets.items()})
        return Declaration(states=states, controls=controls, parameter_targets=targets)

    @functools.cached_property
    def _point_targets(self) -> dict[str, tuple[tuple[int, int, int], float]]:
        """{``muscle/<m>/path/<point>/<axis>``: ((muscle, point, axis) indices, nominal m)} of the
        fixed and conditional path points (exact paths only)."""
        from ..model.paths import MusclePaths

        if not isinstance(self.paths, MusclePaths):
            return {}
        return {f"muscle/{m.name}/path/{p.name}/{axis}": ((i, j, k), float(p.location[k]))
                for i, m in enumerate(self.paths.muscles) for j, p in enumerate(m.path_points)
                if p.kind != "moving" for k, axis in enumerate("xyz")}

    def _geometry(self, s: System):
        """Muscle–tendon lengths and moment arms at ``s.q``, with the path point coordinates the
        problem made NLP parameters as symbols."""
        bound = s.bound({t: where for t, (where, _) in self._point_targets.items()})
        self.point_parameters = bound
        if not bound:
            return self.paths.lengths(s.q), self.paths.moment_arms(s.q)
        f = self.paths.parametric([where for where, _ in bound])
        return f(s.q, ca.vertcat(*[p for _, p in bound]))

    def _symbolic_properties(self, s: System) -> dict:
        """{property: SX column} for the properties of which the problem made any muscle's an
        NLP parameter (the others' entries stay numbers)."""
        cols = {}
        for prop in SYMBOLIC_PROPERTIES:
            idx = [(i, s.parameter(f"muscle/{m}/{prop}")) for i, m in enumerate(self.names)]
            if any(v is not None for _, v in idx):
                col = ca.SX(ca.DM(getattr(self.muscles.params, prop).reshape(-1, 1)))
                for i, v in idx:
                    if v is not None:
                        col[i] = v
                cols[prop] = col
        return cols

    def forces(self, s: System) -> None:
        """Tendon forces from the muscle states and controls; their generalized forces."""
        M = len(self.names)
        x, u = s.own(self, "states"), s.own(self, "controls")
        act, exc = x[:M], u[:M]
        length, arms = self._geometry(s)
        speed = -ca.mtimes(arms, s.v)  # dl/dt = (∂l/∂q) v = -R v
        symbolic = self._symbolic_properties(s)
        self.max_isometric_force = symbolic.get("max_isometric_force", ca.DM(self.muscles.params.max_isometric_force))
        self.optimal_fiber_length = symbolic.get("optimal_fiber_length", ca.DM(self.muscles.params.optimal_fiber_length))
        if symbolic:
            values, xdot, residual = self._symbolic_forces(symbolic, act, exc, length, speed, x, u)
        else:
            values, xdot, residual = self._numeric_forces(act, exc, length, speed, x, u)
        self.values = {"activation": act, "excitation": exc, "length": length, "speed": speed, "moment_arms": arms,
                       "tendon_force": values["tendon_force"], "values": values, "xdot": xdot, "residual": residual}
        s.tau = s.tau + ca.mtimes(arms.T, values["tendon_force"])

    def _symbolic_forces(self, symbolic, act, exc, length, speed, x, u):
        """Tendon forces, state derivatives and residuals with symbolic muscle properties."""
        from ..model.muscles import MuscleSet

        M, tendon = len(self.names), self.tendon
        mset = MuscleSet(self.muscles.params, symbolic=symbolic)
        ft = x[M:2 * M] if tendon != "rigid" else None
        dft = u[M:2 * M] if tendon == "implicit" else None
        values = mset.muscle_expressions(tendon, act, length, speed, ft, dft)
        xdot = [mset.activation_rate_expression(exc, act)]
        if tendon == "implicit":
            xdot.append(dft)
        elif tendon == "explicit":
            xdot.append(values["norm_tendon_force_derivative"])
        return values, xdot, [values["equilibrium_residual"]] if tendon == "implicit" else []

    def _numeric_forces(self, act, exc, length, speed, x, u):
        """Tendon forces, state derivatives and residuals through the MuscleSet's Functions."""
        M, mset, tendon = len(self.names), self.muscles, self.tendon
        xdot, residual = [mset.activation_rate(exc, act)], []
        if tendon == "rigid":
            outs = mset.rigid_force(act, length, speed)
        elif tendon == "implicit":
            ft, dft = x[M:2 * M], u[M:2 * M]
            outs = mset.implicit_outputs(act, length, speed, ft, dft)
            xdot.append(dft)
            residual.append(mset.implicit_residual(act, length, speed, ft, dft))
        else:
            ft = x[M:2 * M]
            outs = mset.explicit_outputs(act, length, speed, ft)
            xdot.append(mset.explicit_tendon_force_derivative(act, length, speed, ft))
        return dict(zip(OUTPUT_NAMES, outs)), xdot, residual

    def equations(self, s: System) -> Equations:
        names = [f"fibre-tendon equilibrium of '{m}'" for m in self.names]
        return Equations(xdot=list(self.values["xdot"]), residuals=[(names, r) for r in self.values["residual"]])

    def outputs(self, s: System) -> Outputs:
        mu = self.values
        out: Outputs = {
            "muscle_forces": lambda: mu["tendon_force"], "muscle_activations": lambda: mu["activation"],
            "muscle_excitations": lambda: mu["excitation"], "muscle_tendon_lengths": lambda: mu["length"],
            "muscle_tendon_speeds": lambda: mu["speed"],
            "muscle_norm_forces": lambda: mu["tendon_force"] / self.max_isometric_force}
        for i, m in enumerate(self.names):
            for k in mu["values"]:
                out[f"muscle/{m}/{k}"] = lambda i=i, k=k: mu["values"][k][i]
            out[f"muscle/{m}/metabolic_rate"] = lambda i=i: self._metabolics(s)["total"][i]
        out["muscle_metabolic_rates"] = lambda: self._metabolics(s)["total"]
        out["metabolic_rate"] = lambda: ca.sum1(self._metabolics(s)["total"]) + self._metabolics(s)["basal"]
        for part in ("activation", "maintenance", "shortening", "mechanical_work"):
            out[f"metabolic_rate/{part}"] = lambda part=part: ca.sum1(self._metabolics(s)[part])
        return out

    def _metabolics(self, s: System) -> dict:
        """Bhargava et al. (2004) rates per muscle (W; ocp/model/metabolics.py) and the basal rate
        of the whole body (W, at the model's nominal mass)."""
        if self._metabolic_rates is None:
            from ..model.metabolics import Bhargava2004

            model, v = Bhargava2004(), self.values["values"]
            rates = model.rates(self.values["excitation"], self.values["activation"], v["active_fiber_force"],
                                v["passive_fiber_force"], v["norm_fiber_length"], v["fiber_velocity"],
                                self.max_isometric_force, self.optimal_fiber_length)
            self._metabolic_rates = {**rates, "basal": model.basal_rate(s.skeleton.spec.total_mass)}
        return self._metabolic_rates
