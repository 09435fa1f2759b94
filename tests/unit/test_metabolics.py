"""The Bhargava et al. (2004) metabolic rate output against OpenSim 4.6's
Bhargava2004SmoothedMuscleMetabolics on the 2D_gait model (rigid tendons), at states with
shortening and lengthening fibres, low and high excitations."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from opensim_oracle import needs_opensim, opensim_json
from ocp.model.metabolics import Bhargava2004
from ocp.model.paths import MusclePaths
from ocp.problem.phases import load_spec
from ocp.problem.problem import build_problem

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models/opensim/2D_gait.osim"

#: the OpenSim side (a string constant, so tests/unit/test_opensim_reference.py checks the store against it)
OPENSIM_METABOLICS = r'''
import json, sys
import opensim as osim
req = json.load(sys.stdin)
model = osim.Model(req["model"])
def muscle(name):  # 2D_gait.osim keeps its muscles in the model's components, not its ForceSet
    return osim.DeGrooteFregly2016Muscle.safeDownCast(model.updComponent(name))
for name in req["muscles"]:
    muscle(name).set_ignore_tendon_compliance(True)
met = osim.Bhargava2004SmoothedMuscleMetabolics()
met.setName("metabolics")
met.set_use_smoothing(True)
for name in req["muscles"]:
    met.addMuscle(name, muscle(name))
model.addComponent(met)
model.finalizeConnections()
state = model.initSystem()
coords = model.getCoordinateSet()
out = []
for st in req["states"]:
    for name, value in st["q"].items():
        coords.get(name).setValue(state, value, False)
    for name, value in st["qdot"].items():
        coords.get(name).setSpeedValue(state, value)
    for name, value in st["activation"].items():
        muscle(name).setActivation(state, value)
    model.realizeVelocity(state)
    controls = model.updControls(state)
    for name, value in st["excitation"].items():
        muscle(name).setControls(osim.Vector(1, value), controls)
    model.setControls(state, controls)
    model.realizeDynamics(state)
    out.append({"total": met.getTotalMetabolicRate(state), "activation": met.getTotalActivationRate(state),
                "maintenance": met.getTotalMaintenanceRate(state), "shortening": met.getTotalShorteningRate(state),
                "mechanical_work": met.getTotalMechanicalWorkRate(state),
                "fiber_velocity": {n: muscle(n).getFiberVelocity(state)
                                   for n in req["muscles"]}})
print("@@JSON@@" + json.dumps(out))
'''


def _states(model, n: int = 4) -> list[dict]:
    """Poses inside the coordinate ranges and outside the conditional path points' gate bands,
    speeds of walking magnitude, mixed activations."""
    rng = np.random.default_rng(7)
    sk = model.skeleton
    switches = MusclePaths(sk).switches
    out = []
    while len(out) < n:
        q = {c.name: float(rng.uniform(c.range[0] + 0.25 * (c.range[1] - c.range[0]),
                                       c.range[1] - 0.25 * (c.range[1] - c.range[0]))) for c in sk.coordinates}
        q["pelvis_ty"], q["pelvis_tx"] = 0.95, 0.1
        if any(abs(q[s.coordinate] - s.centre) < s.half_width for s in switches):
            continue  # inside a ConditionalPathPoint's gate band sinew's path differs from OpenSim's
        qd = {c.name: float(rng.uniform(-3.0, 3.0)) for c in sk.coordinates}
        names = model.muscles.names
        out.append({"q": q, "qdot": qd, "activation": {m: float(rng.uniform(0.02, 0.95)) for m in names},
                    "excitation": {m: float(rng.uniform(0.01, 1.0)) for m in names}})
    return out


@needs_opensim
def test_metabolic_rate_equals_opensim_bhargava2004_smoothed():
    spec = load_spec(ROOT / "problems/gait/predict_2d.yaml")
    model = build_problem(spec).model
    states = _states(model)
    answer = opensim_json(OPENSIM_METABOLICS, {"model": str(MODEL), "muscles": list(model.muscles.names),
                                               "states": states})
    xn, un = list(model.state_names), list(model.control_names)
    total, per = model.output("metabolic_rate"), model.output("muscle_metabolic_rates")
    parts = {k: model.output(f"muscle/{m}/fiber_velocity") for k, m in enumerate(model.muscles.names)}
    bh = Bhargava2004()
    for st, ref in zip(states, answer):
        x = np.zeros(len(xn))
        for name, value in st["q"].items():
            x[xn.index(f"/q/{name}")] = value
        for name, value in st["qdot"].items():
            x[xn.index(f"/qdot/{name}")] = value
        for name, value in st["activation"].items():
            x[xn.index(f"/muscle/{name}/activation")] = value
        u = np.zeros(len(un))
        for name, value in st["excitation"].items():
            u[un.index(f"/control/{name}/excitation")] = value
        z = np.zeros(len(model.algebraic_names))
        for k, m in enumerate(model.muscles.names):  # the same fibre kinematics
            assert float(parts[k](x, z, u, [])) == pytest.approx(ref["fiber_velocity"][m], rel=1e-9, abs=1e-12)
        rates = np.array(per(x, z, u, [])).ravel()
        assert float(total(x, z, u, [])) == pytest.approx(rates.sum() + bh.basal_rate(model.skeleton.spec.total_mass),
                                                          rel=1e-12)
        assert float(total(x, z, u, [])) == pytest.approx(ref["total"], rel=1e-9)
        for part in ("activation", "maintenance", "shortening", "mechanical_work"):
            mine = float(model.output(f"metabolic_rate/{part}")(x, z, u, []))
            assert mine == pytest.approx(ref[part], rel=1e-9, abs=1e-9), part
    # the states exercise both signs of fibre velocity and of mechanical power
    velocities = [v for ref in answer for v in ref["fiber_velocity"].values()]
    assert min(velocities) < -0.05 < 0.05 < max(velocities)
    assert min(ref["mechanical_work"] for ref in answer) != max(ref["mechanical_work"] for ref in answer)
