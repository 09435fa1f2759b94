"""MuscleSet (De Groote 2016 muscles) against OpenSim 4.6's DeGrooteFregly2016Muscle.

The OpenSim model is a body on a slider joint with straight two-point muscle paths from
the ground origin to the body origin, so that the musculotendon length is the coordinate
value and the lengthening speed the coordinate speed. Each test muscle appears three
times: rigid tendon, implicit and explicit elastic tendon.

OpenSim runs in a subprocess: the opensim wheel bundles its own libcasadi with the same
soname as the casadi wheel, so the two cannot be imported in one process.
"""

from __future__ import annotations

import textwrap

import casadi as ca
import numpy as np
import pytest
from ocp.errors import InputError
from ocp.model import muscle_curves as mc
from ocp.model.muscles import OUTPUT_NAMES, MuscleParameters, MuscleSet, TendonMode
from opensim_oracle import needs_opensim, opensim_json

# Test muscles: pennate with defaults; non-default everything (with fibre damping); parallel-
# fibred without passive force.
MUSCLES = {
    "pennate": {
        "max_isometric_force": 1200.0,
        "optimal_fiber_length": 0.09,
        "tendon_slack_length": 0.21,
        "pennation_angle_at_optimal": 0.35,
    },
    "custom": {
        "max_isometric_force": 800.0,
        "optimal_fiber_length": 0.12,
        "tendon_slack_length": 0.15,
        "pennation_angle_at_optimal": 0.1,
        "max_contraction_velocity": 8.0,
        "tendon_strain_at_one_norm_force": 0.07,
        "passive_fiber_strain_at_one_norm_force": 0.45,
        "active_force_width_scale": 1.4,
        "fiber_damping": 0.05,
    },
    "parallel": {
        "max_isometric_force": 2000.0,
        "optimal_fiber_length": 0.06,
        "tendon_slack_length": 0.3,
        "pennation_angle_at_optimal": 0.0,
        "ignore_passive_fiber_force": True,
    },
}
MUSCLE_NAMES = list(MUSCLES)
PARAMS = MuscleParameters.from_records([{"name": n, **p} for n, p in MUSCLES.items()])
SET = MuscleSet(PARAMS)
N = len(MUSCLE_NAMES)
N_CASES = 24  # per muscle and mode

# OpenSim getter for each sinew output (the Muscle/DeGrooteFregly2016Muscle Python API).
GETTERS = {
    "tendon_force": "getTendonForce",
    "norm_tendon_force": "getNormalizedTendonForce",
    "norm_tendon_force_derivative": "getNormalizedTendonForceDerivative",
    "tendon_length": "getTendonLength",
    "tendon_velocity": "getTendonVelocity",
    "fiber_length": "getFiberLength",
    "norm_fiber_length": "getNormalizedFiberLength",
    "fiber_length_along_tendon": "getFiberLengthAlongTendon",
    "fiber_velocity": "getFiberVelocity",
    "norm_fiber_velocity": "getNormalizedFiberVelocity",
    "fiber_velocity_along_tendon": "getFiberVelocityAlongTendon",
    "pennation_angle": "getPennationAngle",
    "cos_pennation_angle": "getCosPennationAngle",
    "pennation_angular_velocity": "getPennationAngularVelocity",
    "active_force_length_multiplier": "getActiveForceLengthMultiplier",
    "passive_force_multiplier": "getPassiveForceMultiplier",
    "force_velocity_multiplier": "getForceVelocityMultiplier",
    "active_fiber_force": "getActiveFiberForce",
    "passive_fiber_force": "getPassiveFiberForce",
    "passive_fiber_elastic_force": "getPassiveFiberElasticForce",
    "passive_fiber_damping_force": "getPassiveFiberDampingForce",
    "fiber_force": "getFiberForce",
    "fiber_force_along_tendon": "getFiberForceAlongTendon",
    "equilibrium_residual": "getEquilibriumResidual",
}
FORCES = {k for k in OUTPUT_NAMES if k.endswith("_force") and not k.startswith("norm_")}

