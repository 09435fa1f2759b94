"""Normalized De Groote 2016 muscle curves against OpenSim 4.6's DeGrooteFregly2016Muscle.

OpenSim runs in a subprocess: the opensim wheel bundles its own libcasadi with the same
soname as the casadi wheel, so the two cannot be imported in one process.
"""

from __future__ import annotations

import math
import textwrap

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ocp.model import muscle_curves as mc
from opensim_oracle import needs_opensim, opensim_json

# (active_force_width_scale, passive_fiber_strain_at_one_norm_force, tendon_strain_at_one_norm_force)
CONFIGS = [(1.0, 0.6, 0.049), (1.7, 0.45, 0.1), (1.2, 0.9, 0.02)]
NORM_FIBER_LENGTHS = np.linspace(0.15, 1.9, 71)
NORM_FIBER_VELOCITIES = np.linspace(-1.2, 1.2, 61)
FV_MULTIPLIERS = np.linspace(-0.05, 1.79, 59)
NORM_TENDON_LENGTHS = np.linspace(0.97, 1.12, 61)
NORM_TENDON_FORCES = np.linspace(-0.15, 4.0, 59)
NORM_TENDON_FORCE_DERIVATIVES = np.linspace(-8.0, 8.0, len(NORM_TENDON_LENGTHS))

