"""Static optimisation (``kind: static``, ``sinew static``) on the shipped walk: joint-moment
equilibrium at every frame, the min/max criterion against p = 2, and bad input (exit 2 naming
the file and key)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from ocp.cli import main
from opensim_oracle import needs_opensim, opensim_json
from ocp.static import build_static, load_static_spec, solve_static

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT / "problems/stress/walk_static.yaml"
DATA = ROOT / "models/opensim/data"


@pytest.fixture(scope="module")
def solutions():
    out = {}
    for key, overrides in {"p2": {}, "physiology": {"static.physiology": True},
                           "minmax": {"static.criterion": "minmax"},
                           "stress3": {"static.quantity": "stress", "static.exponent": 3, "static.physiology": True}
                           }.items():
        sol = solve_static(build_static(load_static_spec(WALK, overrides)))
        assert sol.success, (key, sol.status)
        out[key] = sol
    return out


@pytest.mark.parametrize("key", ["p2", "physiology", "minmax", "stress3"])
def test_joint_moment_equilibrium_at_every_frame(solutions, key):
    sol = solutions[key]
    assert sol.problem.n_frames > 50
    assert sol.equilibrium_error().max() < 1e-8
    lo, hi = sol.problem.settings.activation_bounds
    assert sol.activations.min() >= lo - 1e-9 and sol.activations.max() <= hi + 1e-9


def test_muscles_carry_the_joint_moments(solutions):
    """Reserves of optimal force 1 are expensive, so the muscles carry the leg joints' moments:
    the reserves there stay below 1 % of the inverse-dynamics moments."""
    sol = solutions["p2"]
    pb = sol.problem
    legs = [j for j, (c, _) in enumerate(pb.reserves) if not c.startswith(("pelvis", "lumbar"))]
    index = {c: i for i, c in enumerate(pb.skeleton.coordinate_names)}
    for j in legs:
        c = pb.reserves[j][0]
        rms_tau = np.sqrt(np.mean(pb.data.tau[:, index[c]] ** 2))
        assert np.sqrt(np.mean(sol.reserve_torques[:, j] ** 2)) < 0.01 * rms_tau, c


def test_minmax_lowers_the_largest_activation(solutions):
    """Per frame, the min/max criterion's largest activation is at most that of p = 2 (same
    reserves' share aside, which both keep near zero on the legs)."""
    p2, mm = solutions["p2"], solutions["minmax"]
    assert np.all(mm.activations.max(axis=1) <= p2.activations.max(axis=1) + 1e-6)
    assert np.mean(mm.activations.max(axis=1)) < np.mean(p2.activations.max(axis=1))


def test_static_cli_writes_a_run_directory(tmp_path):
    assert main(["static", str(WALK), "--out", str(tmp_path)]) == 0
    run = next((tmp_path / "walk_static").iterdir())
    import json

    info = json.loads((run / "summary.json").read_text())
    assert info["success"] and info["kind"] == "static" and info["metrics"]["max_equilibrium_error"] < 1e-8
    assert info["wall_time_s"] > 0
    from ocp.io.sto import read_sto

    t, cols, _ = read_sto(run / "activations.sto")
    assert "/forceset/soleus_r/activation" in cols and len(t) == info["n_frames"]
    assert (run / "figures" / "activations.png").is_file()


