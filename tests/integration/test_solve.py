"""Solving problems end to end: the pendulum swing-up under every scheme, implicit vs
explicit dynamics, re-simulation, warm starts and the objective breakdown."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import interp1d

from ocp.errors import InputError
from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]
SWING = ROOT / "problems/pendulum/swing_up.yaml"
FIXED = {"time.final": 1.2, "goals": {"effort": {"type": "effort", "weight": 1.0}}, "solver.print_level": 0}


def solve(path=SWING, **overrides):
    spec = load_problem_spec(path, {**FIXED, **overrides})
    run = Run.build(spec, print_level=0)
    return run, run.solve()


@pytest.fixture(scope="module")
def reference():
    """Fine mesh: Hermite–Simpson, 200 intervals."""
    return solve(**{"mesh.intervals": 200})[1]


@pytest.mark.parametrize("scheme, degree", [("trapezoidal", 3), ("hermite_simpson", 3), ("radau", 3)])
def test_pendulum_swing_up_matches_fine_mesh(reference, scheme, degree):
    run, sol = solve(**{"mesh.scheme": scheme, "mesh.degree": degree, "mesh.intervals": 40})
    assert sol.success and reference.success
    tol = 1e-2 if scheme == "trapezoidal" else 1e-4
    assert sol.objective == pytest.approx(reference.objective, rel=tol)
    rms = reference.compare_rms(sol, ["/q/theta"])["/q/theta"]
    assert rms < (2e-2 if scheme == "trapezoidal" else 2e-3)
    assert sol.get("/q/theta")[-1] == pytest.approx(np.pi, abs=1e-8)


def test_implicit_and_explicit_dynamics_agree():
    _, imp = solve(**{"dynamics.mode": "implicit"})
    _, exp = solve(**{"dynamics.mode": "explicit"})
    assert imp.success and exp.success
    assert imp.objective == pytest.approx(exp.objective, rel=1e-6)
    assert np.abs(imp.get("/q/theta") - exp.get("/q/theta")).max() < 1e-5
    assert not exp.algebraic_names and imp.algebraic_names == ("/qddot/theta",)


def test_implicit_and_explicit_agree_on_a_planar_leg(tmp_path):
    """leg3 (6 coordinates; the floating pelvis is held in place by bounds, its actuators supply
    the reaction; no contact): raise the hip and bend the knee."""
    problem = tmp_path / "leg.yaml"
    problem.write_text(f"""
name: leg_raise
model: {ROOT / 'models/leg3/model.yaml'}
dynamics:
  contact: false
  actuators: {{".*": {{optimal_force: 300.0, bounds: [-2, 2]}}}}
time: {{final: 0.8}}
mesh: {{intervals: 30}}
variables:
  "/q/.*": {{initial: [0, 0], final: [0, 0]}}
  "/q/pelvis_(rz|tx)": {{bounds: [0, 0]}}
  /q/pelvis_ty: {{bounds: [0.95, 0.95], initial: 0.95, final: 0.95}}
  /q/hip_flexion: {{initial: 0.0, final: 0.3}}
  /q/knee_angle: {{initial: 0.0, final: -0.2}}
  "/qdot/.*": {{bounds: [-20, 20], initial: 0.0, final: 0.0}}
goals:
  effort: {{type: effort, weight: 1.0}}