# Reads {"muscles": [...], "cases": [...]} on stdin and prints one JSON line: for every case
# the OpenSim getters (GETTERS) after setting the coordinate, speed, activation, excitation
# and, for elastic tendons, normalized tendon force (and its derivative, implicit mode), or
# after computeInitialFiberEquilibrium. Log output is switched off (it goes to stdout).
OPENSIM_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import opensim as osim
    osim.Logger.setLevelString("off")
    spec = json.load(sys.stdin)
    model = osim.Model()
    model.setGravity(osim.Vec3(0))
    body = osim.Body("slider_body", 1.0, osim.Vec3(0), osim.Inertia(1))
    model.addBody(body)
    joint = osim.SliderJoint("slider", model.getGround(), body)
    model.addJoint(joint)
    muscles = {}
    for m_spec in spec["muscles"]:
        m = osim.DeGrooteFregly2016Muscle()
        m.setName(m_spec["name"])
        for key, value in m_spec["properties"].items():
            getattr(m, "set_" + key)(value)
        m.addNewPathPoint("origin", model.getGround(), osim.Vec3(0))
        m.addNewPathPoint("insertion", body, osim.Vec3(0))
        model.addForce(m)
        muscles[m_spec["name"]] = (m, m_spec["mode"])
    state = model.initSystem()
    coord = joint.getCoordinate()
    order = [m.getName() for m in model.getMuscles()]
    out = []
    for case in spec["cases"]:
        m, mode = muscles[case["muscle"]]
        coord.setValue(state, case["length"])
        coord.setSpeedValue(state, case["speed"])
        m.setActivation(state, case["activation"])
        if mode != "rigid":
            m.setNormalizedTendonForce(state, case.get("ntf", 0.5))
        if mode == "implicit":
            m.setDiscreteVariableValue(state, m.getImplicitDynamicsDerivativeName(), case.get("dntf", 0.0))
        if case.get("equilibrate"):
            m.computeInitialFiberEquilibrium(state)
        model.realizeVelocity(state)
        controls = model.updControls(state)
        controls.set(order.index(m.getName()), case.get("excitation", 0.0))
        model.setControls(state, controls)
        model.realizeAcceleration(state)
        r = {"length": m.getLength(state), "speed": m.getLengtheningSpeed(state)}
        for name, getter in spec["getters"].items():
            if name == "equilibrium_residual" and mode == "rigid":
                continue
            r[name] = getattr(m, getter)(state)
        r["activation_rate"] = m.getStateVariableDerivativeValue(state, "activation")
        if "residual_at" in case:
            r["residual_at"] = m.calcEquilibriumResidual(
                case["length"], case["speed"], case["activation"], case["residual_at"], 0.0)
        out.append(r)
    print(json.dumps(out))
    """
)


def run_opensim(muscles: list[dict], cases: list[dict]) -> list[dict]:
    spec = {"muscles": muscles, "cases": cases, "getters": GETTERS}
    return opensim_json(OPENSIM_SCRIPT, spec, timeout=120, skip_import_errors=False)


def opensim_muscle(name: str, mode: str, params: MuscleParameters = PARAMS) -> dict:
    i = params.index(name)
    props = {
        k: float(getattr(params, k)[i])
        for k in (
            "max_isometric_force",
            "optimal_fiber_length",
            "tendon_slack_length",
            "pennation_angle_at_optimal",
            "max_contraction_velocity",
            "tendon_strain_at_one_norm_force",
            "passive_fiber_strain_at_one_norm_force",
            "active_force_width_scale",
            "fiber_damping",
            "activation_time_constant",
            "deactivation_time_constant",
            "activation_dynamics_smoothing",
        )
    }
    props["ignore_passive_fiber_force"] = bool(params.ignore_passive_fiber_force[i])
    props["ignore_tendon_compliance"] = mode == "rigid"
    if mode != "rigid":
        props["tendon_compliance_dynamics_mode"] = mode
    return {"name": f"{name}_{mode}", "mode": mode, "properties": props}


def make_cases(mode: str, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Per muscle (rows) and case (columns): sinew inputs within the muscles' working range.

    Cases are drawn in fibre terms (normalized length 0.5-1.6, |normalized velocity| < 0.9)
    and mapped to musculotendon length and speed. In explicit mode the tendon force is that
    of a fibre velocity in [-0.9, 0.9] (a random one makes f_V^-1 = sinh(...) explode).
    """
    p = PARAMS
    shape = (N, N_CASES)
    col = lambda x: np.asarray(x)[:, None]
    norm_l_M = rng.uniform(0.5, 1.6, shape)
    a = rng.uniform(0.02 if mode != "explicit" else 0.1, 1.0, shape)
    ntf = rng.uniform(0.02, 1.5, shape) if mode != "rigid" else np.zeros(shape)
    if mode == "explicit":  # F~T in equilibrium with a fibre velocity in [-0.9, 0.9]
        l_M = norm_l_M * col(p.optimal_fiber_length)
        cos_alpha = np.sqrt(l_M**2 - col(p.fiber_width) ** 2) / l_M
        f_PE = mc.passive_force_length(norm_l_M, col(p.passive_fiber_strain_at_one_norm_force)) * col(
            ~p.ignore_passive_fiber_force
        )
        f_L = mc.active_force_length(norm_l_M, col(p.active_force_width_scale))
        ntf = cos_alpha * (a * f_L * mc.force_velocity(rng.uniform(-0.9, 0.9, shape)) + f_PE)
    l_T = col(p.tendon_slack_length) * (
        mc.tendon_force_length_inverse(ntf, col(p.tendon_strain_at_one_norm_force))
        if mode != "rigid"
        else 1.0
    )
    l_M = norm_l_M * col(p.optimal_fiber_length)
    l_MT = l_T + np.sqrt(l_M**2 - col(p.fiber_width) ** 2)
    v_MT = rng.uniform(-0.9, 0.9, shape) * col(p.max_contraction_velocity * p.optimal_fiber_length)
    dntf = rng.uniform(-5.0, 5.0, shape) if mode == "implicit" else np.zeros(shape)
    e = rng.uniform(0.0, 1.0, shape)
    return {"activation": a, "excitation": e, "length": l_MT, "speed": v_MT, "ntf": ntf, "dntf": dntf}


