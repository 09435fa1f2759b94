"""The `sinew` command line: model summaries, state evaluation as JSON, and clean errors."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def sinew(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "ocp", *map(str, args)], capture_output=True, text=True, cwd=cwd)


def test_version():
    out = sinew("--version")
    assert out.returncode == 0 and out.stdout.startswith("sinew ")


def test_model_summary_by_short_name():
    out = sinew("model", "leg3")
    assert out.returncode == 0, out.stderr
    assert "total mass 23.1000 kg" in out.stdout
    assert "knee_angle" in out.stdout and "heel_sphere" in out.stdout


def test_state_json_single_and_list(tmp_path):
    state = {"coordinates": {"hip_flexion": 0.4, "knee_angle": -0.8}, "speeds": {"hip_flexion": 1.0},
             "accelerations": {"knee_angle": 2.0}}
    (tmp_path / "one.json").write_text(json.dumps(state))
    (tmp_path / "many.json").write_text(json.dumps([state, {}]))
    one = sinew("model", "models/leg3/model.yaml", "--state", tmp_path / "one.json", "--json")
    assert one.returncode == 0, one.stderr
    r = json.loads(one.stdout)
    assert set(r) == {"total_mass", "coordinate_order", "mass_matrix", "inverse_dynamics", "body_origins",
                      "body_rotations", "com"}
    n = len(r["coordinate_order"])
    M = np.array(r["mass_matrix"])
    assert M.shape == (n, n) and np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
    assert np.allclose(np.array(r["body_rotations"]["pelvis"]).reshape(3, 3), np.eye(3))
    many = json.loads(sinew("model", "leg3", "--state", tmp_path / "many.json", "--json").stdout)
    assert isinstance(many, list) and len(many) == 2
    assert many[0]["inverse_dynamics"] == r["inverse_dynamics"]
    # the empty state is the default pose at rest: the pelvis height carries the weight
    assert many[1]["inverse_dynamics"]["pelvis_ty"] == pytest.approx(23.1 * 9.80665, rel=1e-12)


@pytest.mark.parametrize("args, message", [
    (["model", "no/such/model.yaml"], "file not found"),
    (["model", "leg4"], "did you mean 'leg3'"),
    (["model", "leg3", "--state", "missing.json"], "missing.json: file not found"),
])
def test_bad_input_exits_2_without_traceback(args, message):
    out = sinew(*args)
    assert out.returncode == 2
    assert message in out.stderr
    assert "Traceback" not in out.stderr


def test_bad_state_and_model_file(tmp_path):
    (tmp_path / "s.json").write_text('{"coordinates": {"hip_flex": 1.0}}')
    out = sinew("model", "leg3", "--state", tmp_path / "s.json")
    assert out.returncode == 2 and "did you mean 'hip_flexion'" in out.stderr and "Traceback" not in out.stderr
    (tmp_path / "bad.json").write_text('{"coordinates": ')
    out = sinew("model", "leg3", "--state", tmp_path / "bad.json")
    assert out.returncode == 2 and "JSON syntax error" in out.stderr
    bad = tmp_path / "m" / "model.yaml"
    bad.parent.mkdir()
    bad.write_text((ROOT / "models/pendulum/model.yaml").read_text().replace("mass: 1.0", "mass: -1.0"))
    out = sinew("model", bad)
    assert out.returncode == 2 and "bodies.rod.mass" in out.stderr and "Traceback" not in out.stderr
