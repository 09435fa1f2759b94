"""Hill-type muscles (De Groote 2016) on their paths as a component.

States ``/muscle/<m>/activation`` and, with an elastic tendon, ``/muscle/<m>/tendon_force``
(normalized); controls ``/control/<m>/excitation`` and, for the implicit tendon,
``/control/<m>/tendon_force_derivative`` (1/s). Generalized forces ``R(q)ᵀ F_T`` with the
moment arms ``R = −∂l/∂q`` of the path lengths ``l(q)`` (exact paths or the polynomial
surrogate). The implicit tendon adds the fibre–tendon equilibrium as a residual.
"""
from __future__ import annotations

import re

import casadi as ca

from ..errors import InputError
from ..model.muscles import OUTPUT_NAMES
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

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.muscles.names)

    def declare(self) -> Declaration:
        def block(kind, var):
            return tuple(Variable(f"/{kind}/{m}/{var}", MUSCLE_BOUNDS[var], MUSCLE_GUESS[var]) for m in self.names)

        states = block("muscle", "activation") + (block("muscle", "tendon_force") if self.tendon != "rigid" else ())
        controls = block("control", "excitation") + (
            block("control", "tendon_force_derivative") if self.tendon == "implicit" else ())
        return Declaration(states=states, controls=controls)

    def forces(self, s: System) -> None:
        """Tendon forces from the muscle states and controls; their generalized forces."""
        M, mset, tendon = len(self.names), self.muscles, self.tendon
        x, u = s.own(self, "states"), s.own(self, "controls")
        act, exc = x[:M], u[:M]
        length = self.paths.lengths(s.q)
        arms = self.paths.moment_arms(s.q)
        speed = -ca.mtimes(arms, s.v)  # dl/dt = (∂l/∂q) v = -R v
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
        values = dict(zip(OUTPUT_NAMES, outs))
        self.values = {"activation": act, "excitation": exc, "length": length, "speed": speed, "moment_arms": arms,
                       "tendon_force": values["tendon_force"], "values": values, "xdot": xdot, "residual": residual}
        s.tau = s.tau + ca.mtimes(arms.T, values["tendon_force"])

    def equations(self, s: System) -> Equations:
        names = [f"fibre-tendon equilibrium of '{m}'" for m in self.names]
        return Equations(xdot=list(self.values["xdot"]), residuals=[(names, r) for r in self.values["residual"]])

    def outputs(self, s: System) -> Outputs:
        mu = self.values
        out: Outputs = {
            "muscle_forces": lambda: mu["tendon_force"], "muscle_activations": lambda: mu["activation"],
            "muscle_excitations": lambda: mu["excitation"], "muscle_tendon_lengths": lambda: mu["length"],
            "muscle_tendon_speeds": lambda: mu["speed"],
            "muscle_norm_forces": lambda: mu["tendon_force"] / ca.DM(self.muscles.params.max_isometric_force)}
        for i, m in enumerate(self.names):
            for k in mu["values"]:
                out[f"muscle/{m}/{k}"] = lambda i=i, k=k: mu["values"][k][i]
        return out