def sinew_outputs(mode: str, c: dict[str, np.ndarray], j: int) -> dict[str, np.ndarray]:
    args = [c["activation"][:, j], c["length"][:, j], c["speed"][:, j]]
    if mode != "rigid":
        args.append(c["ntf"][:, j])
    if mode == "implicit":
        args.append(c["dntf"][:, j])
    res = SET.outputs(mode)(*args)
    return {k: np.asarray(v).ravel() for k, v in zip(OUTPUT_NAMES, res)}


def _cases_for_opensim(mode: str, c: dict[str, np.ndarray], **extra) -> list[dict]:
    out = []
    for i, name in enumerate(MUSCLE_NAMES):
        for j in range(N_CASES):
            case = {"muscle": f"{name}_{mode}", **{k: float(v[i, j]) for k, v in c.items()}}
            case.update({k: float(v[i, j]) for k, v in extra.items()})
            out.append(case)
    return out


@pytest.fixture(scope="module")
def comparison():
    """sinew and OpenSim values for every mode, muscle and case (one OpenSim run)."""
    rng = np.random.default_rng(20160922)
    cases = {mode: make_cases(mode, rng) for mode in ("rigid", "implicit", "explicit")}
    # Equilibrium cases: implicit muscles, dF~T/dt = 0, OpenSim's computeInitialFiberEquilibrium.
    eq = make_cases("implicit", rng)
    eq["dntf"][:] = 0.0
    eq["speed"] *= 0.5  # fast shortening with fibre damping can leave no root with F~T >= 0
    eq_ntf = np.column_stack(
        [
            SET.equilibrium_norm_tendon_force(eq["activation"][:, j], eq["length"][:, j], eq["speed"][:, j])
            for j in range(N_CASES)
        ]
    )
    cases["equilibrium"] = eq
    muscles = [opensim_muscle(n, mode) for mode in ("rigid", "implicit", "explicit") for n in MUSCLE_NAMES]
    os_cases = []
    for mode in ("rigid", "implicit", "explicit"):
        os_cases += _cases_for_opensim(mode, cases[mode])
    os_cases += [dict(c, equilibrate=True) for c in _cases_for_opensim("implicit", eq, residual_at=eq_ntf)]
    results = run_opensim(muscles, os_cases)
    grouped, k = {}, 0
    for mode in ("rigid", "implicit", "explicit", "equilibrium"):
        grouped[mode] = np.array(results[k : k + N * N_CASES], dtype=object).reshape(N, N_CASES)
        k += N * N_CASES
    return {"cases": cases, "eq_ntf": eq_ntf, "opensim": grouped}


