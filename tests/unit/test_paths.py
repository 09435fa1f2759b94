"""Muscle paths (ocp.model.paths) and .osim muscles against OpenSim 4.6.

For the four shipped OpenSim models, at 25 random poses within the coordinate ranges (and random
speeds), every muscle's muscle–tendon length (``Muscle::getLength``), lengthening speed
(``getLengtheningSpeed``) and moment arm about every coordinate (``computeMomentArm``) is
compared with sinew's ``MusclePaths``. The tolerance is 1e-4 m (0.1 mm) for lengths and moment
arms, except for the muscles listed in the deviation table of ``docs/paths.md``, whose documented
bounds are asserted (and must stay below 2 mm, except the row where OpenSim's constrained-ellipsoid
rule differs from sinew's). Speeds must agree within the moment-arm bound times the 1-norm of the
speeds.

* Muscles with several PathWraps (arm26 TRIlong, squatToStand med_gas_r): OpenSim 4.6's
  ``getLength`` measures their straight parts between stale wrap-point locations (a cache it does
  not invalidate; ``test_opensim_getlength_uses_stale_wrap_points``), so they are compared with
  the length of OpenSim's own path (``getCurrentPath``, wrap points at their current locations),
  its moment arms by central differences of that length, and speeds from those.
* Poses within a ConditionalPathPoint's gate band (``MusclePaths.switches``) are resampled:
  there OpenSim's length jumps and sinew's smooth gate deliberately differs;
  ``test_paths_dense.py`` sweeps every coordinate through those bands against OpenSim.
* ``squatToStand_3dof9musc``: ``knee_angle_r_beta`` (the patella) follows ``knee_angle_r``
  through a CoordinateCouplerConstraint. Both tools use consistent poses: sinew's Skeleton treats
  the coupler as a coordinate map (added here if the .osim reader does not produce it) and the
  OpenSim coordinates are set to the same values (``beta = -knee``), with the constraint enforced,
  so OpenSim's moment arm about ``knee_angle_r`` includes the patella's motion (its
  ``MomentArmSolver`` coupling vector), as sinew's total derivative does.
* Equilibrium: for the 18 DeGrooteFregly2016Muscles of 2D_gait (tendons made compliant in
  OpenSim), fibre length and tendon force from sinew's equilibrium (``MuscleSet`` implicit
  residual solved at sinew's path length and speed) equal OpenSim's
  ``computeInitialFiberEquilibrium`` at 25 (q, speed, activation) states to 1e-6 relative.

OpenSim runs in a subprocess (its wheel bundles a libcasadi that clashes with casadi's); without
opensim the stored answers of ``tests/data/opensim_reference/`` are used (tests/opensim_oracle.py).
"""
from __future__ import annotations

import dataclasses
import re
import textwrap
import warnings
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from ocp.errors import InputError
from ocp.model import load_model
from ocp.model.functions import Linear
from ocp.model.muscles import MuscleSet
from ocp.model.osim import UnsupportedOsimWarning, load_osim
from ocp.model.paths import (
    MusclePaths,
    _intersects,
    fit_polynomial_paths,
    muscle_parameters,
)
from ocp.model.skeleton import Skeleton
from ocp.model.spec import CouplerSpec
from opensim_oracle import needs_opensim, opensim_json

ROOT = Path(__file__).resolve().parents[2]
MODELS = ["2D_gait", "gait10dof18musc", "arm26", "squatToStand_3dof9musc"]
N_POSES = 25
TOL = 1e-4  # m, lengths and moment arms
FD_STEP = 1e-6  # rad or m, central differences of OpenSim's path length
#: Muscles whose deviation from OpenSim comes from OpenSim's own ellipsoid algorithm
#: (documented in docs/paths.md, allowed above 2 mm).
OPENSIM_ALGORITHM = {("arm26", "TRIlong")}
#: (label, model, muscle, path wraps to keep): single-wrap variants of the two-wrap muscle med_gas_r.
SINGLE_WRAPS = [("squat_shank", "squatToStand_3dof9musc", "med_gas_r", ["pathwrap"]),
                ("squat_condyles", "squatToStand_3dof9musc", "med_gas_r", ["pathwrap_0"])]

