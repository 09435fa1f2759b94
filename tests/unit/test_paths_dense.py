"""Dense sweeps of every muscle path against OpenSim 4.6, across ConditionalPathPoint switches.

For each of the four shipped OpenSim models, every coordinate that some muscle spans is swept
over its whole range in steps of at most 0.2° (0.2 mm for a translational one) at three poses
of the others (the default pose and two random ones), and every muscle spanning it (except the
two-wrap muscles, whose OpenSim ``getLength`` is stale, see ``test_paths.py``) is compared with
OpenSim's ``getLength`` and ``computeMomentArm`` about the swept coordinate:

* outside every gate band of the muscle's conditional points (:attr:`MusclePaths.switches`):
  length and moment arm within 0.1 mm, or the muscle's row of the deviation table of
  ``docs/paths.md``, or, near a pose where OpenSim's own path jumps (the rows of the
  ``dense-exclusions`` table there), not compared within that row's band;
* inside a band: the length within ``max(1 mm, Δ/2)`` of OpenSim's (Δ the jump at the switch at
  that pose of the others) and the moment arm within 5 mm of the interval between OpenSim's
  moment arm and sinew's exact moment arm of the path on the other side of the switch (OpenSim's
  own moment arm jumps by ``|r_on - r_off|`` there, so no continuous path can stay within 5 mm
  of both sides); a switch whose jump is too large for that is a row of the ``switch-bounds``
  table of ``docs/paths.md`` with the measured bounds, asserted here (and not loose by more than
  1.5×).

OpenSim runs live in a subprocess (no stored answers: the sweep's answer is some 10 MB); the
test is skipped without opensim (``pip install -e ".[test]"`` installs it).
"""
from __future__ import annotations

import json
import textwrap
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from ocp.model.paths import MusclePaths
from ocp.model.skeleton import Skeleton
from opensim_oracle import HAVE_OPENSIM, MARKER, run_opensim
from test_paths import MODELS, ROOT, TOL, _documented_deviations, _load, _multi_wrap_muscles, _opensim_values

STEP = np.deg2rad(0.2)  # rad (m for a translational coordinate: 0.2 mm)
STEP_TRANSLATION = 2e-4
N_OTHER = 2  # random poses of the other coordinates, besides the default pose
ARM_BOUND = 5e-3  # m, beyond the interval between the two sides' moment arms
LENGTH_FLOOR = 1e-3  # m

pytestmark = pytest.mark.skipif(not HAVE_OPENSIM, reason="needs live OpenSim (pip install opensim==4.6)")

# {"jobs": [{"path", "enforce_constraints", "coordinate", "muscles", "poses": [{name: value}]}]} ->
# {"version", "results": [{"length": [[per muscle] per pose], "moment_arm": [[...] ...]}]}
SCRIPT = textwrap.dedent(
    r"""
    import json, sys
    import opensim as osim

    osim.Logger.setLevelString("off")
    request = json.load(sys.stdin)
    models, out = {}, []
    for job in request["jobs"]:
        if job["path"] not in models:
            model = osim.Model(job["path"])
            for c in model.getConstraintSet():
                c.set_isEnforced(bool(job["enforce_constraints"]))
            model.finalizeFromProperties()
            state = model.initSystem()
            found = [osim.Muscle.safeDownCast(c) for c in model.getComponentsList()]
            models[job["path"]] = (model, state, {m.getName(): m for m in found if m is not None})
        model, state, by_name = models[job["path"]]
        coords = model.getCoordinateSet()
        swept = coords.get(job["coordinate"])
        muscles = [by_name[n] for n in job["muscles"]]
        lengths, arms = [], []
        for pose in job["poses"]:
            for c in coords:
                c.setValue(state, pose[c.getName()], False)
            model.realizePosition(state)
            lengths.append([m.getLength(state) for m in muscles])
            arms.append([m.computeMomentArm(state, swept) for m in muscles])
        out.append({"length": lengths, "moment_arm": arms})
    print(@@MARKER@@)
    json.dump({"version": osim.GetVersion(), "results": out}, sys.stdout)
    """
).replace("@@MARKER@@", repr(MARKER))


def _table(name: str) -> list[list[str]]:
    text = (ROOT / "docs" / "paths.md").read_text()
    block = text.split(f"<!-- {name}: begin -->")[1].split(f"<!-- {name}: end -->")[0]
    return [[c.strip().strip("`") for c in line.strip().strip("|").split("|")]
            for line in block.strip().splitlines()[2:]]


def _switch_bounds() -> dict[tuple[str, str, str, str], tuple[float, float]]:
    """{(model, muscle, point, end): (moment-arm excess mm, length / max(1 mm, Δ/2))}."""
    return {(r[0], r[1], r[2], r[3]): (float(r[4]), float(r[5])) for r in _table("switch-bounds")}


def _exclusions() -> dict[tuple[str, str, str], list[tuple[float, float]]]:
    """{(model, muscle, coordinate): [(pose, half-width)]} where OpenSim's own path jumps."""
    out: dict = {}
    for r in _table("dense-exclusions"):
        out.setdefault((r[0], r[1], r[2]), []).append((float(r[3]), float(r[4])))
    return out


