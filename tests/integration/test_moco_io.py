"""sinew solutions as MocoTrajectory files and Moco solutions as sinew guesses, checked with
live OpenSim 4.6 in a subprocess (OpenSim and CasADi cannot share a process). These test the
files against an installed OpenSim, not a stored number, so without opensim they are skipped
(the CI installs it with the test extras)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from opensim_oracle import HAVE_OPENSIM

ROOT = Path(__file__).resolve().parents[2]
REACH = ROOT / "problems" / "arm" / "reach.yaml"
ARM26 = ROOT / "models" / "opensim" / "arm26.osim"

pytestmark = pytest.mark.skipif(not HAVE_OPENSIM, reason="needs opensim 4.6 (pip install opensim)")

#: Moco's version of the reach problem's model: arm26 with De Groote muscles and rigid tendons,
#: as sinew's reach.yaml uses it
MOCO_PROBLEM = r"""
import json, sys
import opensim as osim
osim.Logger.setLevelString("error")
mp = osim.ModelProcessor(sys.argv[1])
mp.append(osim.ModOpReplaceMusclesWithDeGrooteFregly2016())
mp.append(osim.ModOpIgnoreTendonCompliance())
model = mp.process()
model.initSystem()
study = osim.MocoStudy()
problem = study.updProblem()
problem.setModel(model)
problem.setTimeBounds(osim.MocoInitialBounds(0.0), osim.MocoFinalBounds(1.0))
problem.setStateInfo("/jointset/r_elbow/r_elbow_flex/value", osim.MocoBounds(0, 2), osim.MocoInitialBounds(0),
                     osim.MocoFinalBounds(1.5))
problem.addGoal(osim.MocoControlGoal("effort"))
solver = study.initCasADiSolver()
solver.set_num_mesh_intervals(5)
"""


def opensim(script: str, *args) -> dict:
    r = subprocess.run([sys.executable, "-c", script, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def sinew(*args):
    return subprocess.run([sys.executable, "-m", "ocp", *map(str, args)], capture_output=True, text=True, cwd=ROOT)


def test_a_sinew_solution_is_a_moco_trajectory_and_a_moco_guess(tmp_path):
    """solution.sto loads as opensim.MocoTrajectory with Moco's names and groups, its values are
    sinew's, and an implicit-mode Moco problem on the same model takes it as its guess (sinew's
    implicit skeleton dynamics write the accelerations as Moco derivatives)."""
    out = sinew("solve", REACH, "--out", tmp_path, "--quiet")
    assert out.returncode == 0, out.stderr
    (run,) = (tmp_path / "arm_reach").iterdir()
    check = MOCO_PROBLEM + r"""
traj = osim.MocoTrajectory(sys.argv[2])
solver.set_multibody_dynamics_mode("implicit")
rep = problem.createRep()
compatible = traj.isCompatible(rep, True, False)
solver.setGuess(traj)
solver.set_optim_max_iterations(1)
solution = study.solve()
solution.unseal()
print(json.dumps({"states": list(traj.getStateNames()), "controls": list(traj.getControlNames()),
                  "derivatives": list(traj.getDerivativeNames()), "times": traj.getNumTimes(),
                  "elbow": list(traj.getStateMat("/jointset/r_elbow/r_elbow_flex/value")),
                  "BRA": list(traj.getControlMat("/forceset/BRA")),
                  "problem_states": list(rep.createStateInfoNames()), "compatible": compatible,
                  "moco_iterations": solution.getNumIterations()}))
"""
    moco = opensim(check, ARM26, run / "solution.sto")
    assert moco["compatible"] and moco["moco_iterations"] == 1
    assert sorted(moco["states"]) == sorted(moco["problem_states"])
    muscles = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
    assert moco["controls"] == [f"/forceset/{m}" for m in muscles]
    assert moco["derivatives"] == ["/jointset/r_shoulder/r_shoulder_elev/accel", "/jointset/r_elbow/r_elbow_flex/accel"]
    with np.load(run / "solution.npz", allow_pickle=False) as d:
        names = [str(n) for n in d["state_names"]]
        elbow = d["states"][names.index("/q/r_elbow_flex")]
        controls = [str(n) for n in d["control_names"]]
        bra = d["controls"][controls.index("/control/BRA/excitation")]
    assert moco["times"] == elbow.size
    assert np.allclose(moco["elbow"], elbow, rtol=1e-11, atol=1e-12)
    assert np.allclose(moco["BRA"], bra, rtol=1e-11, atol=1e-12)


def test_a_moco_solution_is_a_sinew_guess(tmp_path):
    """A Moco solution file (Moco's names: /forceset/<m>/activation, /forceset/<m>) seeds sinew:
    the guess holds Moco's coordinates, activations and excitations at Moco's times, and the
    solve from it converges."""
    moco_file = tmp_path / "moco.sto"
    write = MOCO_PROBLEM + r"""
solver.set_optim_max_iterations(3)
solution = study.solve()
solution.unseal()
solution.write(sys.argv[2])
print(json.dumps({"status": solution.getStatus()}))
"""
    opensim(write, ARM26, moco_file)
    from ocp.guess import from_table
    from ocp.io.sto import read_sto
    from ocp.problem.spec import load_problem_spec
    from ocp.run import Run

    run = Run.build(load_problem_spec(REACH), print_level=0)
    guess = from_table(run.problem, run.nlp, moco_file)
    t, cols, _ = read_sto(moco_file)
    assert np.allclose(guess.time, t)
    for sinew_name, moco_name in (("/q/r_elbow_flex", "/jointset/r_elbow/r_elbow_flex/value"),
                                  ("/qdot/r_shoulder_elev", "/jointset/r_shoulder/r_shoulder_elev/speed"),
                                  ("/muscle/BRA/activation", "/forceset/BRA/activation"),
                                  ("/control/TRIlong/excitation", "/forceset/TRIlong")):
        assert np.array_equal(guess.get(sinew_name), cols[moco_name]), sinew_name
    out = sinew("solve", REACH, "--guess", moco_file, "--out", tmp_path / "res", "--quiet")
    assert out.returncode == 0, out.stdout + out.stderr
