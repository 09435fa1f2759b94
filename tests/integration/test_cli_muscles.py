"""`sinew model` on models with muscles: summary, path quantities and tendon forces as JSON."""
from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

from ocp.model import load_model
from ocp.model.muscles import MuscleSet
from ocp.model.paths import MusclePaths, muscle_parameters
from ocp.model.skeleton import Skeleton

ROOT = Path(__file__).resolve().parents[2]
OSIM = ROOT / "models" / "opensim"


def sinew(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "ocp", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          check=False)


def test_summary_lists_muscles():
    out = sinew("model", OSIM / "arm26.osim")
    assert out.returncode == 0, out.stderr
    assert "6 muscles" in out.stdout
    line = next(s for s in out.stdout.splitlines() if s.strip().startswith("TRIlong "))
    assert "Thelen2003Muscle" in line and "798.52" in line and "5 points" in line
    assert "wraps: TRI, TRIlonghh, TRIlongglen" in line
    gait = sinew("model", OSIM / "2D_gait.osim")
    assert "(1 conditional, 1 moving)" in gait.stdout and "coordinate actuator lumbarAct: lumbar" in gait.stdout
    js = sinew("model", OSIM / "2D_gait.osim", "--json")
    muscles = json.loads(js.stdout)["muscles"]
    assert len(muscles) == 18 and muscles[0] == {
        "name": "hamstrings_r", "type": "DeGrooteFregly2016Muscle", "max_isometric_force": 2700.0,
        "optimal_fiber_length": 0.109059287708541, "tendon_slack_length": 0.326177319201692,
        "path_points": 3, "wraps": []}


def test_state_json_with_activations(tmp_path):
    q = {"hip_flexion_r": 0.4, "knee_angle_r": -0.9, "ankle_angle_r": 0.1}
    state = {"coordinates": q, "speeds": {"knee_angle_r": 1.5}, "activations": {"vasti_r": 0.6, "soleus_r": 0.2}}
    (tmp_path / "s.json").write_text(json.dumps([state, {}]))
    out = sinew("model", OSIM / "gait10dof18musc.osim", "--state", tmp_path / "s.json", "--json")
    assert out.returncode == 0, out.stderr
    r, r0 = json.loads(out.stdout)
    for key in ("muscle_tendon_lengths", "muscle_tendon_speeds", "moment_arms", "tendon_forces", "inverse_dynamics"):
        assert key in r and key in r0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec = load_model(OSIM / "gait10dof18musc.osim")
    sk = Skeleton(spec)
    paths = MusclePaths(sk)
    qv = sk.default_q.copy()
    v = np.zeros(sk.n_q)
    for name, value in q.items():
        qv[sk.coordinate_names.index(name)] = value
    v[sk.coordinate_names.index("knee_angle_r")] = 1.5
    lengths = np.array(paths.lengths(qv)).ravel()
    speeds = np.array(paths.speeds(qv, v)).ravel()
    arms = np.array(paths.moment_arms(qv))
    i = paths.names.index("vasti_r")
    assert np.isclose(r["muscle_tendon_lengths"]["vasti_r"], lengths[i], rtol=1e-12)
    assert np.isclose(r["muscle_tendon_speeds"]["vasti_r"], speeds[i], rtol=1e-12)
    assert np.isclose(r["muscle_tendon_speeds"]["vasti_r"], -arms[i, sk.coordinate_names.index("knee_angle_r")] * 1.5)
    assert np.isclose(r["moment_arms"]["vasti_r"]["knee_angle_r"], arms[i, sk.coordinate_names.index("knee_angle_r")])
    a = np.zeros(paths.n_muscles)
    a[i], a[paths.names.index("soleus_r")] = 0.6, 0.2
    muscles = MuscleSet(muscle_parameters(spec))
    expected = muscles.params.max_isometric_force * muscles.equilibrium_norm_tendon_force(a, lengths, speeds)
    assert np.allclose([r["tendon_forces"][m] for m in paths.names], expected, rtol=1e-9)
    assert r["tendon_forces"]["vasti_r"] > 100 * r0["tendon_forces"]["vasti_r"] > 0


def test_rigid_tendons_use_the_rigid_force(tmp_path):
    (tmp_path / "s.json").write_text(json.dumps({"activations": {"vasti_r": 1.0}}))
    out = sinew("model", OSIM / "2D_gait.osim", "--state", tmp_path / "s.json", "--json")
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    spec = load_model(OSIM / "2D_gait.osim")
    sk = Skeleton(spec)
    paths = MusclePaths(sk)
    lengths = np.array(paths.lengths(sk.default_q)).ravel()
    a = np.zeros(paths.n_muscles)
    a[paths.names.index("vasti_r")] = 1.0
    rigid = np.array(MuscleSet(muscle_parameters(spec)).rigid_force(a, lengths, 0 * lengths)[0]).ravel()
    assert np.allclose([r["tendon_forces"][m] for m in paths.names], rigid, rtol=1e-12)


def test_bad_activations(tmp_path):
    cases = [({"activations": {"vastus": 0.5}}, "activations.vastus", "did you mean 'vasti_r'"),
             ({"activations": {"vasti_r": 1.5}}, "activations.vasti_r", "in [0, 1]"),
             ({"activations": [0.5]}, "activations", "expected an object")]
    for state, where, message in cases:
        (tmp_path / "s.json").write_text(json.dumps(state))
        out = sinew("model", OSIM / "2D_gait.osim", "--state", tmp_path / "s.json", "--json")
        assert out.returncode == 2 and where in out.stderr and message in out.stderr, out.stderr
    (tmp_path / "s.json").write_text(json.dumps({"activations": {"m": 0.5}}))
    out = sinew("model", "leg3", "--state", tmp_path / "s.json")
    assert out.returncode == 2 and "has no muscles" in out.stderr, out.stderr