def _relative_errors(mode: str, comparison, outputs_of=sinew_outputs) -> dict[str, float]:
    """Largest error per output over muscles and cases: forces relative to F0, others
    relative to max(1, |OpenSim value|)."""
    c, ref = comparison["cases"][mode], comparison["opensim"][mode]
    errors: dict[str, float] = {}
    F0 = PARAMS.max_isometric_force
    for j in range(N_CASES):
        ours = outputs_of(mode, c, j)
        for name in GETTERS:
            if mode == "rigid" and name == "equilibrium_residual":
                continue
            theirs = np.array([ref[i, j][name] for i in range(N)])
            scale = F0 if name in FORCES else np.maximum(1.0, np.abs(theirs))
            err = float(np.max(np.abs(ours[name] - theirs) / scale))
            errors[name] = max(errors.get(name, 0.0), err)
    return errors


@needs_opensim
def test_paths_give_the_musculotendon_length(comparison):
    for mode in ("rigid", "implicit", "explicit"):
        c, ref = comparison["cases"][mode], comparison["opensim"][mode]
        np.testing.assert_allclose([[r["length"] for r in row] for row in ref], c["length"], rtol=1e-14)
        np.testing.assert_allclose(
            [[r["speed"] for r in row] for row in ref], c["speed"], rtol=1e-13, atol=1e-15
        )


@needs_opensim
@pytest.mark.parametrize("mode", ["rigid", "implicit", "explicit"])
def test_outputs_match_opensim(comparison, mode):
    errors = _relative_errors(mode, comparison)
    bad = {k: v for k, v in errors.items() if v > 1e-12}
    assert not bad, f"{mode}: errors above 1e-12: {bad}"


@needs_opensim
def test_equilibrium_matches_opensim(comparison):
    """OpenSim bisects the residual on [0, 5] to 1e-10; sinew bisects further and polishes."""
    ref = comparison["opensim"]["equilibrium"]
    theirs = np.array([[r["norm_tendon_force"] for r in row] for row in ref])
    ours = comparison["eq_ntf"]
    assert np.max(np.abs(ours - theirs)) < 2e-10
    # OpenSim's own residual at sinew's root is at rounding level.
    residual_at_ours = np.array([[r["residual_at"] for r in row] for row in ref])
    assert np.max(np.abs(residual_at_ours)) < 1e-13
    # Muscle state at the equilibrium: compare the outputs with sinew at OpenSim's root.
    c = dict(comparison["cases"]["equilibrium"], ntf=theirs)
    errors = _relative_errors(
        "equilibrium",
        dict(comparison, cases={"equilibrium": c}),
        outputs_of=lambda _m, cc, j: sinew_outputs("implicit", cc, j),
    )
    bad = {k: v for k, v in errors.items() if v > 1e-12}
    assert not bad, bad


@needs_opensim
def test_damping_in_explicit_mode_is_left_out_of_the_equilibrium_as_in_opensim(comparison):
    """OpenSim's explicit mode inverts f_V without the damping force, so with fiber_damping > 0
    the explicit state is not in equilibrium: residual = -beta v~_M cos(alpha). sinew agrees."""
    i = MUSCLE_NAMES.index("custom")
    ref = comparison["opensim"]["explicit"]
    for j in range(N_CASES):
        ours = sinew_outputs("explicit", comparison["cases"]["explicit"], j)
        expected = (
            -ours["passive_fiber_damping_force"][i]
            * ours["cos_pennation_angle"][i]
            / PARAMS.max_isometric_force[i]
        )
        assert ours["equilibrium_residual"][i] == pytest.approx(expected, rel=1e-12, abs=1e-15)
        assert ref[i, j]["equilibrium_residual"] == pytest.approx(expected, rel=1e-10, abs=1e-15)


