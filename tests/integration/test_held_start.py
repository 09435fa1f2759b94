"""Held starts (ocp/problem/start.py): the squat jump's initial point is a static equilibrium.

The shipped squat jump (problems/jump/squat_jump_2d.yaml) holds a squat (hip 70°, knee −70°,
lumbar −20°; pelvis height and tilt and the ankles adjusted, feet flat within 2°) with the
smallest activations that hold it. Checked here without solving the jump: the held point is in
full static equilibrium (every state derivative 0), the ground carries exactly the body weight
computed from the model (no literal), the feet are flat, the antagonists are at their lower
bound, the NLP's first grid point is fixed there, a stronger vasti holds the same pose with less
vasti activation through the NLP parameter (no rebuild), and a pose that cannot be held is an
input error (exit 2).
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ocp.errors import InputError
from ocp.problem.phases import load_spec
from ocp.problem.problem import build_problem, nominal_parameters

ROOT = Path(__file__).resolve().parents[2]
SQUAT = ROOT / "problems/jump/squat_jump_2d.yaml"
ANTAGONISTS = ("tib_ant", "rect_fem", "iliopsoas", "gastroc", "bifemsh")


def _point(problem, P=None):
    m = problem.model
    held = problem.start.solve(nominal_parameters(m) if P is None else P)
    x, u, z = (np.array([held.values[n] for n in names])
               for names in (m.state_names, m.control_names, m.algebraic_names))
    return held, x, u, z


@pytest.fixture(scope="module")
def squat():
    return build_problem(load_spec(SQUAT))


def test_held_squat_is_a_static_equilibrium_carrying_the_body_weight(squat):
    m = squat.model
    held, x, u, z = _point(squat)
    P = nominal_parameters(m)
    assert held.status == "Solve_Succeeded"
    assert np.abs(np.asarray(m.dynamics(x, z, u, P))).max() < 1e-8  # speeds, accelerations, rates
    weight = m.skeleton.spec.total_mass * np.linalg.norm(m.skeleton.spec.gravity)
    grf = np.asarray(m.output("contact_force")(x, z, u, P)).ravel()
    assert grf[1] == pytest.approx(weight, rel=1e-9) and abs(grf[0]) < 1e-6
    for side in "rl":  # soles flat within 2 degrees: heel and toe sphere bottoms at one height
        heel = float(m.output(f"contactHeel_{side}/position[1]")(x, z, u, P)) - 0.035
        toe = float(m.output(f"contactFront_{side}/position[1]")(x, z, u, P)) - 0.015
        dx = float(m.output(f"contactFront_{side}/position[0]")(x, z, u, P)
                   - m.output(f"contactHeel_{side}/position[0]")(x, z, u, P))
        assert abs(np.degrees(np.arctan2(heel - toe, dx))) <= 2.0 + 1e-6
    act = {n.split("/")[2]: held.values[n] for n in m.state_names if n.endswith("/activation")}
    for a in ANTAGONISTS:  # holding a squat needs no co-contraction
        assert act[f"{a}_r"] == pytest.approx(0.01, abs=1e-6), (a, act[f"{a}_r"])
    assert 0.2 < act["vasti_r"] < 0.6 and act["vasti_r"] == pytest.approx(act["vasti_l"], abs=1e-6)
    for c in ("hip_flexion_r", "knee_angle_r", "lumbar"):  # the given pose is kept
        assert held.values[f"/q/{c}"] == pytest.approx(squat.infos[f"/q/{c}"].initial[0], abs=1e-12)


def test_the_nlp_starts_at_the_held_point_for_each_parameter_value(tmp_path):
    text = SQUAT.read_text().replace("model: ../../models", f"model: {ROOT}/models")
    text += "\nparameters:\n  vasti: {target: model.muscles.vasti_*.max_isometric_force, value: 1.0, relative: true}\n"
    path = tmp_path / "squat_vasti.yaml"
    path.write_text(text)
    from ocp.run import Run

    run = Run.build(load_spec(path), print_level=0)
    nlp = run.nlp
    lay = nlp.layout
    for value in (1.0, 1.3):
        lb, ub = nlp.bounds(run.parameter_vector({"vasti": value}))
        x0 = lb[:len(lay.state_names)] * lay.scale[:len(lay.state_names)]
        assert np.array_equal(lb[:len(lay.state_names)], ub[:len(lay.state_names)])
        vasti = x0[lay.state_names.index("/muscle/vasti_r/activation")]
        if value == 1.0:
            nominal = vasti
            _, x, _, _ = _point(run.problem)
            assert np.allclose(x0, x, rtol=0, atol=1e-9)
        else:  # 30 % stronger vasti hold the same squat with about 1/1.3 of the activation
            assert vasti == pytest.approx(nominal / 1.3, rel=0.1) and vasti < nominal
    assert np.array_equal(nlp.bounds()[0], nlp.bounds(run.parameter_vector())[0])


def test_a_pose_that_cannot_be_held_is_an_input_error(tmp_path):
    text = SQUAT.read_text().replace("model: ../../models", f"model: {ROOT}/models")
    text = text.replace('/q/pelvis_tilt: {bounds: [-1.2, 0.5], initial: [-0.55, -0.3]}',
                        '/q/pelvis_tilt: {bounds: [-1.2, 0.5], initial: 0.3}')  # leaning far back, feet flat
    assert "initial: 0.3}" in text
    path = tmp_path / "tipping.yaml"
    path.write_text(text)
    with pytest.raises(InputError, match="cannot be held") as err:
        build_problem(load_spec(path))
    assert "start" in err.value.where
    out = subprocess.run([sys.executable, "-m", "ocp", "check", str(path)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "cannot be held" in out.stderr and "Traceback" not in out.stderr


def test_held_point_derivative_equals_central_differences(tmp_path):
    """d(held point)/d(vasti F0 factor) from the pre-solve's KKT system against central
    differences of re-solved pre-solves (h = 1e-4; the pre-solve converges to 1e-10)."""
    text = SQUAT.read_text().replace("model: ../../models", f"model: {ROOT}/models")
    text += "\nparameters:\n  vasti: {target: model.muscles.vasti_*.max_isometric_force, value: 1.0, relative: true}\n"
    path = tmp_path / "squat_vasti.yaml"
    path.write_text(text)
    problem = build_problem(load_spec(path))
    held, P = problem.start, nominal_parameters(problem.model)
    J = held.jacobian(P)[:, 0]
    h = 1e-4
    hi, lo = (np.array(list(held.solve(P + s * h).values.values())) for s in (1, -1))
    fd = (hi - lo) / (2 * h)
    names = held.names
    k = names.index("/muscle/vasti_r/activation")
    assert fd[k] < -0.1  # stronger vasti: less vasti activation
    assert np.abs(J - fd).max() <= 1e-5 * max(1.0, np.abs(fd).max()), \
        sorted(zip(np.abs(J - fd), names))[-3:]