def _sweep(model: str):
    """Sinew's and OpenSim's values along every sweep, with the band state of every point."""
    spec = _load(ROOT / "models" / "opensim" / f"{model}.osim")
    paths = MusclePaths(Skeleton(spec))
    sk = paths.skeleton
    spanned = paths.spanned_coordinates()
    multi = set(_multi_wrap_muscles(spec))
    rng = np.random.default_rng(11)
    bases = [sk.default_q.copy()] + [np.array([rng.uniform(*c.range) if not c.locked else d
                                               for c, d in zip(sk.coordinates, sk.default_q)])
                                     for _ in range(N_OTHER)]
    sweeps, jobs = [], []
    for j, c in enumerate(sk.coordinates):
        muscles = [m for m in paths.names if c.name in spanned[m] and m not in multi]
        if not muscles or c.locked:
            continue
        step = STEP if c.motion == "rotational" else STEP_TRANSLATION
        grid = np.linspace(c.range[0], c.range[1], int(np.ceil((c.range[1] - c.range[0]) / step)) + 1)
        for base in bases:
            Q = np.repeat(base[None, :], len(grid), axis=0)
            Q[:, j] = grid
            poses = [_opensim_values(paths, q, np.zeros(paths.n_q))[0] for q in Q]
            sweeps.append((c.name, j, muscles, Q))
            jobs.append({"path": str(ROOT / "models" / "opensim" / f"{model}.osim"), "coordinate": c.name,
                         "muscles": muscles, "poses": poses, "enforce_constraints": bool(spec.couplers)})
    out = run_opensim(SCRIPT, {"jobs": jobs}, timeout=1800)
    answer = json.loads(out.rsplit(MARKER, 1)[1])
    return spec, paths, sweeps, answer


@pytest.fixture(scope="module", params=MODELS)
def swept(request):
    return request.param, _sweep(request.param)


def _jumps(paths: MusclePaths):
    """(q -> (Δ, ∂Δ/∂q)) and {(muscle index, point index): row} of the conditional points."""
    q = ca.SX.sym("q", paths.n_q)
    d = paths._jump_function(q)
    rows, n = {}, 0
    for i_m, m in enumerate(paths.muscles):
        for k, p in enumerate(m.path_points):
            if p.kind == "conditional" and paths._neighbours(m, k) is not None:
                rows[(i_m, k)], n = n, n + 1
    return ca.Function("jumps", [q], [d, ca.jacobian(d, q)]), rows


def test_dense_sweeps_match_opensim(swept):
    model, (spec, paths, sweeps, answer) = swept
    assert answer["version"].startswith("4.6")
    documented = _documented_deviations()
    bounds = _switch_bounds()
    exclusions = _exclusions()
    jumps, rows_of = _jumps(paths)
    failures, in_band, measured = [], 0, {}
    for (name, j, muscles, Q), result in zip(sweeps, answer["results"]):
        L, R = (np.asarray(x) for x in paths.lengths_and_moment_arms.map(len(Q))(Q.T))
        R = R[:, j::paths.n_q]  # moment arms about the swept coordinate, n_muscles × n_points
        L_os, R_os = np.asarray(result["length"]).T, np.asarray(result["moment_arm"]).T
        for r_i, muscle in enumerate(muscles):
            i = paths.names.index(muscle)
            length_mm, arm_mm = documented.get((model, muscle), (TOL * 1e3, TOL * 1e3))
            pairs = [(k, s) for (i_m, k), pair in paths.switches_of.items() if i_m == i for s in pair]
            for n, q in enumerate(Q):
                dl, dr = abs(L[i, n] - L_os[r_i, n]), abs(R[i, n] - R_os[r_i, n])
                active = [(k, s) for k, s in pairs
                          if abs(float(paths.coordinate_value(s.coordinate, q)) - s.centre) < s.half_width]
                if not active:
                    if any(abs(q[j] - pose) <= half for pose, half in exclusions.get((model, muscle, name), ())):
                        continue
                    if dl > length_mm * 1e-3 + 1e-12 or dr > arm_mm * 1e-3 + 1e-12:
                        failures.append(f"{muscle} {name}={q[j]:+.4f}: length {dl * 1e3:.3f} mm, "
                                        f"moment arm {dr * 1e3:.3f} mm outside the bands")
                    continue
                in_band += 1
                for k, s in active:
                    row = rows_of[(i, k)]
                    c = paths.coordinate_names.index(s.coordinate)
                    at_switch = q.copy()
                    at_switch[c] = s.at
                    jump = float(np.asarray(jumps(at_switch)[0])[row, 0])
                    D = -float(np.asarray(jumps(q)[1])[row, j])  # r_on - r_off about the swept coordinate
                    qc = float(q[c])
                    on = qc >= s.at if s.end == "lo" else qc <= s.at
                    other = R_os[r_i, n] - D if on else R_os[r_i, n] + D
                    lo_r, hi_r = sorted((float(R_os[r_i, n]), float(other)))
                    excess = max(0.0, R[i, n] - hi_r, lo_r - R[i, n])
                    ratio = dl / max(LENGTH_FLOOR, jump / 2)
                    key = (model, muscle, s.point, s.end)
                    e, rr = measured.get(key, (0.0, 0.0))
                    measured[key] = (max(e, excess), max(rr, ratio))
    for key, (excess, ratio) in sorted(measured.items()):
        arm_bound, length_bound = bounds.get(key, (ARM_BOUND * 1e3, 1.0))
        if excess > arm_bound * 1e-3 + 1e-9 or ratio > length_bound + 1e-9:
            failures.append(f"{key}: moment arm {excess * 1e3:.2f} mm beyond the two sides (bound {arm_bound}), "
                            f"length {ratio:.2f} x max(1 mm, Δ/2) (bound {length_bound})")
    for key, (arm_bound, length_bound) in bounds.items():
        if key[0] == model:
            assert key in measured, f"{key}: no sweep point in its band; remove the row from docs/paths.md"
            excess, ratio = measured[key]
            assert excess * 1e3 > arm_bound / 1.5 or ratio > length_bound / 1.5, f"{key}: documented bounds are loose"
    print(model, {k[1:]: (round(v[0] * 1e3, 2), round(v[1], 2)) for k, v in sorted(measured.items())})
    assert not failures, f"{model}: {len(failures)} failures: " + "; ".join(failures[:20])
