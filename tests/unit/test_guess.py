"""Automatic guesses: feet on the ground (ground_contact) and consistent speeds."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from ocp.errors import InputError
from ocp.problem.spec import load_problem_spec
from ocp.run import Run

ROOT = Path(__file__).resolve().parents[2]


def test_jump_guess_keeps_the_feet_on_the_ground_and_speeds_consistent():
    spec = load_problem_spec(ROOT / "problems/jump/squat_jump_2d.yaml", {"mesh.intervals": 6, "mesh.refine_from": []})
    run = Run.build(spec, print_level=0)
    g = run.default_guess()
    sk = run.problem.model.skeleton
    opts = spec.guess["ground_contact"]
    assert g.time[-1] == spec.guess["final_time"]
    q = np.array([g.get(f"/q/{c}") for c in sk.coordinate_names])
    lows = np.array([[float(sk.frame_position(s.name)(q[:, k])[1]) - s.parameters["radius"]
                      for s in sk.spec.contact_spheres] for k in range(q.shape[1])])
    np.testing.assert_allclose(lows.min(axis=1), -opts["penetration"], atol=1e-12)
    anchor = [float(sk.frame_position(opts["anchor"])(q[:, k])[0]) for k in range(q.shape[1])]
    np.testing.assert_allclose(anchor, anchor[0], atol=1e-12)
    np.testing.assert_allclose(g.get("/q/knee_angle_r")[-1], spec.guess["final"]["/q/knee_angle_.*"])
    np.testing.assert_allclose(g.get("/qdot/knee_angle_r"), np.gradient(g.get("/q/knee_angle_r"), g.time))
    np.testing.assert_allclose(g.get("/qddot/pelvis_ty"), np.gradient(g.get("/qdot/pelvis_ty"), g.time))
    assert np.all(g.get("/muscle/vasti_r/activation") == spec.guess["values"]["/muscle/.*/activation"])


def test_guess_initial_values_start_the_linear_guess_without_constraining_it():
    """``guess.initial`` sets where a state's guess starts (``final`` where it ends); the NLP's
    bounds are those of the problem without it."""
    over = {"mesh.intervals": 6, "mesh.refine_from": [], "guess.starts": {},
            "guess.initial": {"/q/hip_flexion_r": 0.4, "/q/hip_flexion_l": -0.1},
            "guess.final": {"/q/hip_flexion_r": -0.1, "/q/hip_flexion_l": 0.4}}
    spec = load_problem_spec(ROOT / "problems/gait/predict_2d.yaml", {**over, "guess.type": "linear"})
    run = Run.build(spec, print_level=0)
    g = run.default_guess()
    s = (g.time - g.time[0]) / (g.time[-1] - g.time[0])
    np.testing.assert_allclose(g.get("/q/hip_flexion_r"), 0.4 - 0.5 * s, atol=1e-12)
    np.testing.assert_allclose(g.get("/q/hip_flexion_l"), -0.1 + 0.5 * s, atol=1e-12)
    plain = Run.build(load_problem_spec(ROOT / "problems/gait/predict_2d.yaml", {"mesh.intervals": 6}), print_level=0)
    np.testing.assert_array_equal(run.nlp.lbw, plain.nlp.lbw)
    np.testing.assert_array_equal(run.nlp.ubw, plain.nlp.ubw)


def test_guess_via_points_make_the_state_guess_piecewise_linear():
    """``guess.via``: a state's guess goes linearly from its initial value through each via value
    (at its fraction of the guess's duration) to its final value; unnamed states stay linear."""
    over = {"mesh.intervals": 8, "mesh.refine_from": [], "guess.starts": {}, "guess.speeds": "given",
            "guess.via": [{"at": 0.25, "values": {"/q/knee_angle_.*": -1.0}},
                          {"at": 0.5, "values": {"/q/knee_angle_.*": -0.5, "/q/lumbar": -0.2}}]}
    spec = load_problem_spec(ROOT / "problems/jump/countermovement_jump_2d.yaml", over)
    run = Run.build(spec, print_level=0)
    g = run.default_guess()
    s = (g.time - g.time[0]) / (g.time[-1] - g.time[0])
    knee = np.interp(s, [0, 0.25, 0.5, 1], [0.0, -1.0, -0.5, 0.0])
    np.testing.assert_allclose(g.get("/q/knee_angle_r"), knee, atol=1e-12)
    np.testing.assert_allclose(g.get("/q/knee_angle_l"), knee, atol=1e-12)
    np.testing.assert_allclose(g.get("/q/lumbar"), np.interp(s, [0, 0.5, 1], [0.0, -0.2, 0.0]), atol=1e-12)
    ankle_final = spec.guess["final"]["/q/ankle_angle_.*"]
    ankle0 = run.problem.infos["/q/ankle_angle_r"].initial[0]  # the held start's ankle angle
    assert ankle0 != 0.0
    np.testing.assert_allclose(g.get("/q/ankle_angle_r"), ankle0 + (ankle_final - ankle0) * s, atol=1e-12)


def test_guess_via_values_of_one_state_from_several_patterns_combine():
    """Via values given for the same state through different patterns all shape its guess."""
    over = {"mesh.intervals": 8, "mesh.refine_from": [], "guess.starts": {}, "guess.speeds": "given",
            "guess.via": [{"at": 0.25, "values": {"/q/knee_angle_.*": -1.0}},
                          {"at": 0.5, "values": {"/q/knee_angle_r": -0.5}}]}
    g = Run.build(load_problem_spec(ROOT / "problems/jump/countermovement_jump_2d.yaml", over),
                  print_level=0).default_guess()
    s = (g.time - g.time[0]) / (g.time[-1] - g.time[0])
    np.testing.assert_allclose(g.get("/q/knee_angle_r"), np.interp(s, [0, 0.25, 0.5, 1], [0, -1, -0.5, 0]), atol=1e-12)
    np.testing.assert_allclose(g.get("/q/knee_angle_l"), np.interp(s, [0, 0.25, 1], [0, -1, 0]), atol=1e-12)


def test_guess_via_errors_name_the_key():
    for via, key in (({"at": 0.5}, "guess.via"), ([{"at": 1.5, "values": {}}], "guess.via[0].at"),
                     ([{"values": {}}], "guess.via[0].at"), ([{"at": 0.5, "values": {"/q/lumbar": "x"}}],
                                                             "guess.via[0].values./q/lumbar")):
        with pytest.raises(InputError, match=re.escape(key)):
            load_problem_spec(ROOT / "problems/jump/countermovement_jump_2d.yaml", {"guess.via": via})
