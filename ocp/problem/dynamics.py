"""Dynamics models: what the transcription may ask of a model (DESIGN.md's DynamicsModel).

A model exposes named variables and CasADi Functions of one grid point's
``(x, z, u, p)`` — states, algebraic variables, controls and parameters:

- ``dynamics(x, z, u, p) -> xdot`` (the state derivative),
- ``residual(x, z, u, p) -> r`` (algebraic equations ``r = 0``; empty when none),
- ``output(name)(x, z, u, p)`` for any named physical quantity.

:class:`MusculoskeletalDynamics` is a skeleton moved by ideal coordinate actuators
(``tau_i = optimal_force_i * control_i``) and, when the model has contact spheres, smooth
ground contact, and optionally by Hill-type muscles (De Groote 2016; states
``/muscle/<m>/activation`` and, with an elastic tendon, ``/muscle/<m>/tendon_force``
(normalized); controls ``/control/<m>/excitation`` and, for the implicit tendon,
``/control/<m>/tendon_force_derivative``; generalized forces ``R(q)ᵀ F_T`` with the moment
arms ``R = −∂l/∂q``). In *implicit* mode (default) the accelerations are algebraic variables
``/qddot/*`` and the residual is inverse dynamics minus applied forces; in *explicit* mode
the state derivative uses forward dynamics.
"""
from __future__ import annotations

import difflib
import functools
import re

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model.skeleton import Skeleton
from ..model.muscles import OUTPUT_NAMES
from ..problem.spec import ActuatorSpec, DynamicsOptions

INF = np.inf
#: joint reaction outputs (``joint_reaction/<joint>/<quantity>``) and the smoothing (body weights) of
#: ``magnitude_bw = sqrt(|F_bw|² + eps²)``
JOINT_REACTION_OUTPUTS = ("force", "moment", "force_bw", "magnitude_bw")
JOINT_REACTION_EPS = 1e-3
#: default bounds of muscle variables: activation and excitation (-), normalized tendon force
#: (-, OpenSim's [0, 5]), its derivative (1/s, Moco's [-50, 50])
MUSCLE_BOUNDS = {"activation": (0.01, 1.0), "excitation": (0.01, 1.0), "tendon_force": (0.0, 5.0),
                 "tendon_force_derivative": (-50.0, 50.0)}