# ------------------------------------------------------------------------- activation
ACTIVATION_GRID = [(e, a) for e in np.linspace(0.0, 1.0, 11) for a in np.linspace(0.01, 1.0, 9)]


@needs_opensim
@pytest.mark.parametrize(
    "constants",
    [
        {},  # OpenSim defaults: 0.015 s, 0.060 s, b = 0.1
        {
            "activation_time_constant": 0.02,
            "deactivation_time_constant": 0.045,
            "activation_dynamics_smoothing": 10.0,
        },
    ],
    ids=["default", "custom"],
)
def test_activation_rate_matches_opensim(constants):
    """One muscle per OpenSim process: OpenSim 4.6 keeps the time constants and smoothing of
    the first muscle it evaluates in function-local statics (DeGrooteFregly2016Muscle::
    computeStateVariableDerivatives), so a second muscle with other values would get the
    first one's. sinew uses each muscle's own values."""
    params = MuscleParameters(
        names=["m"],
        max_isometric_force=1000.0,
        optimal_fiber_length=0.1,
        tendon_slack_length=0.2,
        **constants,
    )
    cases = [
        {"muscle": "m_rigid", "length": 0.3, "speed": 0.0, "activation": float(a), "excitation": float(e)}
        for e, a in ACTIVATION_GRID
    ]
    ref = np.array([r["activation_rate"] for r in run_opensim([opensim_muscle("m", "rigid", params)], cases)])
    e, a = np.array(ACTIVATION_GRID).T
    ours = np.array([float(MuscleSet(params).activation_rate(ei, ai)) for ei, ai in zip(e, a)])
    np.testing.assert_allclose(ours, ref, rtol=1e-13, atol=1e-12)


def test_activation_rate_closed_form():
    e, a = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0.01, 1, 5))
    e, a = e.ravel(), a.ravel()
    for i in range(N):
        f = 0.5 * np.tanh(0.1 * (e - a))
        z = 0.5 + 1.5 * a
        expected = ((f + 0.5) / (0.015 * z) + (0.5 - f) * z / 0.060) * (e - a)
        got = [float(SET.activation_rate(np.full(N, ei), np.full(N, ai))[i]) for ei, ai in zip(e, a)]
        np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-14)
    # Steady state at a = e; faster activation than deactivation.
    assert np.allclose(np.asarray(SET.activation_rate([0.4] * N, [0.4] * N)), 0.0)
    assert float(SET.activation_rate([1] * N, [0.5] * N)[0]) > -float(
        SET.activation_rate([0] * N, [0.5] * N)[0]
    )


# ------------------------------------------------------------------------- formulations
def test_implicit_and_explicit_agree_without_damping():
    params = PARAMS.replace(fiber_damping=0.0)
    ms = MuscleSet(params)
    rng = np.random.default_rng(3)
    for _ in range(20):
        a = rng.uniform(0.05, 1.0, N)
        ntf = rng.uniform(0.05, 1.4, N)
        l_T = params.tendon_slack_length * mc.tendon_force_length_inverse(
            ntf, params.tendon_strain_at_one_norm_force
        )
        l_M = rng.uniform(0.6, 1.5, N) * params.optimal_fiber_length
        l_MT = l_T + np.sqrt(l_M**2 - params.fiber_width**2)
        v_MT = rng.uniform(-0.5, 0.5, N)
        dntf = ms.explicit_tendon_force_derivative(a, l_MT, v_MT, ntf)
        np.testing.assert_allclose(
            np.asarray(ms.implicit_residual(a, l_MT, v_MT, ntf, dntf)).ravel(), 0.0, atol=1e-12
        )
        exp_out = ms.explicit_outputs(a, l_MT, v_MT, ntf)
        imp_out = ms.implicit_outputs(a, l_MT, v_MT, ntf, dntf)
        for name, x, y in zip(OUTPUT_NAMES, exp_out, imp_out):
            np.testing.assert_allclose(
                np.asarray(x),
                np.asarray(y),
                rtol=1e-10,
                atol=1e-10 * (1000 if name in FORCES else 1),
                err_msg=name,
            )