def _write(tmp_path, data, name="p.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def _base():
    data = yaml.safe_load(WALK.read_text())
    data["model"] = str(ROOT / "models/opensim/gait10dof18musc.osim")
    data["motion"] = {"coordinates": str(DATA / "subject01_walk_IK.mot"), "lowpass_hz": 6, "time": [0.6, 1.9],
                      "external_loads": str(DATA / "subject01_walk_grf.xml")}
    return data


def test_bad_input_exits_2_naming_file_and_key(tmp_path, capsys):
    # kinematics without some model coordinates
    lines = (DATA / "subject01_walk_IK.mot").read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    labels = lines[end + 1].split("\t")
    drop = [labels.index("knee_angle_r"), labels.index("lumbar_extension")]
    keep = lambda row: "\t".join(x for i, x in enumerate(row.split("\t")) if i not in drop)  # noqa: E731
    (tmp_path / "ik.mot").write_text("\n".join(lines[:end + 1] + [keep(l) for l in lines[end + 1:]]) + "\n")
    cases = []
    data = _base()
    data["motion"]["coordinates"] = str(tmp_path / "ik.mot")
    cases.append((data, "motion.coordinates", "no column for the model coordinates knee_angle_r, lumbar_extension"))
    # a load on a body the model lacks
    xml = (DATA / "subject01_walk_grf.xml").read_text().replace("<applied_to_body>calcn_r", "<applied_to_body>calcn_rr")
    (tmp_path / "grf.xml").write_text(xml.replace("subject01_walk_grf.mot", str(DATA / "subject01_walk_grf.mot")))
    data = _base()
    data["motion"]["external_loads"] = str(tmp_path / "grf.xml")
    cases.append((data, "applied_to_body", "no body 'calcn_rr' in the model; did you mean 'calcn_r'"))
    # time ranges that do not overlap
    data = _base()
    data["motion"]["time"] = [3.0, 4.0]
    cases.append((data, "motion.coordinates", "time window [3, 4] s is not inside the table's"))
    # a cut-off above the Nyquist frequency
    data = _base()
    data["motion"]["lowpass_hz"] = 500
    cases.append((data, "motion.coordinates", "cut-off 500 Hz is not below the Nyquist frequency"))
    # unknown key and a reserve matching nothing
    data = _base()
    data["static"]["exponnent"] = 2
    cases.append((data, "static.exponnent", "did you mean 'exponent'"))
    data = _base()
    data["reserves"] = {"hipflex.*": 1.0}
    cases.append((data, "reserves.hipflex.*", "matches no coordinate"))
    data = _base()
    data["motion"]["solution"] = str(tmp_path)
    cases.append((data, "motion", "either as coordinates (a .mot/.sto table) or as solution"))
    data = _base()
    del data["motion"]["coordinates"], data["motion"]["lowpass_hz"]
    data["motion"]["solution"] = str(tmp_path)
    cases.append((data, "motion.solution", "not a run directory (no solution.npz)"))
    for k, (data, key, message) in enumerate(cases):
        path = _write(tmp_path, data, f"bad{k}.yaml")
        assert main(["static", str(path), "--out", str(tmp_path / "out")]) == 2, key
        err = capsys.readouterr().err
        assert str(path) in err and key in err and message in err, err
        assert "Traceback" not in err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("summary.json"))


