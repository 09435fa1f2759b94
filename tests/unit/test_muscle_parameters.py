"""Muscle properties as NLP parameters (``muscle/<m>/<property>`` targets): the symbolic model at
a parameter value equals the model rebuilt with that number, and its derivatives with respect
to the parameter are exact (against central differences of rebuilt models)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ocp.dynamics import MusculoskeletalDynamics
from ocp.errors import InputError
from ocp.model import load_model
from ocp.model.skeleton import Skeleton
from ocp.problem.spec import DynamicsOptions, MuscleOptions, ParameterSpec

ROOT = Path(__file__).resolve().parents[2]
MUSCLE = "soleus_r"


@pytest.fixture(scope="module")
def gait():
    return load_model(ROOT / "models/opensim/2D_gait.osim")


def dynamics(spec, tendon, parameters=()):
    return MusculoskeletalDynamics(Skeleton(spec), DynamicsOptions(muscles=MuscleOptions(tendon=tendon),
                                                                   parameters=tuple(parameters)))


def changed(spec, prop, value):
    return dataclasses.replace(spec, muscles=tuple(dataclasses.replace(m, **{prop: value}) if m.name == MUSCLE else m
                                                   for m in spec.muscles))


def evaluate(dyn, p, seed=3):
    """dynamics, residual and normalized muscle forces at one random grid point."""
    rng = np.random.default_rng(seed)
    sk = dyn.skeleton
    n, M = sk.n_q, len(dyn.muscles.names)
    x = np.concatenate([sk.default_q + rng.uniform(-0.2, 0.2, n), rng.uniform(-1, 1, n), rng.uniform(0.1, 0.9, M),
                        rng.uniform(0.2, 0.8, len(dyn.state_names) - 2 * n - M)])
    z = rng.uniform(-5, 5, len(dyn.algebraic_names))
    u = rng.uniform(0.1, 0.9, len(dyn.control_names))
    return np.concatenate([np.array(f(x, z, u, p)).ravel()
                           for f in (dyn.dynamics, dyn.residual, dyn.output("muscle_norm_forces"))])


@pytest.mark.parametrize("tendon", ["implicit", "rigid"])
@pytest.mark.parametrize("prop, factor", [("max_isometric_force", 1.3), ("tendon_slack_length", 1.02),
                                          ("optimal_fiber_length", 0.95), ("tendon_strain_at_one_norm_force", 1.2),
                                          ("activation_time_constant", 1.5)])
def test_symbolic_muscle_property_equals_the_rebuilt_model(gait, tendon, prop, factor):
    nominal = getattr(next(m for m in gait.muscles if m.name == MUSCLE), prop)
    par = ParameterSpec("k", f"muscle/{MUSCLE}/{prop}", value=nominal)
    symbolic = dynamics(gait, tendon, [par])
    np.testing.assert_allclose(evaluate(symbolic, [nominal * factor]),
                               evaluate(dynamics(changed(gait, prop, nominal * factor), tendon), []), rtol=1e-12,
                               atol=1e-9)
    np.testing.assert_allclose(evaluate(symbolic, [nominal]), evaluate(dynamics(gait, tendon), []), rtol=1e-12,
                               atol=1e-9)


def test_derivative_with_respect_to_a_muscle_property_is_exact(gait):
    import casadi as ca

    prop = "tendon_slack_length"
    nominal = getattr(next(m for m in gait.muscles if m.name == MUSCLE), prop)
    dyn = dynamics(gait, "implicit", [ParameterSpec("ls", f"muscle/{MUSCLE}/{prop}", value=nominal)])
    x, z, u, p = (ca.SX.sym(k, n) for k, n in (("x", len(dyn.state_names)), ("z", len(dyn.algebraic_names)),
                                               ("u", len(dyn.control_names)), ("p", 1)))
    jac = ca.Function("j", [x, z, u, p], [ca.jacobian(dyn.residual(x, z, u, p), p)])
    rng = np.random.default_rng(3)
    sk = dyn.skeleton
    n, M = sk.n_q, len(dyn.muscles.names)
    xv = np.concatenate([sk.default_q + rng.uniform(-0.2, 0.2, n), rng.uniform(-1, 1, n), rng.uniform(0.1, 0.9, M),
                         rng.uniform(0.2, 0.8, M)])
    zv, uv = rng.uniform(-5, 5, len(dyn.algebraic_names)), rng.uniform(0.1, 0.9, len(dyn.control_names))
    exact = np.array(jac(xv, zv, uv, nominal)).ravel()
    h = 1e-6 * nominal
    rebuilt = [np.array(dynamics(changed(gait, prop, nominal + d), "implicit").residual(xv, zv, uv, [])).ravel()
               for d in (h, -h)]
    np.testing.assert_allclose(exact, (rebuilt[0] - rebuilt[1]) / (2 * h), rtol=1e-5, atol=1e-4)
    assert np.abs(exact).max() > 1.0  # the tendon slack length matters to the soleus equilibrium


def test_unknown_muscle_property_target_is_an_input_error(gait):
    with pytest.raises(InputError, match=f"did you mean 'muscle/{MUSCLE}/max_isometric_force'"):
        dynamics(gait, "rigid", [ParameterSpec("k", f"muscle/{MUSCLE}/max_isometric_forse", value=1.0, where="p.yaml: x")])


def test_path_style_and_pattern_targets(gait):
    """``model.muscles.<m>.<property>`` is the same target as ``muscle/<m>/<property>``, and a
    pattern binds one parameter to every matching target: here every muscle's tendon strain."""
    prop, value = "tendon_strain_at_one_norm_force", 0.06
    alias = dynamics(gait, "implicit", [ParameterSpec("e", f"model.muscles.{MUSCLE}.{prop}", value=value)])
    slash = dynamics(gait, "implicit", [ParameterSpec("e", f"muscle/{MUSCLE}/{prop}", value=value)])
    np.testing.assert_array_equal(evaluate(alias, [value]), evaluate(slash, [value]))
    every = dynamics(gait, "implicit", [ParameterSpec("e", f"model.muscles.*.{prop}", value=value)])
    assert len(every.bindings) == len(gait.muscles)
    rebuilt = dataclasses.replace(gait, muscles=tuple(dataclasses.replace(m, **{prop: value}) for m in gait.muscles))
    np.testing.assert_allclose(evaluate(every, [value]), evaluate(dynamics(rebuilt, "implicit"), []), rtol=1e-12,
                               atol=1e-9)