solver: {{print_level: 0, tolerance: 1.0e-8}}
""")
    # Both from the default guess. Measured: objectives equal to 1e-10; the states differ by up to
    # 1.2e-4 rad because the optimum is flat (the cost is dominated by holding the pelvis up).
    a, b = (Run.build(load_problem_spec(problem, {"dynamics.mode": m}), print_level=0).solve()
            for m in ("implicit", "explicit"))
    assert a.success and b.success
    assert a.objective == pytest.approx(b.objective, rel=1e-7)
    for n in a.state_names:
        assert np.abs(a.get(n) - b.get(n)).max() < 1e-3, n


def test_resimulation_error_shrinks_with_the_mesh():
    """Integrate the optimal torque (interpolated) with solve_ivp; the final-state error of the
    collocated motion is small and decreases when the mesh is refined."""
    errors = []
    for n in (20, 40):
        run, sol = solve(**{"mesh.intervals": n})
        sk = run.problem.model.skeleton
        u = interp1d(sol.time, sol.get("/control/theta"), kind="quadratic")

        def rhs(t, y, u=u, sk=sk):
            return [y[1], float(sk.forward_dynamics(y[0], y[1], 10.0 * u(t), 0))]
        sim = solve_ivp(rhs, (sol.time[0], sol.time[-1]), [0.0, 0.0], t_eval=sol.time, rtol=1e-10, atol=1e-10)
        errors.append(np.abs(sim.y[0] - sol.get("/q/theta")).max())
    assert errors[0] < 0.05
    assert errors[1] < errors[0] / 2


def test_warm_start_converges_in_few_iterations_and_terms_sum():
    run, sol = solve(**{"time.final": [0.5, 5.0], "goals.time": {"type": "final_time", "weight": 1.0},
                        "goals.effort": {"type": "effort", "weight": 0.1}})
    assert sol.success
    assert sum(sol.objective_terms.values()) == pytest.approx(sol.objective, rel=1e-12)
    assert set(sol.objective_terms) == {"time", "effort"}
    again = run.solve(warm=sol)
    assert again.success and again.iterations <= 5
    assert again.objective == pytest.approx(sol.objective, rel=1e-8)


def test_failed_solve_is_sealed():
    run, sol = solve(**{"solver.max_iterations": 2})
    assert not sol.success and sol.sealed
    with pytest.raises(RuntimeError, match="sealed"):
        sol.states  # noqa: B018
    assert sol.unseal().states.shape[0] == 2


@pytest.mark.parametrize("derivatives", ["whole", "per_point"])
def test_compiled_nlp_solves_like_the_interpreted_one_and_is_cached(tmp_path, monkeypatch, derivatives):
    """solver.compile: the NLP's functions as C, compiled once: the same iterates (to rounding)
    as the interpreted NLP; a second build of the same NLP loads the cached libraries. With
    whole derivatives the library is the whole NLP's, so another mesh compiles its own; with
    per_point the libraries are the per-point Jacobians and Hessians, which every mesh shares."""
    monkeypatch.setenv("SINEW_CACHE_DIR", str(tmp_path))
    pattern = "nlp_*.so" if derivatives == "whole" else "point_*.so"
    _, plain = solve(**{"mesh.intervals": 20, "solver.derivatives": derivatives})
    _, first = solve(**{"mesh.intervals": 20, "solver.compile": True, "solver.derivatives": derivatives})
    assert first.success and plain.success
    assert first.objective == pytest.approx(plain.objective, rel=1e-8)
    assert abs(first.iterations - plain.iterations) <= 1
    assert np.abs(first.get("/q/theta") - plain.get("/q/theta")).max() < 1e-6
    libs = sorted(tmp_path.glob(pattern))
    assert len(libs) == (1 if derivatives == "whole" else 2 * 3)  # per point: dynamics, residual, effort
    stamps = [lib.stat().st_mtime_ns for lib in libs]
    _, again = solve(**{"mesh.intervals": 20, "solver.compile": True, "solver.derivatives": derivatives})
    assert again.objective == first.objective and again.iterations == first.iterations
    assert sorted(tmp_path.glob(pattern)) == libs and [lib.stat().st_mtime_ns for lib in libs] == stamps
    solve(**{"mesh.intervals": 21, "solver.compile": True, "solver.derivatives": derivatives})
    assert len(list(tmp_path.glob(pattern))) == len(libs) + (derivatives == "whole")
    assert not [p for p in tmp_path.iterdir() if p.is_dir()]  # no temporary build directory left


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="reads the Linux process memory map")
def test_linear_solver_blas_runs_on_one_thread():
    """Ipopt's MUMPS uses CasADi's bundled OpenBLAS; sinew sets it to one thread so that iterates
    do not depend on the machine's core count. Checked in a fresh process started with two BLAS
    threads: after building a solver and solving, the OpenBLAS instance that MUMPS loaded (the
    one in the process's memory map) runs on one thread."""
    import os
    import subprocess
    import sys

    code = """
import casadi as ca
from ocp.solver import casadi_openblas
blas = casadi_openblas()
before = blas.openblas_get_num_threads()
from ocp.problem.spec import load_problem_spec
from ocp.run import Run
run = Run.build(load_problem_spec(%r, {"mesh.intervals": 10, "solver.print_level": 0}), print_level=0)
assert run.solve().success
loaded = sorted({l.split()[-1] for l in open("/proc/self/maps") if "casadi-tp-openblas" in l})
print(before, blas.openblas_get_num_threads(), loaded)
""" % str(SWING)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "2", "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    before, after, loaded = out.strip().split(" ", 2)
    assert (before, after) == ("2", "1")
    assert loaded == repr([str(Path(__import__("casadi").__file__).parent / "libcasadi-tp-openblas.so.0")])


def test_compile_without_a_c_compiler_is_an_input_error(tmp_path, monkeypatch):
    from ocp.errors import InputError

    monkeypatch.setenv("SINEW_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    for derivatives in ("whole", "per_point"):
        with pytest.raises(InputError, match="solver.compile.*C compiler"):
            solve(**{"solver.compile": True, "solver.derivatives": derivatives})
    assert not list(tmp_path.glob("*.so"))


def test_mesh_continuation_refines_the_coarse_optimum(tmp_path):
    """mesh.refine_from: the swing-up on 10, then 20 intervals, then the problem's 40, each from
    the previous optimum. The 40-interval optimum is the one solved directly, reached in fewer
    iterations; summary.json lists the coarse solves and each has its Ipopt log."""
    import json
    import subprocess
    import sys

    import yaml

    path = tmp_path / "swing.yaml"
    data = yaml.safe_load(SWING.read_text())
    data.update({"time": {"final": 1.2},
                 "goals": {"effort": {"type": "effort", "weight": 1.0}}})
    path.write_text(yaml.safe_dump(data))
    _, direct = solve(**{"mesh.intervals": 40})
    out = tmp_path / "results"
    r = subprocess.run([sys.executable, "-m", "ocp", "solve", path, "--out", out, "--quiet", "--set",
                        "mesh.intervals=40", "--set", "mesh.refine_from=[10, 20]"], capture_output=True, text=True, check=False,
                       cwd=ROOT)
    assert r.returncode == 0, r.stderr
    (run,) = (out / data["name"]).iterdir()
    info = json.loads((run / "summary.json").read_text())
    assert info["status"] == "success" and info["n_intervals"] == 40
    assert [s["n_intervals"] for s in info["continuation"]] == [10, 20]
    assert all(s["status"] == "success" for s in info["continuation"])
    assert (run / "ipopt_10_intervals.log").is_file() and (run / "ipopt_20_intervals.log").is_file()
    assert info["objective"] == pytest.approx(direct.objective, rel=1e-6)
    assert info["iterations"] < direct.iterations


def test_multiple_starts_keep_the_lowest_objective(tmp_path):
    """guess.starts: a pendulum from 0.6 rad up to the top (either way round, fixed time, effort
    only) has two local optima, the short way (objective 0.0591) and the long way (0.0683). From
    its own guess (towards +3.1 rad), from "other way" (towards -3.1 rad) and from a wild guess
    that needs more than the 21 iterations allowed (23): summary.json lists every start with its
    status, iterations, objective and Ipopt log; the answer is the converged start with the
    lowest objective, equal to the NLP solved from that guess alone, and ipopt.log is that
    start's log. A start changes the base guess: mappings merge, other keys replace."""
    import json
    import subprocess
    import sys

    import yaml

    data = {"name": "two_ways", "model": str(ROOT / "models/pendulum/model.yaml"),
            "dynamics": {"mode": "implicit", "actuators": {"theta": {"optimal_force": 10.0, "bounds": [-1.0, 1.0]}}},
            "time": {"initial": 0.0, "final": 2.0}, "mesh": {"intervals": 20},
            "variables": {"/q/theta": {"bounds": [-4.0, 4.0], "initial": 0.6, "final": [-3.5, 3.5]},
                          "/qdot/theta": {"bounds": [-20.0, 20.0], "initial": 0.0, "final": 0.0}},
            "constraints": {"top": {"type": "endpoint", "output": "com_position[1]", "at": "final",
                                    "bounds": [0.499, 1.0]}},
            "goals": {"effort": {"type": "effort", "weight": 1.0}},
            "solver": {"tolerance": 1e-8, "max_iterations": 21},
            "guess": {"type": "linear", "final": {"/q/theta": 3.1}, "values": {"/control/theta": 0.0},
                      "starts": {"other way": {"final": {"/q/theta": -3.1}},
                                 "wild": {"values": {"/qdot/theta": -19.0, "/control/theta": -1.0},
                                          "final": {"/q/theta": 9.0}}}}}
    path = tmp_path / "two_ways.yaml"
    path.write_text(yaml.safe_dump(data))
    spec = load_problem_spec(path)
    assert spec.guess["starts"]["other way"]["values"] == {"/control/theta": 0.0}  # merged from the base
    assert spec.guess["starts"]["wild"]["values"]["/control/theta"] == -1.0
    out = tmp_path / "results"
    r = subprocess.run([sys.executable, "-m", "ocp", "solve", path, "--out", out, "--quiet"], capture_output=True,
                       text=True, check=False, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "start 3 of 3: wild" in r.stdout
    (run,) = (out / "two_ways").iterdir()
    info = json.loads((run / "summary.json").read_text())
    starts = {s["start"]: s for s in info["starts"]}
    assert list(starts) == ["problem guess", "other way", "wild"]
    assert [s["status"] for s in starts.values()] == ["success", "success", "failed"]
    assert starts["problem guess"]["objective"] == pytest.approx(0.0591448, rel=1e-5)
    assert starts["other way"]["objective"] == pytest.approx(0.0683037, rel=1e-5)
    assert [s["chosen"] for s in starts.values()] == [True, False, False]
    assert info["objective"] == starts["problem guess"]["objective"]
    for k, s in enumerate(starts.values()):
        assert s["ipopt_log"] == f"ipopt_start_{k}.log" and (run / s["ipopt_log"]).is_file()
        text = (run / s["ipopt_log"]).read_text()   # this start's solve only, not the earlier ones
        assert text.count("EXIT:") == 1 and f"Number of Iterations....: {s['iterations']}" in text
    assert (run / "ipopt.log").read_text() == (run / "ipopt_start_0.log").read_text()
    alone = Run.build(spec, print_level=0)
    sol = alone.solve(guess=alone.default_guess(spec.guess["starts"]["other way"]))
    assert sol.objective == pytest.approx(starts["other way"]["objective"], rel=1e-9)


def test_multiple_starts_none_converged_is_a_failure(tmp_path):
    """guess.starts where no start converges (2 iterations allowed): the run is written as a
    failure (exit code 1, status failed), every start is listed as failed, and the own guess's
    result is the one written."""
    import json
    import subprocess
    import sys

    import yaml

    data = yaml.safe_load(SWING.read_text())
    data.update({"time": {"final": 1.2}, "goals": {"effort": {"type": "effort", "weight": 1.0}},
                 "mesh": {"intervals": 10}, "solver": {"max_iterations": 2},
                 "guess": {"type": "linear", "starts": {"slow": {"values": {"/control/.*": 0.5}}}}})
    path = tmp_path / "swing.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "results"
    r = subprocess.run([sys.executable, "-m", "ocp", "solve", path, "--out", out, "--quiet"], capture_output=True,
                       text=True, check=False, cwd=ROOT)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "FAILED" in r.stdout
    (run,) = (out / data["name"]).iterdir()
    info = json.loads((run / "summary.json").read_text())
    assert info["status"] == "failed"
    assert [(s["start"], s["status"], s["chosen"]) for s in info["starts"]] == [
        ("problem guess", "failed", True), ("slow", "failed", False)]
    assert info["objective"] == info["starts"][0]["objective"]


def test_objective_scale_changes_ipopts_view_not_the_answer():
    """solver.objective_scale is Ipopt's obj_scaling_factor: the same optimum (to the
    tolerance), and the objective reported unscaled."""
    _, plain = solve(**{"mesh.intervals": 20})
    run, scaled = solve(**{"mesh.intervals": 20, "solver.objective_scale": 10.0})
    assert run.solver.settings.ipopt_options()["obj_scaling_factor"] == 10.0
    assert plain.success and scaled.success
    assert scaled.objective == pytest.approx(plain.objective, rel=1e-5)
    assert sum(scaled.objective_terms.values()) == pytest.approx(scaled.objective, rel=1e-12)
    with pytest.raises(InputError, match="solver.objective_scale"):
        load_problem_spec(SWING, {**FIXED, "solver.objective_scale": 0})