def test_external_loads_outside_the_motion_window(tmp_path, capsys):
    """Loads that end before the motion's window: an input error naming the loads file."""
    lines = (DATA / "subject01_walk_grf.mot").read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    short = [l for l in lines[end + 2:] if l.strip() and float(l.split()[0]) <= 1.0]
    (tmp_path / "grf.mot").write_text("\n".join(lines[:end + 2] + short) + "\n")
    (tmp_path / "grf.xml").write_text((DATA / "subject01_walk_grf.xml").read_text().replace("subject01_walk_grf.mot",
                                                                                           "grf.mot"))
    data = _base()
    data["motion"]["external_loads"] = str(tmp_path / "grf.xml")
    path = _write(tmp_path, data)
    assert main(["static", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "motion.external_loads" in err and "the external loads cover [0, 1] s" in err, err


# ---------------------------------------------------------------------------------------------
# OpenSim 4.6's StaticOptimization on the same set-up (bench/opensim_static.py, in a subprocess)
# ---------------------------------------------------------------------------------------------
#: the OpenSim side (a string constant, so tests/unit/test_opensim_reference.py checks the store against it)
OPENSIM_SCRIPT = (ROOT / "bench/opensim_static.py").read_text()
OPENSIM_TOLERANCE = 1e-5  # OpenSim's convergence criterion; at 1e-8 its optimizer reports no
#                           solution at every frame and stops further from the optimum


def _opensim_request(physiology: bool) -> dict:
    return {"model": str(ROOT / "models/opensim/gait10dof18musc.osim"),
            "coordinates": str(DATA / "subject01_walk_IK.mot"),
            "external_loads": str(DATA / "subject01_walk_grf.xml"), "lowpass_hz": 6.0, "time": [0.6, 1.9],
            "physiology": physiology, "tolerance": OPENSIM_TOLERANCE, "reserve_optimal_force": 1.0}


@pytest.fixture(scope="module")
def opensim_so():
    return opensim_json(OPENSIM_SCRIPT, _opensim_request(False), timeout=600)


def _opensim_kinematics(answer, names):
    from ocp.model.kinematics import Kinematics

    cols = {k: np.column_stack([answer["kinematics"][c][k] for c in names]) for k in ("q", "u", "udot")}
    return Kinematics(np.array(answer["time"]), tuple(names), cols["q"], cols["u"], cols["udot"])


@needs_opensim
def test_kinematics_pipeline_matches_opensim(opensim_so):
    """sinew's padding, filter and splines against the q, u, u̇ OpenSim's StaticOptimization used.
    OpenSim resamples the table (its time stamps, printed to 8 digits, are not uniform to
    machine precision), so its frames sit ~1e-6 s off the rows and its values differ slightly."""
    pb = build_static(load_static_spec(WALK))
    osim = _opensim_kinematics(opensim_so, pb.skeleton.coordinate_names)
    assert osim.n_frames == pb.n_frames
    assert np.abs(osim.time - pb.data.time).max() < 1e-5
    assert np.abs(osim.q - pb.data.q).max() < 2e-5            # rad or m; measured 9e-6
    assert np.abs(osim.qdot - pb.data.qdot).max() < 3e-4      # measured 1.3e-4
    assert np.abs(osim.qddot - pb.data.qddot).max() < 5e-3    # measured 2.4e-3 (rms of q̈: ~5 rad/s²)


@needs_opensim
def test_static_optimisation_matches_opensim_without_physiology(opensim_so):
    """use_muscle_physiology = false, exponent 2, reserves of optimal force 1 on every coordinate,
    minimum activation 0.01: with OpenSim's own processed kinematics the activations agree to
    1e-3 RMS per muscle (the issue's bound). OpenSim meets the equilibrium only to ~1e-5..1e-4
    (its log: "could not find a solution" at about half the frames), sinew to 1e-8."""
    spec = load_static_spec(WALK)
    names = build_static(spec).skeleton.coordinate_names
    pb = build_static(spec, kinematics=_opensim_kinematics(opensim_so, names))
    sol = solve_static(pb)
    assert sol.success and sol.equilibrium_error().max() < 1e-8
    A = np.column_stack([opensim_so["activations"][m] for m in pb.muscle_names])
    E = np.column_stack([opensim_so["activations"][f"reserve_{c}"] for c, _ in pb.reserves])
    rms = np.sqrt(np.mean((sol.activations - A) ** 2, axis=0))
    assert rms.max() < 1e-3, dict(zip(pb.muscle_names, rms))
    assert np.sqrt(np.mean((sol.reserve_controls - E) ** 2, axis=0)).max() < 1e-2  # pelvis residuals (N)
    own = solve_static(build_static(spec))  # sinew's own kinematics pipeline
    assert np.sqrt(np.mean((own.activations - A) ** 2, axis=0)).max() < 1e-3


@needs_opensim
def test_static_optimisation_against_opensim_with_physiology():
    """use_muscle_physiology = true: OpenSim's force per activation is the Millard curves'
    F0·fl·fv·cos α and it leaves passive fibre force out; sinew's are De Groote's curves. With
    passive force left out as well (static.passive: false) the activations differ by at most
    0.025 RMS per muscle (measured; the curve families); with it, by up to 0.19 (bifemsh, gastroc:
    muscles working at long fibre lengths, where passive force carries part of the moment)."""
    answer = opensim_json(OPENSIM_SCRIPT, _opensim_request(True), timeout=600)
    spec = load_static_spec(WALK, {"static.physiology": True, "static.passive": False})
    names = build_static(spec).skeleton.coordinate_names
    kin = _opensim_kinematics(answer, names)
    pb = build_static(spec, kinematics=kin)
    sol = solve_static(pb)
    assert sol.success and sol.equilibrium_error().max() < 1e-8
    A = np.column_stack([answer["activations"][m] for m in pb.muscle_names])
    rms = np.sqrt(np.mean((sol.activations - A) ** 2, axis=0))
    assert rms.max() < 0.04, dict(zip(pb.muscle_names, rms))
    with_passive = solve_static(build_static(load_static_spec(WALK, {"static.physiology": True}), kinematics=kin))
    assert np.sqrt(np.mean((with_passive.activations - A) ** 2, axis=0)).max() > 0.1  # the passive force matters


def test_static_optimisation_of_a_dynamic_optimum_approaches_it_as_activation_dynamics_vanish(tmp_path):
    """Anderson & Pandy's test on the muscle pendulum (rigid tendons, min ∫Σe² dt): static
    optimisation (min Σa², force–length–velocity on) on the dynamic optimum's own motion
    (``motion.solution``) recovers its activations, ever closer as the activation and
    deactivation time constants shrink (e → a). The initial activation is a free state that
    costs nothing, so the optimum starts at full activation; the frames start at the first
    midpoint (t = 0.0125 s)."""
    model = str(ROOT / "tests/data/models/muscle_pendulum.osim")
    diff = {}
    for tau in (0.01, 0.003, 0.001):
        dynamic = {"name": "swing", "model": model, "dynamics": {"muscles": {"tendon": "rigid"}},
                   "time": {"final": 1.0}, "mesh": {"intervals": 20},
                   "variables": {"/q/theta": {"initial": 0.0, "final": 0.8},
                                 "/qdot/theta": {"bounds": [-20, 20], "initial": 0.0, "final": 0.0}},
                   "goals": {"effort": {"type": "effort"}}, "solver": {"print_level": 0, "tolerance": 1e-10},
                   "parameters": {"ta": {"target": "muscle/*/activation_time_constant", "value": tau},
                                  "td": {"target": "muscle/*/deactivation_time_constant", "value": tau}}}
        assert main(["solve", str(_write(tmp_path, dynamic, "dynamic.yaml")), "--out", str(tmp_path / "runs"),
                     "--quiet"]) == 0
        run = sorted((tmp_path / "runs" / "swing").iterdir())[-1]
        static = {"kind": "static", "name": "static", "model": model,
                  "motion": {"solution": str(run), "time": [0.01, 1.0]}, "static": {"physiology": True}}
        sol = solve_static(build_static(load_static_spec(_write(tmp_path, static, "static.yaml"))))
        assert sol.success and sol.equilibrium_error().max() < 1e-8
        pb = sol.problem
        assert pb.n_frames == 40 and pb.reference_activations is not None
        diff[tau] = np.sqrt(np.mean((sol.activations - pb.reference_activations) ** 2, axis=0))
    assert np.all(diff[0.003] < diff[0.01]) and np.all(diff[0.001] < diff[0.003])
    assert np.all(diff[0.001] < 1e-3) and np.all(diff[0.01] / diff[0.001] > 2.5)  # measured 10× and 2.8×


def test_compare_writes_the_static_vs_dynamic_report(tmp_path, capsys):
    """``sinew compare``: the dynamic problem solved, static optimisation on its motion, and a
    report; again with --dynamic-run (no second dynamic solve); a typo in the static keys is
    an input error before any solve."""
    import json

    model = str(ROOT / "tests/data/models/muscle_pendulum.osim")
    dynamic = {"name": "swing", "model": model, "dynamics": {"muscles": {"tendon": "rigid"}},
               "time": {"final": 1.0}, "mesh": {"intervals": 20},
               "variables": {"/q/theta": {"initial": 0.0, "final": 0.8},
                             "/qdot/theta": {"bounds": [-20, 20], "initial": 0.0, "final": 0.0}},
               "goals": {"effort": {"type": "effort"}}, "solver": {"print_level": 0, "tolerance": 1e-8}}
    _write(tmp_path, dynamic, "swing.yaml")
    compare = {"kind": "compare", "name": "cmp", "dynamic": "swing.yaml",
               "static": {"static": {"physiology": True}, "reserves": {"theta": 1.0}, "time": [0.01, 1.0]}}
    path = _write(tmp_path, compare, "cmp.yaml")
    assert main(["check", str(path)]) == 0  # `sinew check` of a compare file (a NameError once)
    assert "then static optimisation on its motion; valid" in capsys.readouterr().out
    assert main(["compare", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    run = next((tmp_path / "out" / "cmp").iterdir())
    info = json.loads((run / "summary.json").read_text())
    assert info["kind"] == "compare" and info["success"] and info["static"]["max_equilibrium_error"] < 1e-8
    assert set(info["per_muscle"]) == {"flexor", "extensor"}
    # rigid tendons, the model's activation time constants: close, not equal
    assert 0 < info["largest_rms_force_difference"]["rms_force_difference"] < 0.05
    assert (run / "report.md").is_file() and (run / "figures" / "forces.png").is_file()
    assert main(["report", str(run)]) == 0  # the page of a comparison: its per-muscle table
    page = (run / "report.html").read_text()
    assert "sinew compare: cmp" in page and "<h3>per_muscle</h3>" in page and "rms_force_difference" in page
    assert "<td>flexor</td>" in page and 'src="data:image/png' in page
    assert main(["compare", str(path), "--out", str(tmp_path / "out2"), "--dynamic-run", info["dynamic_run"]]) == 0
    assert not (tmp_path / "out2" / "swing").exists()  # no second dynamic solve
    compare["static"]["static"]["exponnent"] = 2
    bad = _write(tmp_path, compare, "bad.yaml")
    capsys.readouterr()
    assert main(["compare", str(bad), "--out", str(tmp_path / "out3")]) == 2
    err = capsys.readouterr().err
    assert "static.exponnent" in err and "did you mean 'exponent'" in err
    assert not (tmp_path / "out3").exists()


def test_muscle_redundancy_approaches_static_optimisation_as_activation_dynamics_vanish(tmp_path):
    """MocoInverse's problem (``dynamics.motion``, the walk prescribed, its ground reactions,
    rigid tendons, reserves, min ∫Σe² + Σr²) against static optimisation (p = 2, physiology on)
    at the same grid times: as the activation time constants shrink the activations converge.
    Backward Euler (Radau degree 1): trapezoidal collocation rings for time constants far below
    the mesh interval (measured: it moves away, 0.008 → 0.13)."""
    base = yaml.safe_load((ROOT / "problems/stress/walk_inverse.yaml").read_text())
    base["model"] = str(ROOT / "models/opensim/gait10dof18musc.osim")
    base["dynamics"]["motion"]["coordinates"] = str(DATA / "subject01_walk_IK.mot")
    base["dynamics"]["external_loads"] = str(DATA / "subject01_walk_grf.xml")
    base.update(time={"initial": 0.6, "final": 1.0}, mesh={"intervals": 20, "scheme": "radau", "degree": 1},
                solver={"tolerance": 1e-8, "constraint_tolerance": 1e-8, "print_level": 0})
    static = load_static_spec(WALK, {"static.physiology": True})
    worst = {}
    for tau in (0.01, 0.003, 0.001):
        base["parameters"] = {"ta": {"target": "muscle/*/activation_time_constant", "value": tau},
                              "td": {"target": "muscle/*/deactivation_time_constant", "value": tau}}
        from ocp.problem.spec import load_problem_spec
        from ocp.run import Run

        run = Run.build(load_problem_spec(_write(tmp_path, base, "inverse.yaml")), print_level=0)
        sol = run.solve()
        assert sol.success, sol.status
        kin = run.problem.model.skeleton_component.kinematics_at(sol.time)
        so = solve_static(build_static(static, kinematics=kin))
        assert so.success
        A = np.column_stack([sol.get(f"/muscle/{m}/activation") for m in so.problem.muscle_names])
        worst[tau] = np.sqrt(np.mean((A[1:] - so.activations[1:]) ** 2, axis=0)).max()  # Radau repeats point 0
    assert worst[0.01] > worst[0.003] > worst[0.001]
    assert worst[0.001] < 0.01 and worst[0.01] / worst[0.001] > 5  # measured 0.061, 0.019, 0.0069


def test_prescribed_motion_inputs_and_errors(tmp_path):
    """The clock runs over the grid; the external-load component gives the readers' wrenches;
    a free final time, a time span outside the motion, and explicit mode are input errors."""
    from ocp.errors import InputError
    from ocp.model.external_loads import read_external_loads
    from ocp.problem.problem import build_problem
    from ocp.problem.spec import load_problem_spec

    base = yaml.safe_load((ROOT / "problems/stress/walk_inverse.yaml").read_text())
    base["model"] = str(ROOT / "models/opensim/gait10dof18musc.osim")
    base["dynamics"]["motion"]["coordinates"] = str(DATA / "subject01_walk_IK.mot")
    base["dynamics"]["external_loads"] = str(DATA / "subject01_walk_grf.xml")
    model = build_problem(load_problem_spec(_write(tmp_path, base, "p.yaml"))).model
    assert "/time" in model.state_names and not any(n.startswith("/q/") for n in model.state_names)
    sk = model.skeleton
    loads = read_external_loads(DATA / "subject01_walk_grf.xml", sk)
    for time in (0.7, 1.23):  # wrench of the component at (t, q) against the reader's
        q = model.skeleton_component.kinematics_at([time]).q
        x = np.zeros(len(model.state_names))
        x[model.state_names.index("/time")] = time
        z, u = np.zeros(len(model.algebraic_names)), np.zeros(len(model.control_names))
        ref = loads.wrenches(sk, np.array([time]), q)[0]
        got = np.array(model.output("external_load/right/force")(x, z, u, [])).ravel()
        np.testing.assert_allclose(got, ref[:3, sk.body_names.index("calcn_r")], rtol=1e-12, atol=1e-9)
    cases = [({"time": {"initial": 0.6, "final": [1.0, 1.2]}}, "time.final", "the final time must be fixed"),
             ({"time": {"initial": 0.0, "final": 3.0}}, "dynamics.motion.coordinates", "the motion covers"),
             ({"dynamics": {**base["dynamics"], "mode": "explicit"}}, "dynamics.mode", "prescribed motion is implicit")]
    for k, (change, key, message) in enumerate(cases):
        path = _write(tmp_path, {**base, **change}, f"bad{k}.yaml")
        with pytest.raises(InputError, match=message) as info:
            build_problem(load_problem_spec(path))
        assert key in str(info.value) and str(path) in str(info.value)


def test_dynamic_stress_minimisation_tracks_the_walk_and_agrees_with_static(tmp_path):
    """walk_stress_dynamic.yaml on 0.6–1.2 s (30 intervals): min ∫Σ(F/F0)² + reserves with full
    dynamics, tracking the IK under the measured loads, from the IK table (cut to the window,
    speeds its derivatives, the clock its time). It tracks to < 0.5° RMS, and static optimisation
    on its motion with the same loads (walk_static_vs_dynamic.yaml's settings) gives the same
    muscle forces to 0.03 of F0 RMS."""
    import json

    from ocp.guess import from_table
    from ocp.model.kinematics import read_kinematics
    from ocp.problem.spec import load_problem_spec
    from ocp.run import Run
    from ocp.trajectory import Trajectory

    data = yaml.safe_load((ROOT / "problems/stress/walk_stress_dynamic.yaml").read_text())
    data["model"] = str(ROOT / "models/opensim/gait10dof18musc.osim")
    data["dynamics"]["external_loads"] = str(DATA / "subject01_walk_grf.xml")
    data["goals"]["track"]["file"] = str(DATA / "subject01_walk_IK.mot")
    data["guess"]["file"] = str(DATA / "subject01_walk_IK.mot")
    data.update(time={"initial": 0.6, "final": 1.2}, mesh={"intervals": 30, "scheme": "trapezoidal"})
    path = _write(tmp_path, data, "dynamic.yaml")
    run = Run.build(load_problem_spec(path), print_level=0)
    guess = from_table(run.problem, run.nlp, DATA / "subject01_walk_IK.mot")
    assert guess.time[0] == 0.6 and guess.time[-1] == 1.2
    np.testing.assert_allclose(guess.get("/time"), guess.time)
    assert np.abs(guess.get("/qdot/knee_angle_r")).max() > 1.0  # speeds from the coordinates, not zeros
    assert main(["solve", str(path), "--out", str(tmp_path / "runs"), "--quiet"]) == 0
    dynamic_run = next((tmp_path / "runs" / "walk_stress_dynamic").iterdir())
    sol = Trajectory.from_npz(dynamic_run / "solution.npz")
    kin = read_kinematics(DATA / "subject01_walk_IK.mot", run.problem.model.skeleton, lowpass_hz=6)
    for c in ("hip_flexion_r", "knee_angle_r", "ankle_angle_l"):
        ref = np.interp(sol.time, kin.time, kin.q[:, kin.coordinate_names.index(c)])
        assert np.sqrt(np.mean((sol.get(f"/q/{c}") - ref) ** 2)) < np.deg2rad(0.5), c
    compare = yaml.safe_load((ROOT / "problems/stress/walk_static_vs_dynamic.yaml").read_text())
    compare["dynamic"] = str(path)
    cpath = _write(tmp_path, compare, "compare.yaml")
    assert main(["compare", str(cpath), "--out", str(tmp_path / "cmp"), "--dynamic-run", str(dynamic_run)]) == 0
    info = json.loads(next((tmp_path / "cmp" / "walk_static_vs_dynamic").iterdir()).joinpath("summary.json")
                      .read_text())
    assert info["largest_rms_force_difference"]["rms_force_difference"] < 0.03  # full window measured 0.0094
    # the comparison's joint contact forces from the dynamic muscle forces are the dynamic
    # model's own joint-reaction outputs along its solution
    from ocp.analysis.metrics import output_along
    from ocp.static.compare import joint_contact_forces, load_compare_spec, static_spec_for

    cspec = load_compare_spec(cpath)
    so = solve_static(build_static(static_spec_for(cspec, data["model"], dynamic_run, True,
                                                   data["dynamics"]["external_loads"])))
    contact = joint_contact_forces(so)
    weight = run.problem.model.skeleton.spec.total_mass * 9.80665
    for j in ("hip_r", "knee_l"):
        own = np.linalg.norm(output_along(run, sol, f"joint_reaction/{j}/force"), axis=0) / weight
        np.testing.assert_allclose(contact[j]["dynamic"], own, rtol=1e-6, atol=1e-6)
        assert own.max() > 1.5  # body weights: a loaded joint