def test_stiff_tendon_limit_is_the_rigid_tendon():
    """As tendon_strain_at_one_norm_force -> 0 the equilibrium elastic-tendon force tends to
    the rigid-tendon force, with an error proportional to the strain."""
    rng = np.random.default_rng(7)
    a = rng.uniform(0.2, 1.0, N)
    l_M = rng.uniform(0.7, 1.3, N) * PARAMS.optimal_fiber_length
    l_MT = PARAMS.tendon_slack_length + np.sqrt(l_M**2 - PARAMS.fiber_width**2)
    v_MT = rng.uniform(-0.3, 0.3, N)
    rigid = SET.rigid_force(a, l_MT, v_MT)
    rigid_force = np.asarray(rigid[0]).ravel()
    rigid_fiber = np.asarray(rigid[OUTPUT_NAMES.index("fiber_length")]).ravel()
    errors = []
    for strain in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
        ms = MuscleSet(PARAMS.replace(tendon_strain_at_one_norm_force=strain))
        ntf = ms.equilibrium_norm_tendon_force(a, l_MT, v_MT)
        out = ms.implicit_outputs(a, l_MT, v_MT, ntf, np.zeros(N))
        force = np.asarray(out[0]).ravel()
        fiber = np.asarray(out[OUTPUT_NAMES.index("fiber_length")]).ravel()
        errors.append(np.max(np.abs(force - rigid_force) / PARAMS.max_isometric_force))
        assert np.max(np.abs(fiber - rigid_fiber)) < 2 * strain * np.max(PARAMS.tendon_slack_length)
    errors = np.array(errors)
    assert errors[-1] < 2e-5
    # First order in the strain: error / strain tends to a constant.
    ratio = errors / np.array([1e-2, 1e-3, 1e-4, 1e-5, 1e-6])
    assert abs(ratio[-1] / ratio[-2] - 1) < 1e-3


def test_rigid_tendon_geometry():
    a, v = np.full(N, 0.6), np.zeros(N)
    l_M = 1.1 * PARAMS.optimal_fiber_length
    l_MT = PARAMS.tendon_slack_length + np.sqrt(l_M**2 - PARAMS.fiber_width**2)
    out = dict(zip(OUTPUT_NAMES, (np.asarray(x).ravel() for x in SET.rigid_force(a, l_MT, v))))
    np.testing.assert_allclose(out["fiber_length"], l_M, rtol=1e-14)
    np.testing.assert_allclose(
        np.sin(out["pennation_angle"]) * out["fiber_length"], PARAMS.fiber_width, atol=1e-15
    )
    np.testing.assert_allclose(out["tendon_length"], PARAMS.tendon_slack_length)
    np.testing.assert_allclose(
        out["tendon_force"], out["fiber_force"] * np.cos(out["pennation_angle"]), rtol=1e-14
    )
    assert np.all(out["equilibrium_residual"] == 0) and np.all(out["norm_tendon_force_derivative"] == 0)
    # At optimal length the pennation angle is the one at optimal.
    l_MT_opt = PARAMS.tendon_slack_length + PARAMS.optimal_fiber_length * np.cos(
        PARAMS.pennation_angle_at_optimal
    )
    alpha = np.asarray(SET.rigid_force(a, l_MT_opt, v)[OUTPUT_NAMES.index("pennation_angle")]).ravel()
    np.testing.assert_allclose(alpha, PARAMS.pennation_angle_at_optimal, atol=1e-15)