# Reads {"jobs": [{"name", "path", "poses": [{"q", "v", "activation"?}], "enforce_constraints",
# "compliant_tendons", "muscles"?, "lengths_only"?}]} on stdin; prints {"version", "models": {name:
# [per pose results]}}. "path_length" is the length of OpenSim's own path (getCurrentPath) with every
# wrap point at its current location; "length" is getLength.
OPENSIM_SCRIPT = textwrap.dedent(
    r"""
    import json, sys
    import opensim as osim

    osim.Logger.setLevelString("off")


    def current_path_length(muscle, state, cached=False):
        # The length of the path OpenSim computed (getCurrentPath: its points, with the wrap
        # points' tangent locations and wrap lengths), with every PathWrapPoint at its current
        # location: parent frame's transform times getLocation; with cached=True at its
        # getLocationInGround, as getLength measures it. Point caches getLocationInGround and
        # PathWrapPoint::setLocation does not invalidate that cache, so with several wraps the
        # two differ (docs/paths.md).
        points = osim.GeometryPath.safeDownCast(muscle.getPath()).getCurrentPath(state)
        where, objects, arcs = [], [], []
        for i in range(points.getSize()):
            p = points.get(i)
            w = osim.PathWrapPoint.safeDownCast(p)
            if w is None or cached:
                x = p.getLocationInGround(state)
            else:
                x = p.getParentFrame().getTransformInGround(state).shiftFrameStationToBase(p.getLocation(state))
            where.append([x.get(k) for k in range(3)])
            objects.append(None if w is None else w.getWrapObject().getName())
            arcs.append(0.0 if w is None else w.getWrapLength(state))
        total = 0.0
        for i in range(1, len(where)):
            if objects[i] is not None and objects[i] == objects[i - 1]:
                total += arcs[i]
            else:
                total += sum((a - b) ** 2 for a, b in zip(where[i], where[i - 1])) ** 0.5
        return total


    request = json.load(sys.stdin)
    out = {"version": osim.GetVersion(), "models": {}}
    for job in request["jobs"]:
        model = osim.Model(job["path"])
        for c in model.getConstraintSet():
            c.set_isEnforced(bool(job.get("enforce_constraints", False)))
        model.finalizeFromProperties()
        muscles = [osim.Muscle.safeDownCast(c) for c in model.getComponentsList()]
        muscles = [m for m in muscles if m is not None]
        if job.get("compliant_tendons"):
            for m in muscles:
                m.set_ignore_tendon_compliance(False)
        state = model.initSystem()
        coords = model.getCoordinateSet()
        results = []
        for pose in job["poses"]:
            for c in coords:
                c.setValue(state, pose["q"][c.getName()], False)
                c.setSpeedValue(state, pose["v"].get(c.getName(), 0.0))
            model.realizeVelocity(state)
            r = {"length": {}, "speed": {}, "moment_arm": {}, "path_length": {}, "cached_path_length": {}}
            for m in muscles:
                n = m.getName()
                if "muscles" in job and n not in job["muscles"]:
                    continue
                r["length"][n] = m.getLength(state)
                r["path_length"][n] = current_path_length(m, state)
                r["cached_path_length"][n] = current_path_length(m, state, cached=True)
                if job.get("lengths_only"):
                    continue
                r["speed"][n] = m.getLengtheningSpeed(state)
                r["moment_arm"][n] = {c.getName(): m.computeMomentArm(state, c) for c in coords}
            if "activation" in pose:
                for m in muscles:
                    m.setActivation(state, pose["activation"][m.getName()])
                model.realizeVelocity(state)
                solved = {}
                for m in muscles:
                    try:
                        osim.DeGrooteFregly2016Muscle.safeDownCast(m).computeInitialFiberEquilibrium(state)
                        solved[m.getName()] = True
                    except RuntimeError:  # no root in [0, 5] ("same sign at bounds")
                        solved[m.getName()] = False
                model.realizeDynamics(state)
                r["fiber_length"] = {m.getName(): m.getFiberLength(state) if solved[m.getName()] else None
                                     for m in muscles}
                r["tendon_force"] = {m.getName(): m.getTendonForce(state) if solved[m.getName()] else None
                                     for m in muscles}
            results.append(r)
        out["models"][job["name"]] = results
    print("@@JSON@@")
    json.dump(out, sys.stdout)
    """
)


# ---------------------------------------------------------------------------------------------
# Models and poses
# ---------------------------------------------------------------------------------------------
def _load(path) -> object:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnsupportedOsimWarning)
        spec = load_osim(path)
    names = {c.name for c in spec.coordinates}
    if "knee_angle_r_beta" in names and not spec.couplers:  # squatToStand: the patella follows the knee
        spec = dataclasses.replace(spec, couplers=(
            CouplerSpec("patellofemoral_knee_angle_r_con", "knee_angle_r_beta", "knee_angle_r", Linear(-1.0, 0.0)),))
    return spec


def _in_switch_band(paths: MusclePaths, q: np.ndarray) -> bool:
    """True if a conditional point's coordinate is within its gate band (plus 1e-3)."""
    return any(abs(float(paths.coordinate_value(s.coordinate, q)) - s.centre) < s.half_width + 1e-3
               for s in paths.switches)