class MusculoskeletalDynamics:
    """A skeleton driven by coordinate actuators and/or muscles, with contact, passive elements,
    parameters and loop closures; see the module docstring.

    Parameters
    ----------
    skeleton : Skeleton
    options : DynamicsOptions
        Mode (implicit/explicit), actuators (coordinate names or regexes, optimal force N m or N,
        control bounds), contact, passive elements, parameters, muscles, loops.
    where : str
        File/key prefix for error messages.
    fit_ranges : dict, optional
        Coordinate ranges over which polynomial muscle paths are fitted.
    """

    def __init__(self, skeleton: Skeleton, options: DynamicsOptions | None = None, where: str = "",
                 fit_ranges: dict[str, tuple[float, float]] | None = None):
        options = options or DynamicsOptions()
        mode, actuators, contact = options.mode, options.actuators, options.contact
        passive, parameters, muscles, loops = options.passive, options.parameters, options.muscles, options.loops
        self.skeleton = sk = skeleton
        self.mode = mode
        self.actuators: list[tuple[str, ActuatorSpec]] = []
        for act in actuators:
            matches = [c for c in sk.coordinate_names if re.fullmatch(act.coordinate, c)]
            if not matches:
                near = difflib.get_close_matches(act.coordinate, sk.coordinate_names, n=1)
                raise InputError(f"{where}dynamics.actuators.{act.coordinate}", "matches no coordinate" + (
                    f"; did you mean '{near[0]}'?" if near else f"; coordinates: {', '.join(sk.coordinate_names)}"))
            self.actuators += [(c, act) for c in matches if c not in {a for a, _ in self.actuators}]
        self.has_contact = contact and bool(sk.spec.contact_spheres)
        coords = sk.coordinate_names
        self.state_names = [f"/q/{c}" for c in coords] + [f"/qdot/{c}" for c in coords]
        self.control_names = [f"/control/{c}" for c, _ in self.actuators]
        self.algebraic_names = [f"/qddot/{c}" for c in coords] if mode == "implicit" else []
        self.loops = list(loops)
        for lp in self.loops:
            for key in ("point_a", "point_b"):
                frame = getattr(lp, key)
                if frame not in sk.frame_names:
                    near = difflib.get_close_matches(frame, sk.frame_names, n=1)
                    raise InputError(f"{lp.where}.{key}", f"unknown body or point '{frame}'" + (
                        f"; did you mean '{near[0]}'?" if near else ""))
            self.algebraic_names += [f"/loop/{lp.name}/force_{'xyz'[d]}" for d in lp.directions]
        self.muscles = self._muscles(muscles, where, fit_ranges or {})
        if self.muscles is not None:
            names, tendon = self.muscles.names, self.tendon
            self.state_names += [f"/muscle/{m}/activation" for m in names]
            self.control_names += [f"/control/{m}/excitation" for m in names]
            if tendon != "rigid":
                self.state_names += [f"/muscle/{m}/tendon_force" for m in names]
            if tendon == "implicit":
                self.control_names += [f"/control/{m}/tendon_force_derivative" for m in names]
        self.passive = []
        for ps in passive:
            if ps.coordinate not in sk.coordinate_names:
                near = difflib.get_close_matches(ps.coordinate, sk.coordinate_names, n=1)
                raise InputError(f"{where}dynamics.passive.{ps.coordinate}", "unknown coordinate" + (
                    f"; did you mean '{near[0]}'?" if near else ""))
            self.passive.append(ps)
        targets = self.parameter_targets()
        self.parameters = list(parameters)
        for par in self.parameters:
            if par.target not in targets:
                near = difflib.get_close_matches(par.target, targets, n=1)
                raise InputError(f"{par.where}.target", f"unknown parameter target '{par.target}'" + (
                    f"; did you mean '{near[0]}'?" if near else f"; targets: {', '.join(targets) or 'none'}"))
        self.parameter_names = [f"/parameter/{par.name}" for par in self.parameters]
        self._joint_reactions: dict[str, tuple] = {}  # joint -> (force, moment) expressions
        self.mass_parameters = [(i, par.target.split("/")[1]) for i, par in enumerate(self.parameters)
                                if par.target.startswith("body/")]
        if self.mass_parameters and mode != "implicit":
            first = self.parameters[self.mass_parameters[0][0]]
            raise InputError(f"{first.where}.target", "body mass parameters need implicit dynamics "
                                                      "(dynamics.mode: implicit)")

    def _muscles(self, options, where, fit_ranges):
        """The selected muscles' MuscleSet and MusclePaths, or None for a torque-driven model."""
        if options is None:
            self.tendon = "rigid"
            return None
        from ..model.muscles import MuscleSet
        from ..model.paths import MusclePaths, muscle_parameters

        specs = [m for m in self.skeleton.spec.muscles if re.fullmatch(options.include, m.name)]
        if not specs:
            raise InputError(f"{where}dynamics.muscles.include", f"pattern {options.include!r} matches no muscle of the "
                                                                  f"model (muscles: {len(self.skeleton.spec.muscles)})")
        self.tendon = options.tendon
        self.paths = MusclePaths(self.skeleton, specs)
        if options.paths == "polynomial":  # fitted over the coordinates' ranges (docs/paths.md)
            from ..model.paths import fit_polynomial_paths
            self.paths = fit_polynomial_paths(self.paths, fit_ranges, degree=options.polynomial_degree)
        return MuscleSet(muscle_parameters(specs))

    def default_guess(self, name: str) -> float | None:
        """A better guess than the bounds' midpoint for muscle variables: low activation and
        excitation (0.05), small normalized tendon force (0.1), no tendon force change."""
        kind, _, rest = name[1:].partition("/")
        if kind == "muscle":
            return {"activation": 0.05, "tendon_force": 0.1}[rest.rsplit("/", 1)[1]]
        if kind == "control" and rest.endswith(("/excitation", "/tendon_force_derivative")):
            return 0.05 if rest.endswith("/excitation") else 0.0
        return None

    def parameter_targets(self) -> list[str]:
        """Quantities that may be parameters: actuator optimal forces, passive coefficients and
        body masses (kg; the inertia scales with the mass, the centre of mass stays; implicit
        dynamics only)."""
        out = [f"actuator/{c}/optimal_force" for c, _ in self.actuators]
        sk = self.skeleton
        out += [f"body/{b.name}/mass" for b, jid in zip(sk.spec.bodies, sk._body_joint) if jid and b.mass > 0]
        for ps in self.passive:
            out += [f"passive/{ps.coordinate}/{k}" for k in ("stiffness", "damping", "rest")]
        return out

    # ------------------------------------------------------------------ bounds
    def default_bounds(self, name: str) -> tuple[float, float]:
        """Model defaults: coordinate ranges for /q, actuator bounds for controls, else unbounded."""
        kind, _, rest = name[1:].partition("/")
        if kind == "q":
            c = self.skeleton.coordinates[self.skeleton.coordinate_names.index(rest)]
            return c.range
        if kind == "control" and rest.endswith("/excitation"):
            return MUSCLE_BOUNDS["excitation"]
        if kind == "control" and rest.endswith("/tendon_force_derivative"):
            return MUSCLE_BOUNDS["tendon_force_derivative"]
        if kind == "control":
            return next(a.bounds for c, a in self.actuators if c == rest)
        if kind == "muscle":
            return MUSCLE_BOUNDS[rest.rsplit("/", 1)[1]]
        return -INF, INF

    # ------------------------------------------------------------------ functions
    @functools.cached_property
    def _symbols(self):
        n = self.skeleton.n_q
        x = ca.SX.sym("x", len(self.state_names))
        z = ca.SX.sym("z", len(self.algebraic_names))
        u = ca.SX.sym("u", len(self.control_names))
        p = ca.SX.sym("p", len(self.parameters))
        q, v = x[:n], x[n:2 * n]
        by_target = {par.target: p[i] for i, par in enumerate(self.parameters)}
        names = self.skeleton.coordinate_names
        tau = ca.SX.zeros(n)
        for k, (c, act) in enumerate(self.actuators):
            tau[names.index(c)] += by_target.get(f"actuator/{c}/optimal_force", act.optimal_force) * u[k]
        for ps in self.passive:
            i = names.index(ps.coordinate)
            k_, d_, r_ = (by_target.get(f"passive/{ps.coordinate}/{a}", getattr(ps, a))
                          for a in ("stiffness", "damping", "rest"))
            tau[i] += -k_ * (q[i] - r_) - d_ * v[i]
        W = self._contact(q, v)[2] if self.has_contact else ca.SX.zeros(6, len(self.skeleton.body_names))
        W, loop_gaps = self._loops(q, v, z, W)
        extra_xdot, extra_residual, muscle = [], [], {}
        if self.muscles is not None:
            muscle = self._muscle_symbols(x, u, q, v)
            tau = tau + ca.mtimes(muscle["moment_arms"].T, muscle["tendon_force"])
            extra_xdot, extra_residual = muscle["xdot"], muscle["residual"]
        if self.mode == "implicit":
            a = z[:n]
        else:
            a = self.skeleton.forward_dynamics(q, v, tau, W)
        return dict(x=x, z=z, u=u, p=p, q=q, v=v, a=a, tau=tau, W=W, extra_xdot=extra_xdot,
                    extra_residual=extra_residual, muscle=muscle, loop_gaps=loop_gaps)

    def _loops(self, q, v, z, W):
        """Loop-closure forces as body wrenches, and the (position, velocity, acceleration) gaps."""
        from ..model.skeleton import point_force_wrench

        sk, k, gaps = self.skeleton, self.skeleton.n_q, []
        frame_body = {**{b: b for b in sk.body_names}, **{p.name: p.body for p in sk.spec.points},
                      **{s.name: s.body for s in sk.spec.contact_spheres},
                      **{h.name: h.body for h in sk.spec.half_spaces}}
        for lp in self.loops:
            force = ca.SX.zeros(3)
            for d in lp.directions:
                force[d] = z[k]
                k += 1
            pa, pb = sk.frame_position(lp.point_a)(q), sk.frame_position(lp.point_b)(q)
            for frame, point, sign in ((lp.point_a, pa, 1.0), (lp.point_b, pb, -1.0)):
                body = frame_body[frame]
                if body in sk.body_names:
                    W[:, sk.body_names.index(body)] += sign * point_force_wrench(point, force)
            a = z[:sk.n_q]
            dv = sk.frame_velocity(lp.point_a)(q, v)[0] - sk.frame_velocity(lp.point_b)(q, v)[0]
            da = ca.mtimes(ca.jacobian(dv, q), v) + ca.mtimes(ca.jacobian(dv, v), a)
            gaps.append(tuple(ca.vertcat(*[g[d] for d in lp.directions]) for g in (pa - pb, dv, da)))
        return W, gaps

    @functools.cached_property
    def path_constraints(self) -> list[tuple[str, ca.Function, float, float]]:
        """Constraints the model needs at every grid point: loop closures at the acceleration
        level (m/s²). Index reduction to index 1: with the position and velocity closures held
        at the initial point (:attr:`initial_constraints`), the loop stays closed up to the
        discretization error (reported as ``loop/<name>/gap``). Position- or velocity-only
        closures let the implicit accelerations oscillate between grid points under
        Hermite–Simpson and the constraint force do spurious work."""
        s = self._symbols
        return [(f"loop {lp.name} acceleration closure", self._point_function(f"loop_{lp.name}_acc", acc), 0.0, 0.0)
                for lp, (_, _, acc) in zip(self.loops, s["loop_gaps"])]

    @functools.cached_property
    def initial_constraints(self) -> list[tuple[str, ca.Function, float, float]]:
        """Constraints at the initial point: loop closures at the position and velocity level."""
        s = self._symbols
        return [(f"loop {lp.name} closure", self._point_function(f"loop_{lp.name}_pv", ca.vertcat(pos, vel)), 0.0, 0.0)
                for lp, (pos, vel, _) in zip(self.loops, s["loop_gaps"])]

    def _muscle_symbols(self, x, u, q, v) -> dict:
        """Muscle states/controls → tendon forces, their state derivatives and residuals."""
        n, M, mset, tendon = self.skeleton.n_q, self.muscles.n_muscles, self.muscles, self.tendon
        act = x[2 * n:2 * n + M]
        exc = u[len(self.actuators):len(self.actuators) + M]
        length = self.paths.lengths(q)
        arms = self.paths.moment_arms(q)
        speed = -ca.mtimes(arms, v)  # dl/dt = (∂l/∂q) v = -R v
        xdot, residual = [mset.activation_rate(exc, act)], []
        if tendon == "rigid":
            outs = mset.rigid_force(act, length, speed)
        elif tendon == "implicit":
            ft, dft = x[2 * n + M:2 * n + 2 * M], u[len(self.actuators) + M:len(self.actuators) + 2 * M]
            outs = mset.implicit_outputs(act, length, speed, ft, dft)
            xdot.append(dft)
            residual.append(mset.implicit_residual(act, length, speed, ft, dft))
        else:
            ft = x[2 * n + M:2 * n + 2 * M]
            outs = mset.explicit_outputs(act, length, speed, ft)
            xdot.append(mset.explicit_tendon_force_derivative(act, length, speed, ft))
        values = dict(zip(OUTPUT_NAMES, outs))
        return {"activation": act, "excitation": exc, "length": length, "speed": speed, "moment_arms": arms,
                "tendon_force": values["tendon_force"], "values": values, "xdot": xdot, "residual": residual}

    @functools.cached_property
    def _contact(self) -> ca.Function:
        from ..model.contact import contact_forces_function
        return contact_forces_function(self.skeleton)

    def _point_function(self, name: str, expr) -> ca.Function:
        s = self._symbols
        return ca.Function(name, [s["x"], s["z"], s["u"], s["p"]], [expr], ["x", "z", "u", "p"], [name])

    @functools.cached_property
    def dynamics(self) -> ca.Function:
        """(x, z, u, p) → xdot = [qdot; qddot; activation rates; tendon force rates]."""
        s = self._symbols
        return self._point_function("dynamics", ca.vertcat(s["v"], s["a"], *s["extra_xdot"]))

    @functools.cached_property
    def residual(self) -> ca.Function:
        """(x, z, u, p) → inverse dynamics − applied forces (implicit mode; N m or N), else empty."""
        s = self._symbols
        parts = list(s["extra_residual"])
        if self.mode == "implicit":
            tau_id = self.skeleton.inverse_dynamics(s["q"], s["v"], s["a"], s["W"])
            for i, body in self.mass_parameters:  # exact: inverse dynamics is linear in the masses
                m0 = self.skeleton.spec.bodies[self.skeleton.body_names.index(body)].mass
                tau_id = tau_id + (s["p"][i] / m0 - 1.0) * self.skeleton.mass_sensitivity(body)(s["q"], s["v"], s["a"])
            parts.insert(0, tau_id - s["tau"])
        return self._point_function("residual", ca.vertcat(*parts) if parts else ca.SX(0, 1))

    @functools.lru_cache(maxsize=None)
    def output(self, name: str) -> ca.Function:
        """A named output of one grid point, ``name`` or ``name[i]`` for one component.

        Names: ``com_position`` / ``com_velocity`` (3, m, m/s), ``com_apex_height`` (m, height
        of the ballistic apex: up-component of the CoM plus (up-speed)²/2g), ``<frame>/position`` and
        ``<frame>/velocity`` (3; frames are bodies, points, contact spheres),
        ``generalized_force`` (n_q, applied actuator and passive forces, N m or N),
        ``acceleration`` (n_q), ``contact/<sphere>/force`` (3, N, on the sphere, ground),
        ``contact_force`` (3, N, sum over spheres); ``joint_reaction/<joint>/force`` (3, N, on the
        child side, ground axes), ``.../moment`` (3, N m, about the joint centre), ``.../force_bw``
        (3, body weights) and ``.../magnitude_bw`` (smooth norm, body weights; docs/joint_loads.md);
        also any variable name (``/q/hip``).
        """
        base, index = name, None
        m = re.fullmatch(r"(.+)\[(\d+)\]", name)
        if m:
            base, index = m.group(1), int(m.group(2))
        expr = self._output_expr(base)
        if index is not None:
            if index >= expr.shape[0]:
                raise KeyError(f"output '{base}' has {expr.shape[0]} components; index {index} is out of range")
            expr = expr[index]
        return self._point_function(re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_") or "output", expr)

    def output_names(self) -> list[str]:
        frames = self.skeleton.frame_names
        names = ["com_position", "com_velocity", "com_apex_height", "generalized_force", "acceleration"]
        if self.muscles is not None:
            names += ["muscle_forces", "muscle_norm_forces", "muscle_activations", "muscle_excitations",
                      "muscle_tendon_lengths", "muscle_tendon_speeds"]
            names += [f"muscle/{m}/{k}" for m in self.muscles.names for k in OUTPUT_NAMES]
        names += [f"{f}/position" for f in frames] + [f"{f}/velocity" for f in frames]
        if self.has_contact:
            names += ["contact_force"] + [f"contact/{s.name}/force" for s in self.skeleton.spec.contact_spheres]
        names += [f"joint_reaction/{j.name}/{k}" for j in self.skeleton.spec.joints for k in JOINT_REACTION_OUTPUTS]
        return names + self.state_names + self.control_names + self.algebraic_names + self.parameter_names

    @functools.cached_property
    def _reaction_paths(self):
        """(exact MusclePaths or None, tendon-force symbols) for the joint reactions: the exact
        geometry also when the lengths are polynomial."""
        from ..model.paths import MusclePaths

        if self.muscles is None:
            return None, ca.SX(0, 1)
        sk = self.skeleton
        paths = self.paths if isinstance(self.paths, MusclePaths) else MusclePaths(
            sk, [m for m in sk.spec.muscles if m.name in self.muscles.names])
        return paths, self._symbols["muscle"]["tendon_force"]

    def _joint_reaction(self, joint: str) -> tuple:
        """(force (3, N), moment about the joint centre (3, N m)) that the parent exerts on the
        subtree below `joint` at one grid point, ground axes
        (:func:`ocp.model.joint_loads.joint_reaction_function`: muscles as forces along their
        exact paths, contact and loop forces as external wrenches; nominal body masses)."""
        from ..model.joint_loads import joint_reaction_function

        if self.mass_parameters:
            raise KeyError("joint reactions are not available with body mass parameters")
        if joint not in self._joint_reactions:
            s = self._symbols
            paths, tension = self._reaction_paths
            f = joint_reaction_function(self.skeleton, paths, [joint], name=f"joint_reaction_{joint}")
            self._joint_reactions[joint] = tuple(f(s["q"], s["v"], s["a"], tension, s["W"]))
        return self._joint_reactions[joint]

    def _output_expr(self, base: str):
        s, sk = self._symbols, self.skeleton
        for names, vec in ((self.state_names, s["x"]), (self.control_names, s["u"]), (self.algebraic_names, s["z"]),
                           (self.parameter_names, s["p"])):
            if base in names:
                return vec[names.index(base)]
        if base in ("com_position", "com_velocity"):
            c, vc = sk.center_of_mass(s["q"], s["v"])
            if self.mass_parameters:  # re-weight the bodies whose masses are parameters
                total, mc, mv = sk.spec.total_mass, c * sk.spec.total_mass, vc * sk.spec.total_mass
                for i, body in self.mass_parameters:
                    b = sk.spec.bodies[sk.body_names.index(body)]
                    cb = sk.body_point_position(body)(s["q"], ca.DM(b.com))
                    vb = ca.mtimes(ca.jacobian(cb, s["q"]), s["v"])
                    dm = s["p"][i] - b.mass
                    total, mc, mv = total + dm, mc + dm * cb, mv + dm * vb
                c, vc = mc / total, mv / total
            return c if base == "com_position" else vc
        if base == "com_apex_height":  # ballistic apex: height + (upward speed)²/(2g); assumes upward speed ≥ 0
            g = np.asarray(sk.spec.gravity, dtype=float)
            up = -g / np.linalg.norm(g)
            c, vc = sk.center_of_mass(s["q"], s["v"])
            return ca.dot(ca.DM(up), c) + ca.dot(ca.DM(up), vc) ** 2 / (2 * np.linalg.norm(g))
        if base == "generalized_force":
            return s["tau"]
        m_gap = re.fullmatch(r"loop/(.+)/gap", base)
        if m_gap and m_gap.group(1) in [lp.name for lp in self.loops]:
            return s["loop_gaps"][[lp.name for lp in self.loops].index(m_gap.group(1))][0]
        if self.muscles is not None:
            mu = s["muscle"]
            vectors = {"muscle_forces": mu["tendon_force"], "muscle_activations": mu["activation"],
                       "muscle_excitations": mu["excitation"], "muscle_tendon_lengths": mu["length"],
                       "muscle_tendon_speeds": mu["speed"],
                       "muscle_norm_forces": mu["tendon_force"] / ca.DM(self.muscles.params.max_isometric_force)}
            if base in vectors:
                return vectors[base]
            m = re.fullmatch(r"muscle/(.+)/(\w+)", base)
            if m and m.group(1) in self.muscles.names and m.group(2) in mu["values"]:
                return mu["values"][m.group(2)][self.muscles.names.index(m.group(1))]
        if base == "acceleration":
            return s["a"]
        m_jr = re.fullmatch(r"joint_reaction/(.+)/(\w+)", base)
        if m_jr and m_jr.group(2) in JOINT_REACTION_OUTPUTS and m_jr.group(1) in [j.name for j in sk.spec.joints]:
            force, moment = self._joint_reaction(m_jr.group(1))
            force_bw = force / (sk.spec.total_mass * float(np.linalg.norm(sk.spec.gravity)))
            return {"force": force, "moment": moment, "force_bw": force_bw,
                    "magnitude_bw": ca.sqrt(ca.sumsqr(force_bw) + JOINT_REACTION_EPS**2)}[m_jr.group(2)]
        if base.endswith("/position") and base[:-9] in sk.frame_names:
            return sk.frame_position(base[:-9])(s["q"])
        if base.endswith("/velocity") and base[:-9] in sk.frame_names:
            return sk.frame_velocity(base[:-9])(s["q"], s["v"])[0]
        if self.has_contact:
            spheres = [sp.name for sp in sk.spec.contact_spheres]
            forces = self._contact(s["q"], s["v"])[0]
            if base == "contact_force":
                return ca.sum2(forces)
            m = re.fullmatch(r"contact/(.+)/force", base)
            if m and m.group(1) in spheres:
                return forces[:, spheres.index(m.group(1))]
        near = difflib.get_close_matches(base, self.output_names(), n=1)
        raise KeyError(f"unknown output '{base}'" + (f"; did you mean '{near[0]}'?" if near else ""))