OPENSIM_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import opensim as osim
    osim.Logger.setLevelString("off")
    spec = json.load(sys.stdin)
    out = []
    for width, e0, eT in spec["configs"]:
        m = osim.DeGrooteFregly2016Muscle()
        m.set_active_force_width_scale(width)
        m.set_passive_fiber_strain_at_one_norm_force(e0)
        m.set_tendon_strain_at_one_norm_force(eT)
        r = {}
        r["active"] = [m.calcActiveForceLengthMultiplier(x) for x in spec["lM"]]
        r["active_derivative"] = [m.calcActiveForceLengthMultiplierDerivative(x) for x in spec["lM"]]
        r["passive"] = [m.calcPassiveForceMultiplier(x) for x in spec["lM"]]
        r["passive_derivative"] = [m.calcPassiveForceMultiplierDerivative(x) for x in spec["lM"]]
        r["fv"] = [m.calcForceVelocityMultiplier(x) for x in spec["vM"]]
        r["fv_inverse"] = [m.calcForceVelocityInverseCurve(x) for x in spec["fv"]]
        r["tendon"] = [m.calcTendonForceMultiplier(x) for x in spec["lT"]]
        r["tendon_derivative"] = [m.calcTendonForceMultiplierDerivative(x) for x in spec["lT"]]
        r["tendon_inverse"] = [m.calcTendonForceLengthInverseCurve(x) for x in spec["FT"]]
        r["tendon_velocity"] = [
            m.calcTendonForceLengthInverseCurveDerivative(d, x) for d, x in zip(spec["dFT"], spec["lT"])
        ]
        m.set_ignore_passive_fiber_force(True)
        r["passive_ignored"] = [m.calcPassiveForceMultiplier(x) for x in spec["lM"]]
        r["bounds"] = [m.getMinNormalizedFiberLength(), m.getMaxNormalizedFiberLength(),
                       m.getMinNormalizedTendonForce(), m.getMaxNormalizedTendonForce()]
        out.append(r)
    print(json.dumps(out))
    """
)


@pytest.fixture(scope="module")
def opensim_curves():
    spec = {
        "configs": CONFIGS,
        "lM": NORM_FIBER_LENGTHS.tolist(),
        "vM": NORM_FIBER_VELOCITIES.tolist(),
        "fv": FV_MULTIPLIERS.tolist(),
        "lT": NORM_TENDON_LENGTHS.tolist(),
        "FT": NORM_TENDON_FORCES.tolist(),
        "dFT": NORM_TENDON_FORCE_DERIVATIVES.tolist(),
    }
    return opensim_json(OPENSIM_SCRIPT, spec, timeout=120, skip_import_errors=False)


def _assert_close(ours, ref, what, rtol=1e-12):
    ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
    err = np.abs(ours - ref) / np.maximum(1.0, np.abs(ref))
    assert err.max() <= rtol, f"{what}: max relative error {err.max():.3g} at {np.argmax(err)}"


@needs_opensim
@pytest.mark.parametrize("k", range(len(CONFIGS)))
def test_curves_match_opensim(opensim_curves, k):
    width, e0, eT = CONFIGS[k]
    r = opensim_curves[k]
    lM, vM, lT = NORM_FIBER_LENGTHS, NORM_FIBER_VELOCITIES, NORM_TENDON_LENGTHS
    _assert_close(mc.active_force_length(lM, width), r["active"], "active force-length")
    _assert_close(mc.active_force_length_derivative(lM, width), r["active_derivative"], "active derivative")
    _assert_close(mc.passive_force_length(lM, e0), r["passive"], "passive force-length")
    _assert_close(mc.passive_force_length_derivative(lM, e0), r["passive_derivative"], "passive derivative")
    _assert_close(mc.force_velocity(vM), r["fv"], "force-velocity")
    _assert_close(mc.force_velocity_inverse(FV_MULTIPLIERS), r["fv_inverse"], "force-velocity inverse")
    _assert_close(mc.tendon_force_length(lT, eT), r["tendon"], "tendon force-length")
    _assert_close(mc.tendon_force_length_derivative(lT, eT), r["tendon_derivative"], "tendon derivative")
    _assert_close(
        mc.tendon_force_length_inverse(NORM_TENDON_FORCES, eT), r["tendon_inverse"], "tendon inverse"
    )
    # OpenSim's calcTendonForceLengthInverseCurveDerivative(dF/dt, l) = (dF/dt) / f_T'(l).
    _assert_close(
        NORM_TENDON_FORCE_DERIVATIVES / mc.tendon_force_length_derivative(lT, eT),
        r["tendon_velocity"],
        "tendon velocity",
    )
    assert np.all(np.asarray(r["passive_ignored"]) == 0.0)
    assert r["bounds"] == [
        mc.MIN_NORM_FIBER_LENGTH,
        mc.MAX_NORM_FIBER_LENGTH,
        mc.MIN_NORM_TENDON_FORCE,
        mc.MAX_NORM_TENDON_FORCE,
    ]


def test_key_points():
    assert mc.active_force_length(1.0) == pytest.approx(1.0, abs=1e-15)
    assert mc.active_force_length(1.0, 2.5) == pytest.approx(1.0, abs=1e-15)
    assert mc.force_velocity(-1.0) == pytest.approx(0.0, abs=1e-15)
    assert mc.force_velocity(0.0) == pytest.approx(1.0, abs=1e-15)
    assert mc.force_velocity(1.0) == pytest.approx(1.794, abs=1e-3)
    for e0 in (0.6, 0.3):
        assert mc.passive_force_length(mc.MIN_NORM_FIBER_LENGTH, e0) == pytest.approx(0.0, abs=1e-15)
        assert mc.passive_force_length(1.0 + e0, e0) == pytest.approx(1.0, abs=1e-14)
    for eT in (0.049, 0.1):
        assert mc.tendon_force_length(1.0, eT) == pytest.approx(0.0, abs=1e-15)
        assert mc.tendon_force_length(1.0 + eT, eT) == pytest.approx(1.0, abs=1e-14)
    assert mc.tendon_stiffness_parameter(0.049) == pytest.approx(math.log(6.0) / 0.049, rel=1e-15)
    # The active curve is the same, wider: f(1 + s (l - 1); s) = f(l; 1).
    lM = np.linspace(0.4, 1.6, 13)
    np.testing.assert_allclose(
        mc.active_force_length(1 + 1.5 * (lM - 1), 1.5), mc.active_force_length(lM), rtol=1e-14
    )


def test_polymorphism():
    assert isinstance(mc.active_force_length(0.9), float)
    assert isinstance(mc.force_velocity_inverse(0.5), float)
    assert isinstance(mc.tendon_force_length(1.02, 0.049), float)
    arr = mc.passive_force_length(np.array([0.9, 1.1]), np.array([0.6, 0.5]))
    assert isinstance(arr, np.ndarray) and arr.shape == (2,)
    assert isinstance(mc.force_velocity([0.1, 0.2]), np.ndarray)
    x = ca.SX.sym("x", 2)
    assert isinstance(mc.active_force_length(x), ca.SX)
    assert isinstance(mc.tendon_force_length(1.01, ca.SX.sym("eT")), ca.SX)  # symbolic parameter
    assert isinstance(mc.force_velocity(ca.MX.sym("v")), ca.MX)
    assert isinstance(mc.passive_force_length(ca.DM(1.2)), ca.DM)
    funcs = [
        (mc.active_force_length, 1.3),
        (mc.active_force_length_derivative, 1.3),
        (mc.passive_force_length, 1.3),
        (mc.passive_force_length_derivative, 1.3),
        (mc.passive_force_length_inverse, 0.3),
        (mc.force_velocity, 0.3),
        (mc.force_velocity_derivative, 0.3),
        (mc.force_velocity_inverse, 0.3),
        (mc.tendon_force_length, 1.03),
        (mc.tendon_force_length_derivative, 1.03),
        (mc.tendon_force_length_inverse, 0.3),
    ]
    for f, value in funcs:
        s = ca.SX.sym("s")
        symbolic = float(ca.Function("f", [s], [f(s)])(value))
        assert symbolic == pytest.approx(f(value), rel=1e-14, abs=1e-15), f.__name__


def test_derivatives_match_casadi_ad():
    s = ca.SX.sym("s")
    pairs = [
        (
            lambda x: mc.active_force_length(x, 1.3),
            lambda x: mc.active_force_length_derivative(x, 1.3),
            NORM_FIBER_LENGTHS,
        ),
        (
            lambda x: mc.passive_force_length(x, 0.5),
            lambda x: mc.passive_force_length_derivative(x, 0.5),
            NORM_FIBER_LENGTHS,
        ),
        (mc.force_velocity, mc.force_velocity_derivative, NORM_FIBER_VELOCITIES),
        (
            lambda x: mc.tendon_force_length(x, 0.06),
            lambda x: mc.tendon_force_length_derivative(x, 0.06),
            NORM_TENDON_LENGTHS,
        ),
    ]
    for f, df, grid in pairs:
        ad = ca.Function("d", [s], [ca.jacobian(f(s), s)])
        np.testing.assert_allclose([float(ad(x)) for x in grid], df(grid), rtol=1e-12, atol=1e-13)


@settings(max_examples=200, deadline=None)
@given(st.floats(-2.0, 2.0))
def test_force_velocity_inverse_round_trip(v):
    assert mc.force_velocity_inverse(mc.force_velocity(v)) == pytest.approx(v, rel=1e-12, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.2, 1.8))
def test_force_velocity_round_trip(f):
    assert mc.force_velocity(mc.force_velocity_inverse(f)) == pytest.approx(f, rel=1e-12, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 5.0), st.floats(0.005, 0.2))
def test_tendon_inverse_round_trip(force, strain):
    length = mc.tendon_force_length_inverse(force, strain)
    assert mc.tendon_force_length(length, strain) == pytest.approx(force, rel=1e-12, abs=1e-12)
    assert mc.tendon_force_length_inverse(mc.tendon_force_length(length, strain), strain) == pytest.approx(
        length, rel=1e-13
    )


@settings(max_examples=200, deadline=None)
@given(st.floats(0.3, 1.8), st.floats(0.2, 1.0))
def test_passive_inverse_round_trip(length, strain):
    force = mc.passive_force_length(length, strain)
    assert mc.passive_force_length_inverse(force, strain) == pytest.approx(length, rel=1e-10)


def test_curves_are_monotonic_where_invertible():
    v = np.linspace(-1.5, 1.5, 301)
    assert np.all(np.diff(mc.force_velocity(v)) > 0)
    assert np.all(np.diff(mc.tendon_force_length(NORM_TENDON_LENGTHS)) > 0)
    assert np.all(np.diff(mc.passive_force_length(NORM_FIBER_LENGTHS)) > 0)