def test_simple_and_tendon_functions():
    a = np.array([0.1, 0.5, 1.0])
    np.testing.assert_allclose(np.asarray(SET.simple_force(a)).ravel(), a * PARAMS.max_isometric_force)
    ntf = np.array([0.0, 0.7, 1.0])
    np.testing.assert_allclose(np.asarray(SET.tendon_force(ntf)).ravel(), ntf * PARAMS.max_isometric_force)
    l_T = np.asarray(SET.tendon_length(ntf)).ravel()
    np.testing.assert_allclose(l_T[0], PARAMS.tendon_slack_length[0], rtol=1e-15)
    np.testing.assert_allclose(
        l_T[2], PARAMS.tendon_slack_length[2] * (1 + PARAMS.tendon_strain_at_one_norm_force[2]), rtol=1e-14
    )
    np.testing.assert_allclose(np.asarray(SET.norm_tendon_force_from_length(l_T)).ravel(), ntf, atol=1e-13)


def test_functions_are_cached_named_and_symbolic():
    assert SET.rigid_force is SET.rigid_force and SET.outputs("implicit") is SET.implicit_outputs
    assert SET.outputs(TendonMode.EXPLICIT) is SET.explicit_outputs
    assert SET.implicit_residual.name_in() == [
        "activation",
        "muscle_tendon_length",
        "muscle_tendon_velocity",
        "norm_tendon_force",
        "norm_tendon_force_derivative",
    ]
    assert SET.rigid_force.name_out() == list(OUTPUT_NAMES)
    assert SET.rigid_force.is_a("SXFunction")
    x = ca.MX.sym("x", N)
    assert isinstance(SET.explicit_tendon_force_derivative(x, x, x, x), ca.MX)
    # Calls by name return dicts.
    res = SET.implicit_outputs(
        activation=0.5,
        muscle_tendon_length=0.3,
        muscle_tendon_velocity=0.0,
        norm_tendon_force=0.5,
        norm_tendon_force_derivative=0.0,
    )
    assert set(res) == set(OUTPUT_NAMES) and res["tendon_force"].shape == (N, 1)
    with pytest.raises(ValueError):
        TendonMode("stiff")


def _random_inputs(f: ca.Function, rng: np.random.Generator) -> list[np.ndarray]:
    p = PARAMS
    values = {
        "excitation": rng.uniform(0, 1, N),
        "activation": rng.uniform(0.1, 1, N),
        "norm_tendon_force": rng.uniform(0.1, 1.2, N),
        "norm_tendon_force_derivative": rng.uniform(-3, 3, N),
        "muscle_tendon_velocity": rng.uniform(-0.4, 0.4, N),
        "tendon_length": p.tendon_slack_length * rng.uniform(1.0, 1.05, N),
    }
    ntf = values["norm_tendon_force"] if "norm_tendon_force" in f.name_in() else 0.0
    l_T = p.tendon_slack_length * mc.tendon_force_length_inverse(ntf, p.tendon_strain_at_one_norm_force)
    l_M = rng.uniform(0.6, 1.5, N) * p.optimal_fiber_length
    values["muscle_tendon_length"] = l_T + np.sqrt(l_M**2 - p.fiber_width**2)
    return [values[name] for name in f.name_in()]


@pytest.mark.parametrize(
    "fname",
    [
        "activation_rate",
        "rigid_force",
        "implicit_residual",
        "implicit_outputs",
        "explicit_tendon_force_derivative",
        "explicit_outputs",
        "tendon_force",
        "tendon_length",
        "norm_tendon_force_from_length",
        "simple_force",
    ],
)
def test_hessians_are_finite(fname):
    f = getattr(SET, fname)
    syms = [ca.SX.sym(n, N) for n in f.name_in()]
    x = ca.vertcat(*syms)
    rng = np.random.default_rng(11)
    weights = [rng.normal(size=(N, 1)) for _ in range(f.n_out())]
    outs = f(*syms)
    outs = outs if isinstance(outs, (list, tuple)) else [outs]
    scalar = sum(ca.dot(w, o) for w, o in zip(weights, outs))
    hess = ca.Function("h", syms, [ca.hessian(scalar, x)[0]])
    for _ in range(5):
        h = np.asarray(hess(*_random_inputs(f, rng)))
        assert np.all(np.isfinite(h)), fname
        np.testing.assert_allclose(h, h.T, rtol=1e-9, atol=1e-9)