def _opensim_values(paths: MusclePaths, q: np.ndarray, v: np.ndarray) -> tuple[dict, dict]:
    """All model coordinates (dependent ones from the couplers) and their speeds, by name."""
    qs, vs = ca.SX.sym("q", paths.n_q), ca.SX.sym("v", paths.n_q)
    names = [c.name for c in paths.skeleton.spec.coordinates]
    values = ca.vertcat(*[paths.coordinate_value(n, qs) for n in names])
    f = ca.Function("f", [qs, vs], [values, ca.jtimes(values, qs, vs)])
    x, xd = (np.array(a).ravel() for a in f(q, v))
    return dict(zip(names, x.tolist())), dict(zip(names, xd.tolist()))


def _poses(paths: MusclePaths, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    coords = paths.skeleton.coordinates
    out = []
    while len(out) < N_POSES:
        q = np.array([rng.uniform(*c.range) for c in coords])
        v = rng.normal(size=len(coords))
        if not _in_switch_band(paths, q):
            out.append((q, v))
    return out


def _strip_wraps(model: str, muscle: str, keep: list[str], path: Path) -> Path:
    """A copy of a shipped model whose muscle keeps only the named PathWraps."""
    text = (ROOT / "models" / "opensim" / f"{model}.osim").read_text()
    start = text.index(f'name="{muscle}"')
    end = text.index("</PathWrapSet>", start)
    block = text[start:end]
    for name in re.findall(r'<PathWrap name="([^"]+)">', block):
        if name not in keep:
            i = block.index(f'<PathWrap name="{name}">')
            block = block[:i] + block[block.index("</PathWrap>", i) + len("</PathWrap>"):]
    path.write_text(text[:start] + block + text[end:])
    return path


def _documented_deviations() -> dict[tuple[str, str], tuple[float, float]]:
    """{(model, muscle): (length mm, moment arm mm)} from the table in docs/paths.md."""
    text = (ROOT / "docs" / "paths.md").read_text()
    table = text.split("<!-- deviations: begin -->")[1].split("<!-- deviations: end -->")[0]
    out = {}
    for line in table.strip().splitlines()[2:]:
        cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
        out[(cells[0], cells[1])] = (float(cells[2]), float(cells[3]))
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """sinew paths and poses for each model (and single-wrap variants) and OpenSim's results."""
    return build_reference(tmp_path_factory.mktemp("paths"))


def build_reference(tmp: Path) -> dict:
    cases = {name: ROOT / "models" / "opensim" / f"{name}.osim" for name in MODELS}
    for label, model, muscle, keep in SINGLE_WRAPS:
        cases[label] = _strip_wraps(model, muscle, keep, tmp / f"{label}.osim")
    built, jobs = {}, []
    for k, (name, path) in enumerate(cases.items()):
        spec = _load(path)
        paths = MusclePaths(Skeleton(spec))
        poses = _poses(paths, seed=100 + (k if name in MODELS else MODELS.index(
            next(m for lbl, m, *_ in SINGLE_WRAPS if lbl == name))))
        job_poses = []
        for q, v in poses:
            qd, vd = _opensim_values(paths, q, v)
            job_poses.append({"q": qd, "v": vd})
        built[name] = (spec, paths, poses)
        jobs.append({"name": name, "path": str(path), "poses": job_poses, "enforce_constraints": bool(spec.couplers)})
    # Equilibrium states for 2D_gait: random poses, speeds and activations, compliant tendons.
    spec, paths, poses = built["2D_gait"]
    rng = np.random.default_rng(7)
    states = []
    for q, v in _poses(paths, seed=8):
        a = rng.uniform(0.01, 1.0, paths.n_muscles)
        states.append((q, 0.3 * v, a))
    job_poses = []
    for q, v, a in states:
        qd, vd = _opensim_values(paths, q, v)
        job_poses.append({"q": qd, "v": vd, "activation": dict(zip(paths.names, a.tolist()))})
    jobs.append({"name": "equilibrium", "path": str(cases["2D_gait"]), "poses": job_poses,
                 "compliant_tendons": True})
    # Multi-wrap muscles: OpenSim's own length at q ± h along each generalized coordinate, for
    # moment arms -dl/dq of its path (see _deviations).
    for name in MODELS:
        spec, paths, poses = built[name]
        muscles = _multi_wrap_muscles(spec)
        if muscles:
            job_poses = [{"q": _opensim_values(paths, qq, np.zeros(paths.n_q))[0], "v": {}}
                         for q, _ in poses for qq in _shifted_poses(q)]
            jobs.append({"name": f"{name}/fd", "path": str(cases[name]), "poses": job_poses, "muscles": muscles,
                         "lengths_only": True, "enforce_constraints": bool(spec.couplers)})
    out = opensim_json(OPENSIM_SCRIPT, {"jobs": jobs}, timeout=600)
    return {"version": out["version"], "built": built, "osim": out["models"], "states": states}


def _multi_wrap_muscles(spec) -> list[str]:
    """Muscles with several PathWraps: OpenSim's getLength is not the length of its own path there."""
    return [m.name for m in spec.muscles if len(m.wraps) > 1]


def _shifted_poses(q: np.ndarray) -> list[np.ndarray]:
    """q + h e_j and q - h e_j (h = FD_STEP) for each generalized coordinate j, in that order."""
    out = []
    for j in range(len(q)):
        for sign in (1, -1):
            qq = q.copy()
            qq[j] += sign * FD_STEP
            out.append(qq)
    return out


def _central_moment_arms(results: list, key: str, muscle: str) -> np.ndarray:
    """-dl/dq (m) by central differences of OpenSim's ``key`` length at :func:`_shifted_poses`."""
    return np.array([-(results[2 * j][key][muscle] - results[2 * j + 1][key][muscle]) / (2 * FD_STEP)
                     for j in range(len(results) // 2)])


def _path_moment_arms(reference, name: str, pose: int, muscle: str) -> np.ndarray:
    """-dl/dq (m, per generalized coordinate) of OpenSim's own path length, central differences."""
    n_q = reference["built"][name][1].n_q
    return _central_moment_arms(reference["osim"][f"{name}/fd"][2 * n_q * pose:2 * n_q * (pose + 1)],
                                "path_length", muscle)


def _deviations(reference, name: str) -> dict[str, dict[str, float]]:
    """Per muscle: max |length error| (m), |moment arm error| (m), |speed error| / ||v||_1.

    OpenSim's reference is ``getLength``, ``computeMomentArm`` and ``getLengtheningSpeed``, except
    for muscles with several PathWraps (models in ``MODELS``): there ``getLength`` adds distances
    between stale wrap-point locations (docs/paths.md), so the reference is the length of
    OpenSim's own path (``path_length``), its moment arms -dl/dq by central differences of that
    length and its speed -(dl/dq)·v."""
    spec, paths, poses = reference["built"][name]
    multi = _multi_wrap_muscles(spec) if name in MODELS else []
    out = {m: {"length": 0.0, "moment_arm": 0.0, "speed": 0.0} for m in paths.names}
    for k, ((q, v), r) in enumerate(zip(poses, reference["osim"][name])):
        L = np.array(paths.lengths(q)).ravel()
        V = np.array(paths.speeds(q, v)).ravel()
        R = np.array(paths.moment_arms(q))
        for i, m in enumerate(paths.names):
            if m in multi:
                length, arms = r["path_length"][m], _path_moment_arms(reference, name, k, m)
                speed = -float(arms @ v)
            else:
                length, speed = r["length"][m], r["speed"][m]
                arms = np.array([r["moment_arm"][m][c] for c in paths.coordinate_names])
            d = out[m]
            d["length"] = max(d["length"], abs(L[i] - length))
            d["speed"] = max(d["speed"], abs(V[i] - speed) / np.abs(v).sum())
            d["moment_arm"] = max(d["moment_arm"], float(np.abs(R[i] - arms).max()))
    return out


# ---------------------------------------------------------------------------------------------
# Cross-validation against OpenSim
# ---------------------------------------------------------------------------------------------
@needs_opensim
def test_opensim_version(reference):
    assert reference["version"].startswith("4.6")


@needs_opensim
@pytest.mark.parametrize("model", MODELS)
def test_paths_match_opensim(reference, model):
    documented = _documented_deviations()
    measured = _deviations(reference, model)
    failures = []
    for muscle, d in measured.items():
        length_mm, arm_mm = documented.get((model, muscle), (TOL * 1e3, TOL * 1e3))
        if (model, muscle) in documented and (model, muscle) not in OPENSIM_ALGORITHM:
            assert length_mm < 2.0 and arm_mm < 2.0, f"{model}/{muscle}: documented bound is not below 2 mm"
        bound_speed = max(arm_mm, length_mm) * 1e-3
        if d["length"] > length_mm * 1e-3 or d["moment_arm"] > arm_mm * 1e-3 or d["speed"] > bound_speed:
            failures.append(f"{muscle}: length {d['length'] * 1e3:.4f} mm (bound {length_mm}), moment arm "
                            f"{d['moment_arm'] * 1e3:.4f} mm (bound {arm_mm}), speed/|v|_1 {d['speed'] * 1e3:.4f} mm")
    assert not failures, f"{model}: " + "; ".join(failures)


@needs_opensim
def test_documented_deviations_are_current(reference):
    """Every row of the docs table is needed (the deviation exceeds 0.1 mm) and not loose by more
    than a factor 3, so the table stays a description of the measured errors."""
    documented = _documented_deviations()
    measured = {(model, m): d for model in MODELS for m, d in _deviations(reference, model).items()}
    for key, (length_mm, arm_mm) in documented.items():
        d = measured[key]
        assert max(d["length"], d["moment_arm"]) > TOL, f"{key}: within 0.1 mm, remove it from docs/paths.md"
        assert d["length"] * 1e3 > length_mm / 3 or length_mm <= 0.1, f"{key}: length bound {length_mm} mm is loose"
        assert d["moment_arm"] * 1e3 > arm_mm / 3 or arm_mm <= 0.1, f"{key}: moment-arm bound {arm_mm} mm is loose"


@needs_opensim
@pytest.mark.parametrize("label", [s[0] for s in SINGLE_WRAPS])
def test_single_wraps_match_opensim(reference, label):
    """The two-wrap muscle med_gas_r agrees wrap by wrap (one PathWrap at a time) as well."""
    muscle = next(m for lbl, _, m, _ in SINGLE_WRAPS if lbl == label)
    d = _deviations(reference, label)[muscle]
    assert d["length"] < TOL and d["moment_arm"] < 1e-3, d


@needs_opensim
def test_opensim_getlength_uses_stale_wrap_points(reference):
    """OpenSim 4.6's getLength is the length of its own path (getCurrentPath, wrap points at their
    current locations) for every muscle with at most one PathWrap, to round-off. With several
    PathWraps it is not: GeometryPath adds distances between ``getLocationInGround`` of the wrap
    points, which ``Point`` caches, and ``PathWrapPoint::setLocation`` does not invalidate that
    cache, so the second and later passes of its wrap iteration are measured from the first
    pass's tangent points. If a new OpenSim fixes this, the multi-wrap branch below fails: then
    compare those muscles with getLength again (``_deviations``)."""
    for model in MODELS:
        spec, paths, poses = reference["built"][model]
        multi = _multi_wrap_muscles(spec)
        worst = {m: max(abs(r["length"][m] - r["path_length"][m]) for r in reference["osim"][model])
                 for m in paths.names}
        # getLength is exactly the path measured with the cached ground locations
        assert max(abs(r["length"][m] - r["cached_path_length"][m]) for r in reference["osim"][model]
                   for m in paths.names) < 1e-12, model
        for m, gap in worst.items():
            if m in multi:
                assert gap > 1e-3, (model, m, gap)
            else:
                assert gap < 1e-12, (model, m, gap)
    assert sorted(m for model in MODELS for m in _multi_wrap_muscles(reference["built"][model][0])) == [
        "TRIlong", "med_gas_r"]


@needs_opensim
def test_two_wrap_paths_are_taut(reference):
    """A taut path over two obstacles is at least as long as over either one. sinew's med_gas_r
    is, and so is OpenSim's own path (``path_length``); OpenSim's getLength is shorter than its
    path over one of the cylinders alone at some poses (the stale wrap points above)."""
    _, paths, poses = reference["built"]["squatToStand_3dof9musc"]
    i = paths.names.index("med_gas_r")
    shorter = 0
    for k, (q, _) in enumerate(poses):
        sinew = float(np.array(paths.lengths(q)).ravel()[i])
        singles = []
        for label in ("squat_shank", "squat_condyles"):
            single_paths = reference["built"][label][1]
            singles.append((float(np.array(single_paths.lengths(q)).ravel()[i]),
                            reference["osim"][label][k]["length"]["med_gas_r"]))
        assert sinew >= max(s for s, _ in singles) - 1e-9
        both = reference["osim"]["squatToStand_3dof9musc"][k]
        # (OpenSim's single-cylinder paths are themselves up to 0.011 mm off the exact ones)
        assert both["path_length"]["med_gas_r"] >= max(o for _, o in singles) - 2e-5
        shorter += both["length"]["med_gas_r"] < max(o for _, o in singles) - 1e-3
    assert shorter > 0


def _replay_opensim_wraps(paths: MusclePaths, muscle: str, q: np.ndarray, stale: bool) -> float:
    """Length (m) from a replay of OpenSim's ``GeometryPath::applyWrapObjects`` with sinew's
    single-wrap geometry: passes over the PathWraps in file order, each removed and re-applied to
    the current path, on the first segment its straight line intersects (else the wrapped one it
    lengthens least), until the length changes by < 0.5 mm (at most 8 passes). With ``stale`` the
    straight parts are measured as getLength does: from each wrap point's first location."""
    m = paths.muscles[paths.names.index(muscle)]
    poses = paths._numeric_poses(q)
    a, b = ca.SX.sym("a", 3), ca.SX.sym("b", 3)
    wraps = []
    for w in m.wraps:
        wrap = paths.wrap_objects[w.wrap_object]
        length, weight, T1, T2 = paths._wrap_segment(wrap, a, b)
        wraps.append((wrap, paths._numeric_wrap_frame(wrap, poses), ca.Function("w", [a, b], [length, weight, T1, T2])))
    first: dict = {}

    def where(point):  # (location, wrap index or None, arc before it, 1 | 2)
        if point[1] is None or not stale:
            return point[0]
        return first.setdefault((point[1], point[3]), point[0])

    path = [(paths._numeric_point(p, q, poses), None, 0.0, 0) for p in m.path_points]
    last = np.inf
    for _ in range(8):
        for k, (wrap, (o, R), f) in enumerate(wraps):
            path = [p for p in path if p[1] != k]
            best, least = None, np.inf
            for j in range(len(path) - 1):
                p1, p2 = path[j], path[j + 1]
                if p1[1] is not None and p1[1] == p2[1]:
                    continue
                local = [R.T @ (p[0] - o) for p in (p1, p2)]
                length, weight, T1, T2 = (np.array(x).ravel() for x in f(*local))
                if weight[0] < 0.5:
                    continue
                T1, T2 = o + R @ T1, o + R @ T2
                arc = length[0] - np.linalg.norm(p1[0] - T1) - np.linalg.norm(T2 - p2[0])
                change = (np.linalg.norm(where(p1) - T1) + arc + np.linalg.norm(T2 - where(p2))
                          - np.linalg.norm(where(p1) - where(p2)))
                if _intersects(wrap, *local):
                    best = (j, T1, T2, arc)
                    break
                if change < least:
                    best, least = (j, T1, T2, arc), change
            if best is not None:
                j, T1, T2, arc = best
                path = path[:j + 1] + [(T1, k, 0.0, 1), (T2, k, arc, 2)] + path[j + 1:]
        total = sum(p2[2] if p1[1] is not None and p1[1] == p2[1] else np.linalg.norm(where(p1) - where(p2))
                    for p1, p2 in zip(path, path[1:]))
        if abs(total - last) < 5e-4:
            break
        last = total
    return float(total)


@needs_opensim
def test_replay_of_opensim_wrap_iteration(reference):
    """The stale wrap points explain med_gas_r's getLength: replaying OpenSim's iteration with
    them gives getLength, without them sinew's length (to 0.02 mm; the single-wrap paths differ
    by up to 0.011 mm), at poses where the two differ by 4-6 mm."""
    _, paths, poses = reference["built"]["squatToStand_3dof9musc"]
    i = paths.names.index("med_gas_r")
    apart = 0
    for (q, _), r in zip(poses, reference["osim"]["squatToStand_3dof9musc"]):
        sinew = float(np.array(paths.lengths(q)).ravel()[i])
        assert abs(_replay_opensim_wraps(paths, "med_gas_r", q, stale=True) - r["length"]["med_gas_r"]) < 2e-5
        assert abs(_replay_opensim_wraps(paths, "med_gas_r", q, stale=False) - sinew) < 2e-5
        apart += abs(sinew - r["length"]["med_gas_r"]) > 4e-3
    assert apart >= 2


@needs_opensim
def test_wrapped_moment_arms_are_opensim_length_derivatives(reference):
    """Where sinew's moment arms of wrapped muscles differ from OpenSim's computeMomentArm, they
    agree with the derivative of OpenSim's own length (central differences of getLength):
    OpenSim's moment arm (from the path's force directions) is not -dl/dq of its wrapped paths."""
    cases = {"squatToStand_3dof9musc": ["glut_max2_r"], "arm26": ["BIClong", "BRA"]}
    for model, muscles in cases.items():
        spec, paths, poses = reference["built"][model]
        for muscle in muscles:
            i = paths.names.index(muscle)
            errors = [np.abs(np.array(paths.moment_arms(q))[i] - np.array(
                [r["moment_arm"][muscle][c] for c in paths.coordinate_names])).max()
                for (q, _), r in zip(poses, reference["osim"][model])]
            q = poses[int(np.argmax(errors))][0]
            job_poses = [dict(zip(("q", "v"), _opensim_values(paths, qq, np.zeros(paths.n_q))))
                         for qq in _shifted_poses(q)]
            job = {"name": "fd", "path": str(ROOT / "models" / "opensim" / f"{model}.osim"), "poses": job_poses,
                   "enforce_constraints": bool(spec.couplers)}
            out = opensim_json(OPENSIM_SCRIPT, {"jobs": [job]}, skip_import_errors=False)["models"]["fd"]
            fd = _central_moment_arms(out, "length", muscle)
            assert max(errors) > 1e-4  # the case is a documented one
            assert np.abs(np.array(paths.moment_arms(q))[i] - fd).max() < 1e-4, (model, muscle)


@needs_opensim
def test_equilibrium_matches_opensim(reference):
    spec, paths, _ = reference["built"]["2D_gait"]
    params = muscle_parameters(spec)
    worst, compared = 0.0, 0
    for (q, v, a), r in zip(reference["states"], reference["osim"]["equilibrium"]):
        lengths = np.array(paths.lengths(q)).ravel()
        speeds = np.array(paths.speeds(q, v)).ravel()
        for i, m in enumerate(paths.names):
            one = MuscleSet(params.subset([m]))
            try:
                ft = one.equilibrium_norm_tendon_force(a[i], lengths[i], speeds[i])
            except ValueError:  # no root in [0, 5]: OpenSim must fail too
                assert r["tendon_force"][m] is None, (m, r["tendon_force"][m])
                continue
            assert r["tendon_force"][m] is not None, m
            out = dict(zip(one.implicit_outputs.name_out(), one.implicit_outputs(a[i], lengths[i], speeds[i], ft, 0)))
            fiber, force = float(out["fiber_length"]), float(out["tendon_force"])
            worst = max(worst, abs(fiber / r["fiber_length"][m] - 1),
                        abs(force - r["tendon_force"][m]) / max(abs(r["tendon_force"][m]), 1e-3))
            compared += 1
    assert compared > 0.9 * len(reference["states"]) * paths.n_muscles
    assert worst < 1e-6, worst


# ---------------------------------------------------------------------------------------------
# Without OpenSim: reading, API, surrogate
# ---------------------------------------------------------------------------------------------
def test_osim_muscles_are_read():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnsupportedOsimWarning)  # muscles no longer "ignored"
        gait = load_model(ROOT / "models" / "opensim" / "2D_gait.osim")
        arm = load_model(ROOT / "models" / "opensim" / "arm26.osim")
    assert len(gait.muscles) == 18 and {m.type for m in gait.muscles} == {"DeGrooteFregly2016Muscle"}
    ham = gait.muscles[0]
    assert (ham.name, ham.max_isometric_force, ham.fiber_damping, ham.ignore_tendon_compliance) == \
        ("hamstrings_r", 2700.0, 0.01, True)
    kinds = {p.kind for m in gait.muscles for p in m.path_points}
    assert kinds == {"fixed", "conditional", "moving"}
    assert [(a.name, a.coordinate, a.optimal_force, a.min_control, a.max_control) for a in gait.actuators] == \
        [("lumbarAct", "lumbar", 1.0, -150.0, 150.0)]
    tri = next(m for m in arm.muscles if m.name == "TRIlong")
    assert tri.type == "Thelen2003Muscle"
    assert tri.tendon_strain_at_one_norm_force == 0.033  # FmaxTendonStrain
    assert tri.passive_fiber_strain_at_one_norm_force == 0.6  # FmaxMuscleStrain
    assert [w.wrap_object for w in tri.wraps] == ["TRI", "TRIlonghh", "TRIlongglen"]
    bic = next(m for m in arm.muscles if m.name == "BIClong")
    assert bic.wraps[0].range == (1, 2)  # OpenSim's "2 3", 0-based
    wraps = {w.name: w for w in arm.wrap_objects}
    assert wraps["TRIlonghh"].type == "ellipsoid" and wraps["TRIlonghh"].dimensions == (0.035, 0.02, 0.02)
    assert wraps["TRI"].radius == 0.016 and wraps["TRI"].length == 0.05 and wraps["TRI"].quadrant == "all"
    assert wraps["BIClonghh"].quadrant == "-y"
    millard = load_model(ROOT / "models" / "opensim" / "gait10dof18musc.osim").muscles[0]
    assert (millard.type, millard.passive_fiber_strain_at_one_norm_force, millard.fiber_damping,
            millard.activation_time_constant) == ("Millard2012EquilibriumMuscle", 0.7, 0.1, 0.01)
    for name in MODELS:  # every mapped parameter set is valid for sinew's muscle model
        assert muscle_parameters(load_model(ROOT / "models" / "opensim" / f"{name}.osim")).n_muscles > 0


def _edit(tmp_path: Path, model: str, old: str, new: str, count: int = 1) -> Path:
    text = (ROOT / "models" / "opensim" / f"{model}.osim").read_text()
    assert old in text, old
    path = tmp_path / f"{model}.osim"
    path.write_text(text.replace(old, new, count))
    return path


@pytest.mark.parametrize("model, old, new, where, message", [
    ("2D_gait", "<max_isometric_force>2700</max_isometric_force>", "<max_isometric_force>-1</max_isometric_force>",
     "/hamstrings_r/max_isometric_force", "positive"),
    ("2D_gait", "<tendon_slack_length>0.326177319201692</tendon_slack_length>",
     "<tendon_slack_length>0</tendon_slack_length>", "/hamstrings_r/tendon_slack_length", "positive"),
    ("2D_gait", "<socket_parent_frame>/bodyset/tibia_r</socket_parent_frame>",
     "<socket_parent_frame>/bodyset/tibia_x</socket_parent_frame>", "bifemlh_r-P2/socket_parent_frame",
     "no component"),
    ("2D_gait", "<socket_coordinate>/jointset/hip_r/hip_flexion_r</socket_coordinate>",
     "<socket_coordinate>/jointset/hip_r/hip_flexion_q</socket_coordinate>", "psoas_r-P3/socket_coordinate",
     "unknown coordinate"),
    ("arm26", "<wrap_object>TRI</wrap_object>", "<wrap_object>TRX</wrap_object>", "wrap_object",
     "no wrap object named 'TRX'"),
    ("arm26", "<range>2 3</range>", "<range>3 2</range>", "range", "does not select"),
    ("arm26", "<radius>0.016</radius>", "<radius>-0.016</radius>", "/TRI/radius", "positive"),
    ("2D_gait", "<coordinate>lumbar</coordinate>", "<coordinate>lumbago</coordinate>", "/lumbarAct/coordinate",
     "unknown coordinate"),
])
def test_bad_muscle_input(tmp_path, model, old, new, where, message):
    path = _edit(tmp_path, model, old, new)
    with pytest.raises(InputError) as info, warnings.catch_warnings():
        warnings.simplefilter("ignore", UnsupportedOsimWarning)
        load_osim(path)
    assert str(info.value).startswith(f"{path}: ") and where in str(info.value) and message in str(info.value), \
        str(info.value)


def test_unsupported_wrap_object_is_warned(tmp_path):
    text = (ROOT / "models" / "opensim" / "arm26.osim").read_text()
    start = text.index('<WrapCylinder name="TRI">')
    end = text.index("</WrapCylinder>", start)
    text = (text[:start] + '<WrapDoubleCylinderObst name="TRI">' + text[start + len('<WrapCylinder name="TRI">'):end]
            + "</WrapDoubleCylinderObst>" + text[end + len("</WrapCylinder>"):])
    path = tmp_path / "arm26.osim"
    path.write_text(text)
    with pytest.warns(UnsupportedOsimWarning, match="WrapDoubleCylinderObst"):
        spec = load_osim(path)
    assert "TRI" not in {w.name for w in spec.wrap_objects}
    assert "TRI" not in [w.wrap_object for m in spec.muscles for w in m.wraps]


def test_moment_arms_and_speeds_are_derivatives():
    spec = _load(ROOT / "models" / "opensim" / "arm26.osim")
    paths = MusclePaths(Skeleton(spec))
    rng = np.random.default_rng(3)
    q = np.array([rng.uniform(*c.range) for c in paths.skeleton.coordinates])
    v = rng.normal(size=paths.n_q)
    h = 1e-6
    fd = np.column_stack([(np.array(paths.lengths(q + h * e)) - np.array(paths.lengths(q - h * e))).ravel() / (2 * h)
                          for e in np.eye(paths.n_q)])
    assert np.allclose(np.array(paths.moment_arms(q)), -fd, atol=1e-7)
    assert np.allclose(np.array(paths.speeds(q, v)).ravel(), fd @ v, atol=1e-7)
    assert paths.lengths.name() == "muscle_tendon_lengths" and paths.lengths.size_out(0) == (6, 1)
    assert paths.moment_arms.size_out(0) == (6, paths.n_q)
    assert all(np.isfinite(np.array(paths.moment_arms(q))).ravel())
    hess = ca.Function("h", [paths._sym], [ca.hessian(paths.lengths(paths._sym)[0], paths._sym)[0]])
    assert np.all(np.isfinite(np.array(hess(q))))


def test_polynomial_surrogate():
    spec = _load(ROOT / "models" / "opensim" / "squatToStand_3dof9musc.osim")
    paths = MusclePaths(Skeleton(spec))
    fit = fit_polynomial_paths(paths, degree=5, validation_samples=300)
    assert fit.coordinates[paths.names.index("soleus_r")] == ("ankle_angle_r",)
    assert max(fit.rmse_length_mm.values()) < 0.3 and max(fit.rmse_moment_arm_mm.values()) < 2.0
    q = paths.skeleton.default_q + 0.1
    h = 1e-6
    fd = np.column_stack([(np.array(fit.lengths(q + h * e)) - np.array(fit.lengths(q - h * e))).ravel() / (2 * h)
                          for e in np.eye(paths.n_q)])
    assert np.allclose(np.array(fit.moment_arms(q)), -fd, atol=1e-7)
    assert np.allclose(np.array(fit.lengths(q)).ravel(), np.array(paths.lengths(q)).ravel(), atol=2e-3)