# ------------------------------------------------------------------------- parameters
def test_parameters_broadcast_and_are_read_only():
    p = MuscleParameters(
        names=("a", "b"),
        max_isometric_force=[100.0, 200.0],
        optimal_fiber_length=0.1,
        tendon_slack_length=0.2,
    )
    assert p.n_muscles == 2 and p.optimal_fiber_length.tolist() == [0.1, 0.1]
    assert (
        p.max_contraction_velocity.tolist() == [10.0, 10.0] and p.tendon_strain_at_one_norm_force[0] == 0.049
    )
    assert p.fiber_damping[0] == 0.0 and p.activation_dynamics_smoothing[0] == 0.1
    with pytest.raises(ValueError):
        p.max_isometric_force[0] = 1.0
    q = p.subset(["b"])
    assert q.names == ("b",) and q.max_isometric_force.tolist() == [200.0]
    assert p.replace(fiber_damping=0.01).fiber_damping.tolist() == [0.01, 0.01]
    assert p == MuscleParameters(
        names=("a", "b"), max_isometric_force=[100, 200], optimal_fiber_length=0.1, tendon_slack_length=0.2
    )


@pytest.mark.parametrize(
    "changes, where",
    [
        ({"max_isometric_force": [100.0, 0.0]}, "muscles.b.max_isometric_force"),
        ({"optimal_fiber_length": -0.1}, "muscles.a.optimal_fiber_length"),
        ({"tendon_slack_length": [0.2, np.nan]}, "muscles.b.tendon_slack_length"),
        ({"pennation_angle_at_optimal": np.pi / 2}, "muscles.a.pennation_angle_at_optimal"),
        ({"max_contraction_velocity": 0.0}, "muscles.a.max_contraction_velocity"),
        ({"tendon_strain_at_one_norm_force": 0.0}, "muscles.a.tendon_strain_at_one_norm_force"),
        ({"active_force_width_scale": 0.9}, "muscles.a.active_force_width_scale"),
        ({"fiber_damping": -0.01}, "muscles.a.fiber_damping"),
        ({"activation_time_constant": 0.0}, "muscles.a.activation_time_constant"),
        ({"default_normalized_tendon_force": 6.0}, "muscles.a.default_normalized_tendon_force"),
        ({"max_isometric_force": [1.0, 2.0, 3.0]}, "muscles.max_isometric_force"),
        ({"names": ("a", "a")}, "muscles.names"),
        ({"names": ("a", "")}, "muscles.names"),
        ({"min_control": 1.0, "max_control": 0.5}, "muscles.a.min_control"),
    ],
)
def test_invalid_parameters(changes, where):
    base = {
        "names": ("a", "b"),
        "max_isometric_force": 100.0,
        "optimal_fiber_length": 0.1,
        "tendon_slack_length": 0.2,
    }
    with pytest.raises(InputError) as info:
        MuscleParameters(**{**base, **changes})
    assert info.value.where == where


def test_from_records_errors():
    with pytest.raises(InputError) as info:
        MuscleParameters.from_records(
            [{"name": "m", "max_isometric_force": 1.0, "optimal_fiber_length": 0.1}],
            where="model.yaml: muscles",
        )
    assert info.value.where == "model.yaml: muscles.m.tendon_slack_length"
    with pytest.raises(InputError) as info:
        MuscleParameters.from_records(
            [
                {
                    "name": "m",
                    "max_isometric_force": 1,
                    "optimal_fiber_length": 0.1,
                    "tendon_slack_length": 0.2,
                    "kT": 35,
                }
            ]
        )
    assert info.value.where == "muscles.m.kT"
    with pytest.raises(InputError):
        SET.params.index("nope")


def test_equilibrium_without_a_root_raises():
    # Musculotendon shorter than the slack tendon with full activation: residual > 0 on [0, 5]?
    # A very long musculotendon unit: passive force exceeds 5 F0 everywhere.
    l_MT = PARAMS.tendon_slack_length * 1.2 + 3.0 * PARAMS.optimal_fiber_length
    with pytest.raises(ValueError, match="no fibre-tendon equilibrium"):
        SET.equilibrium_norm_tendon_force(np.full(N, 1.0), l_MT, np.zeros(N))
