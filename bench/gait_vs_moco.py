"""OpenSim Moco 4.6 vs sinew on the tracking part of Moco's example2DWalking, in one run on one machine.

Problem (both tools): `2D_gait.osim` (10 coordinates, 18 DeGrooteFregly2016 muscles with rigid
tendons, lumbar coordinate actuator, 4 smooth contact spheres) walks a half gait cycle,
t in [0, 0.47008941] s, Hermite–Simpson, 50 mesh intervals, tolerances 1e-4, at most 1000
iterations. Goals: coordinate tracking of `referenceCoordinates.sto` low-pass filtered at 6 Hz
(all 10 coordinate values, weight 1); control effort ∫ Σ u² dt (weight 10); ground reaction
tracking of `referenceGRF.sto` (weight 1; heel + forefoot spheres of each foot against the
right/left force); symmetry as endpoint constraints (final state = initial state with right and
left swapped, pelvis_tx value excluded, activations swapped, lumbar control periodic). Bounds:
pelvis_tilt [-20, -10] deg, pelvis_tx [0, 1] m, pelvis_ty [0.75, 1.25] m, hips [-10, 60] deg,
knees [-50, 0] deg, ankles [-15, 25] deg, lumbar [0, 20] deg.

Moco side: built as in example2DWalking (MocoTrack with the states reference,
allow_unused_references, tracked states applied to the guess, MocoControlGoal "control_effort",
MocoContactTrackingGoal with referenceGRF.xml, projection onto the x-y plane, MocoPeriodicityGoal)
with the solver settings above (Moco's default limited-memory Hessian and parallelism). Three
deliberate departures from the example, so that the NLP is sinew's: speeds are not tracked (the
example sets track_reference_position_derivatives; sinew's file tracks /q/ only), the mesh and
tolerances are given explicitly (the example's tracking part leaves MocoTrack's defaults), and
midpoint controls are free as in sinew's separated Hermite–Simpson
(set_interpolate_control_mesh_interior_points(False); --moco-interpolate-control-midpoints keeps
Moco 4.6's default of tying them to the mean of the interval's end controls). The 6 Hz filter
resamples the reference so that it ends at 0.47008934 s; Moco's final time is that (7e-8 s short).

sinew side: `problems/gait/track_2d.yaml` as shipped, through the Python API (exact Hessian),
from the reference coordinates over the problem's default guess, as Moco's tracked-states guess
(--sinew-guess default: the problem's own bounds-midpoint guess). The two tools normalise the
ground reaction goal differently: Moco's MocoContactTrackingGoal divides ∫ Σ |F - F_ref|² dt by
the body weight m g, sinew's contact_tracking does not (state tracking and effort are plain
integrals in both). track_2d.yaml therefore weights that goal by 1/(m g) = 1.6447e-3, which is
Moco's problem; if the file's weight differs, sinew is solved again with the weight 1/(m g) ("Moco's
normalisation"), the same NLP as Moco's but for sinew's implicit-mode accelerations (10 extra
variables and constraints per grid point), once from the same guess and once from Moco's solution
(is Moco's optimum one of sinew's NLP too?); --no-matched skips both. Every objective is also
reported re-weighted into the other tool's normalisation.

Reported: wall time (Moco: study.solve(); sinew: spec load + build + solve), iterations, NLP size
(Moco: Ipopt's counts from its log), objective and breakdown, status, and the RMS difference
between the solutions on a common grid (2N+1 uniform points, linear interpolation): coordinates
(rotations in deg, translations in mm, per coordinate and overall) and ground reactions per foot
(N; horizontal = x, vertical = y; sinew's contact sphere forces summed per foot, Moco's from
createExternalLoadsTableForGait). Also each solution's RMS error against the (unfiltered)
references.

OpenSim and CasADi cannot share a process (both wheels ship libcasadi), so Moco runs in a
subprocess in a temporary folder (its solution and GRF .sto files are kept there; the path is
in the JSON). Moco has no wall-time option: an `ipopt.opt` file in that folder sets Ipopt's
max_wall_time, and the subprocess is killed 10 min after that.

Usage: python bench/gait_vs_moco.py [--out bench/gait_vs_moco.json] [--skip-moco] [--no-matched]
           [--intervals 50] [--sinew-guess reference|default] [--moco-max-wall-time 1800]
           [--moco-interpolate-control-midpoints] [--predictive] [--moco-predict-max-wall-time 1800]

With --predictive, also the predictive problem (predict_2d.yaml; Moco: example2DWalking's
gaitPrediction with the bounds above, MocoAverageSpeedGoal 1.2 m/s, MocoControlGoal exponent 3
divided by displacement, weight 10, t_f in [0.4, 0.6] s): sinew from its own tracking solution
and from its default guess, Moco from its tracking solution (its example's guess), capped at
--moco-predict-max-wall-time. Moco's speed goal is on the centre of mass, sinew's file constrains
the pelvis: the same constraint here, because the symmetry makes the final pose the initial one
with the (coplanar) legs swapped, so the CoM's offset from the pelvis is the same at both ends
(sinew's CoM-based average_speed_mps metric is 1.2000). Coordinates are compared on normalised
time.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
DATA = ROOT / "models/opensim/data"
MODEL = ROOT / "models/opensim/2D_gait.osim"
COORDINATES = DATA / "referenceCoordinates.sto"
GRF_XML = DATA / "referenceGRF.xml"
GRF_STO = DATA / "referenceGRF.sto"
PROBLEM = ROOT / "problems/gait/track_2d.yaml"
PREDICT = ROOT / "problems/gait/predict_2d.yaml"
FINAL_TIME = 0.47008941
FEET = {"r": ("contactHeel_r", "contactFront_r"), "l": ("contactHeel_l", "contactFront_l")}
#: ground reaction components compared: name -> (foot, axis index in ground: 0 = x fore-aft, 1 = y up)
GRF_COMPONENTS = {"r_horizontal": ("r", 0), "r_vertical": ("r", 1), "l_horizontal": ("l", 0), "l_vertical": ("l", 1)}

MOCO_COMMON = r"""
import json, math, re, sys, time
import opensim as osim


def add_symmetry(problem, processor):
    # example2DWalking's symmetry: coordinates (not pelvis_tx's value) and speeds, then
    # activations, right <-> left; the lumbar control periodic. Returns the processed model.
    symmetry = osim.MocoPeriodicityGoal("symmetryGoal")
    problem.addGoal(symmetry)
    model = processor.process()
    model.initSystem()
    names = [model.getStateVariableNames().getitem(i) for i in range(model.getNumStateVariables())]

    def swap(name):
        for a, b in (("_r", "_l"), ("_l", "_r")):
            if a in name:
                symmetry.addStatePair(osim.MocoPeriodicityGoalPair(name, re.sub(a, b, name)))

    for name in names:
        if name.startswith("/jointset"):
            swap(name)
            if not ("_r" in name or "_l" in name or "pelvis_tx/value" in name or "/activation" in name):
                symmetry.addStatePair(osim.MocoPeriodicityGoalPair(name))
    for name in names:
        if name.endswith("/activation"):
            swap(name)
    symmetry.addControlPair(osim.MocoPeriodicityGoalPair("/lumbarAct"))
    return model


def set_bounds(problem):
    deg = math.pi / 180
    for path, lo, hi in (("groundPelvis/pelvis_tilt", -20 * deg, -10 * deg), ("groundPelvis/pelvis_tx", 0, 1),
                         ("groundPelvis/pelvis_ty", 0.75, 1.25), ("hip_l/hip_flexion_l", -10 * deg, 60 * deg),
                         ("hip_r/hip_flexion_r", -10 * deg, 60 * deg), ("knee_l/knee_angle_l", -50 * deg, 0),
                         ("knee_r/knee_angle_r", -50 * deg, 0), ("ankle_l/ankle_angle_l", -15 * deg, 25 * deg),
                         ("ankle_r/ankle_angle_r", -15 * deg, 25 * deg), ("lumbar/lumbar", 0, 20 * deg)):
        problem.setStateInfo("/jointset/%s/value" % path, [lo, hi])


def configure(solver, a):
    solver.set_num_mesh_intervals(a["intervals"])
    solver.set_transcription_scheme("hermite-simpson")
    solver.set_optim_solver("ipopt")
    solver.set_optim_convergence_tolerance(1e-4)
    solver.set_optim_constraint_tolerance(1e-4)
    solver.set_optim_max_iterations(1000)
    solver.set_verbosity(2)
    # sinew's separated Hermite-Simpson has free midpoint controls; Moco 4.6 by default ties them to
    # the mean of the interval's end controls
    solver.set_interpolate_control_mesh_interior_points(a["interpolate_control_midpoints"])
    return solver


def timed_solve(study, path):
    # study.solve() timed; the solution unsealed (read even if it failed) and written to `path`
    t = time.perf_counter()
    sol = study.solve()
    out = {"wall_s": time.perf_counter() - t, "success": bool(sol.success()), "status": sol.getStatus()}
    sol.unseal()
    sol.write(path)
    out.update({"iterations": sol.getNumIterations(), "objective": sol.getObjective(),
                "objective_terms": {n: sol.getObjectiveTerm(n) for n in sol.getObjectiveTermNames()}})
    return sol, out


def coordinates_of(model, sol, out):
    out["coordinates"], out["translational"] = {}, []
    for i in range(model.getCoordinateSet().getSize()):
        c = model.getCoordinateSet().get(i)
        out["coordinates"][c.getName()] = list(sol.getStateMat(c.getAbsolutePathString() + "/value"))
        if c.getMotionType() == 2:
            out["translational"].append(c.getName())
    return out
"""

MOCO_SCRIPT = MOCO_COMMON + r"""
a = json.loads(sys.argv[1])
osim.Logger.setLevelString("error")
t_start = time.perf_counter()
track = osim.MocoTrack()
track.setName("gaitTracking")
table = osim.TableProcessor(a["coordinates"])
table.append(osim.TabOpLowPassFilter(6))
processor = osim.ModelProcessor(a["model"])
track.setModel(processor)
track.setStatesReference(table)
track.set_states_global_tracking_weight(1.0)
track.set_allow_unused_references(True)
track.set_track_reference_position_derivatives(False)
track.set_apply_tracked_states_to_guess(True)
# the 6 Hz filter resamples the table uniformly: it ends 7e-8 s before 0.47008941 s, and Moco 4.6
# refuses a final time past the reference
final_time = min(a["final_time"], table.process().getIndependentColumn()[-1])
track.set_initial_time(0.0)
track.set_final_time(final_time)
study = track.initialize()
problem = study.updProblem()

model = add_symmetry(problem, processor)

effort = osim.MocoControlGoal.safeDownCast(problem.updGoal("control_effort"))
effort.setWeight(10.0)

contact = osim.MocoContactTrackingGoal("contact", 1.0)
contact.setExternalLoadsFile(a["grf_xml"])
for side, external in (("r", "Right_GRF"), ("l", "Left_GRF")):
    forces = osim.StdVectorString()
    for f in a["feet"][side]:
        forces.append(f)
    contact.addContactGroup(forces, external)
contact.setProjection("plane")
contact.setProjectionVector(osim.Vec3(0, 0, 1))
problem.addGoal(contact)

set_bounds(problem)

solver = configure(osim.MocoCasADiSolver.safeDownCast(study.updSolver()), a)
setup = time.perf_counter() - t_start

sol, out = timed_solve(study, a["workdir"] + "/moco_solution.sto")
contact_r, contact_l = osim.StdVectorString(), osim.StdVectorString()
for f in a["feet"]["r"]:
    contact_r.append(f)
for f in a["feet"]["l"]:
    contact_l.append(f)
grf = osim.createExternalLoadsTableForGait(model, sol, contact_r, contact_l)
osim.STOFileAdapter.write(grf, a["workdir"] + "/moco_grf.sto")
labels = list(grf.getColumnLabels())
state = model.initSystem()
out.update({"final_time": final_time, "setup_s": setup, "solver_duration_s": sol.getSolverDuration(),
       "total_mass_kg": model.getTotalMass(state), "gravity": math.sqrt(sum(model.get_gravity()[i] ** 2 for i in range(3))),
       "time": list(sol.getTimeMat()), "grf_time": list(grf.getIndependentColumn()),
       "grf": {l: list(grf.getDependentColumn(l).to_numpy()) for l in labels if "_force_" in l and l[-2] == "v"}})
coordinates_of(model, sol, out)
try:
    out["parallel"] = solver.get_parallel()
except RuntimeError:  # unset optional property: Moco's default, all cores
    out["parallel"] = "default (all cores)"
print("JSON" + json.dumps(out))
"""


MOCO_PREDICT_SCRIPT = MOCO_COMMON + r"""
a = json.loads(sys.argv[1])
osim.Logger.setLevelString("error")
study = osim.MocoStudy()
study.setName("gaitPrediction")
problem = study.updProblem()
processor = osim.ModelProcessor(a["model"])
problem.setModelProcessor(processor)
model = add_symmetry(problem, processor)
speed = osim.MocoAverageSpeedGoal("speed")
speed.set_desired_average_speed(1.2)
problem.addGoal(speed)
effort = osim.MocoControlGoal("effort", 10)
effort.setExponent(3)
effort.setDivideByDisplacement(True)
problem.addGoal(effort)
problem.setTimeBounds(0, [0.4, 0.6])
set_bounds(problem)
solver = configure(study.initCasADiSolver(), a)
if a.get("guess"):
    solver.setGuessFile(a["guess"])
sol, out = timed_solve(study, a["workdir"] + "/moco_prediction.sto")
out["time"] = list(sol.getTimeMat())
coordinates_of(model, sol, out)
print("JSON" + json.dumps(out))
"""


def _ipopt_count(log: str, what: str) -> int | None:
    m = re.findall(rf"Total number of {what}\.*:\s*(\d+)", log)
    return int(m[-1]) if m else None


def run_moco(intervals: int, max_wall_time: float, interpolate_control_midpoints: bool = False,
             predict_from: str | None = None) -> dict:
    """Moco's tracking problem, or with `predict_from` (a guess .sto, or "" for Moco's default
    guess) the predictive one."""
    workdir = tempfile.mkdtemp(prefix="gait_vs_moco_")
    # Moco has no wall-time option; its Ipopt reads ipopt.opt from the working directory
    Path(workdir, "ipopt.opt").write_text(f"max_wall_time {float(max_wall_time)}\n")
    args = {"model": str(MODEL), "coordinates": str(COORDINATES), "grf_xml": str(GRF_XML), "intervals": intervals,
            "final_time": FINAL_TIME, "feet": {k: list(v) for k, v in FEET.items()}, "workdir": workdir,
            "interpolate_control_midpoints": interpolate_control_midpoints, "guess": predict_from}
    script = MOCO_SCRIPT if predict_from is None else MOCO_PREDICT_SCRIPT
    t = time.perf_counter()
    try:
        r = subprocess.run([sys.executable, "-c", script, json.dumps(args)], check=False, capture_output=True,
                           text=True, cwd=workdir, timeout=max_wall_time + 600)
    except subprocess.TimeoutExpired as exc:
        return {"success": False, "status": f"killed after {time.perf_counter() - t:.0f} s", "workdir": workdir,
                "log_tail": (exc.stdout or b"")[-2000:].decode(errors="replace") if isinstance(exc.stdout, bytes)
                else (exc.stdout or "")[-2000:]}
    Path(workdir, "moco_log.txt").write_text(r.stdout + "\n--- stderr ---\n" + r.stderr)
    line = next((x for x in r.stdout.splitlines() if x.startswith("JSON")), None)
    if line is None:
        return {"success": False, "status": f"Moco subprocess failed (exit {r.returncode})", "workdir": workdir,
                "log_tail": r.stdout[-2000:] + r.stderr[-2000:]}
    out = json.loads(line[4:])
    n_eq, n_ineq = _ipopt_count(r.stdout, "equality constraints"), _ipopt_count(r.stdout, "inequality constraints")
    out.update({"process_wall_s": time.perf_counter() - t, "workdir": workdir,
                "solution_file": str(Path(workdir, "moco_solution.sto" if predict_from is None else "moco_prediction.sto")),
                "interpolate_control_midpoints": interpolate_control_midpoints,
                "n_variables": _ipopt_count(r.stdout, "variables"),
                "n_constraints": None if n_eq is None else n_eq + (n_ineq or 0),
                "n_equality_constraints": n_eq, "n_inequality_constraints": n_ineq,
                "max_wall_time_option_read": bool(re.search(r"max_wall_time\s*=", r.stdout))})
    return out


def reference_guess(run):
    """The problem's default guess with the coordinates replaced by the reference (as Moco's
    MocoTrack.set_apply_tracked_states_to_guess: tracked states from the reference, the rest
    from the default guess)."""
    from ocp.io.sto import read_sto
    from ocp.trajectory import Trajectory

    g = run.default_guess()
    t, cols, _ = read_sto(COORDINATES)
    X = np.array(g.states, dtype=float)
    for k, v in cols.items():
        name = "/q/" + k.split("/")[-2]
        if k.endswith("/value") and name in g.state_names:
            X[list(g.state_names).index(name)] = np.interp(g.time, t, v)
    return Trajectory(g.time, g.state_names, X, g.control_names, g.controls, g.algebraic_names, g.algebraics)


def moco_guess(run, path: str):
    """A Moco solution (.sto) as a sinew guess: states, controls and, for the implicit-mode
    accelerations, the time derivative of the speeds."""
    from ocp.io.sto import read_sto
    from ocp.trajectory import Trajectory

    t, cols, _ = read_sto(path)

    def column(n):
        parts = n.split("/")
        if parts[1] == "q":
            return next(v for k, v in cols.items() if k.endswith(f"/{parts[2]}/value"))
        if parts[1] == "qdot":
            return next(v for k, v in cols.items() if k.endswith(f"/{parts[2]}/speed"))
        if parts[1] == "qddot":
            return np.gradient(column(f"/qdot/{parts[2]}"), t)
        if parts[1] == "muscle":
            return cols[f"/{parts[2]}/activation"]
        if parts[1] == "control":
            return cols[f"/{parts[2]}"] if f"/{parts[2]}" in cols else cols[f"/{parts[2]}Act"]  # lumbar -> lumbarAct
        raise KeyError(n)

    lay = run.nlp.layout
    rows = [np.array([column(n) for n in names]).reshape(len(names), len(t))
            for names in (lay.state_names, lay.control_names, lay.algebraic_names)]
    return Trajectory(t, lay.state_names, rows[0], lay.control_names, rows[1], lay.algebraic_names, rows[2])


def run_sinew_predict(intervals: int, guess=None) -> dict:
    """Solve predict_2d.yaml from `guess` (a Trajectory, e.g. the tracking solution) or its default."""
    from ocp.analysis.metrics import task_metrics
    from ocp.problem.spec import load_problem_spec
    from ocp.run import Run

    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    run = Run.build(load_problem_spec(PREDICT, {"mesh.intervals": intervals}), print_level=0)
    t1 = time.perf_counter()
    sol = run.solve(guess=guess)
    wall = time.perf_counter() - t0
    metrics = task_metrics(run, sol) if sol.success else {}
    sol = sol if sol.success else sol.unseal()
    return {"guess": "tracking solution" if guess is not None else "default", "wall_s": wall, "build_s": t1 - t0,
            "solve_s": wall - (t1 - t0), "iterations": sol.iterations, "objective": sol.objective,
            "objective_terms": sol.objective_terms, "success": bool(sol.success), "status": sol.status,
            "n_variables": run.nlp.n_variables, "n_constraints": run.nlp.n_constraints, "metrics": metrics,
            "load_average_1min_at_start": load, "time": np.asarray(sol.time).tolist(),
            "coordinates": {c: np.asarray(sol.get(f"/q/{c}")).ravel().tolist()
                            for c in run.problem.model.skeleton.coordinate_names}}


def run_sinew(intervals: int, overrides: dict | None = None, guess: str = "reference"):
    """Solve track_2d.yaml; `guess`: "reference", "default" or the path of a Moco solution.
    Returns (the row for the report and JSON, the Solution)."""
    from ocp.analysis.metrics import body_weight, output_along
    from ocp.problem.spec import load_problem_spec
    from ocp.run import Run, summary

    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    spec = load_problem_spec(PROBLEM, {"mesh.intervals": intervals, **(overrides or {})})
    run = Run.build(spec, print_level=0)
    t1 = time.perf_counter()
    sol = run.solve(guess=reference_guess(run) if guess == "reference" else None if guess == "default"
                    else moco_guess(run, guess))
    wall = time.perf_counter() - t0
    info = summary(run, sol, wall)
    if not sol.success:
        sol = sol.unseal()
    model = run.problem.model
    grf = {}
    for side, spheres in FEET.items():
        total = sum(output_along(run, sol, f"contact/{s}/force") for s in spheres)
        grf[f"ground_force_{side}_vx"], grf[f"ground_force_{side}_vy"] = total[0].tolist(), total[1].tolist()
    names = model.skeleton.coordinate_names
    return {"overrides": overrides or {}, "guess": guess, "wall_s": wall, "build_s": t1 - t0, "solve_s": wall - (t1 - t0),
            "ipopt_solve_time_s": info["solve_time_s"], "iterations": info["iterations"], "objective": info["objective"],
            "objective_terms": info["objective_terms"], "success": bool(sol.success), "status": info["ipopt_status"],
            "n_variables": info["n_variables"], "n_constraints": info["n_constraints"],
            "body_weight_n": body_weight(model.skeleton), "load_average_1min_at_start": load,
            "time": np.asarray(sol.time).tolist(), "grf_time": np.asarray(sol.time).tolist(), "grf": grf,
            "coordinates": {c: np.asarray(sol.get(f"/q/{c}")).ravel().tolist() for c in names}}, sol


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


def coordinate_scale(name: str, translational: list[str]) -> tuple[float, str]:
    return (1000.0, "mm") if name in translational else (180.0 / np.pi, "deg")


def compare(a: dict, b: dict, grid: np.ndarray, translational: list[str]) -> dict:
    """RMS differences a - b on `grid`: coordinates (deg / mm), overall per unit, GRF (N)."""
    coords, overall = {}, {"deg": [], "mm": []}
    for c in a["coordinates"]:
        if c not in b["coordinates"]:
            continue
        k, unit = coordinate_scale(c, translational)
        d = k * (np.interp(grid, a["time"], a["coordinates"][c]) - np.interp(grid, b["time"], b["coordinates"][c]))
        coords[c] = float(np.sqrt(np.mean(d ** 2)))
        overall[unit].append(d)
    grf = {}
    for label, (side, axis) in GRF_COMPONENTS.items():
        col = f"ground_force_{side}_v{'xy'[axis]}"
        grf[label] = _rms(np.interp(grid, a["grf_time"], a["grf"][col]), np.interp(grid, b["grf_time"], b["grf"][col]))
    return {"coordinates": coords,
            "rotations_overall_deg": float(np.sqrt(np.mean(np.concatenate(overall["deg"]) ** 2))),
            "translations_overall_mm": float(np.sqrt(np.mean(np.concatenate(overall["mm"]) ** 2))),
            "grf_n": grf, "grf_overall_n": float(np.sqrt(np.mean(np.square(list(grf.values())))))}


def references() -> dict:
    """The unfiltered references in the same layout as a solution."""
    from ocp.io.sto import read_sto

    t, cols, _ = read_sto(COORDINATES)
    coords = {re.sub(r".*/([^/]+)/value$", r"\1", k): v for k, v in cols.items() if k.endswith("/value")}
    tg, g, _ = read_sto(GRF_STO)
    return {"time": t, "coordinates": coords, "grf_time": tg,
            "grf": {k: g[k] for s in FEET for k in (f"ground_force_{s}_vx", f"ground_force_{s}_vy")}}


def shipped_grf_weight() -> float:
    """The weight of the ground-reaction goal in problems/gait/track_2d.yaml."""
    from ocp.problem.spec import load_problem_spec

    return next(g.weight for g in load_problem_spec(ROOT / "problems/gait/track_2d.yaml").goals if g.name == "grf")


def reweighted(terms: dict, tool: str, body_weight: float, grf_weight: float = 1.0) -> dict:
    """The objective in both normalisations of the ground reaction goal (plain ∫|ΔF|² dt as
    sinew's, or over m g as Moco's), from a tool's breakdown (`grf_weight`: the weight sinew's
    goal was solved with); the symmetry goal is a constraint."""
    grf = terms["grf"] if tool == "sinew" else terms["contact"]
    rest = sum(v for k, v in terms.items() if k not in ("grf", "contact"))
    plain = grf / grf_weight if tool == "sinew" else grf * body_weight
    return {"sinew_normalisation": rest + plain, "moco_normalisation": rest + plain / body_weight}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "bench" / "gait_vs_moco.json"))
    ap.add_argument("--skip-moco", action="store_true")
    ap.add_argument("--no-matched", action="store_true",
                    help="skip the sinew solve with the ground reaction goal normalised as Moco's")
    ap.add_argument("--intervals", type=int, default=50)
    ap.add_argument("--sinew-guess", choices=("reference", "default"), default="reference",
                    help="sinew's guess: the reference coordinates over the default guess, as Moco's "
                         "apply_tracked_states_to_guess (default), or the problem's own default guess")
    ap.add_argument("--moco-max-wall-time", type=float, default=1800.0, help="s, Ipopt's max_wall_time for Moco")
    ap.add_argument("--moco-interpolate-control-midpoints", action="store_true",
                    help="Moco 4.6's default transcription (midpoint controls = mean of the interval's end "
                         "controls) instead of free midpoint controls as sinew's")
    ap.add_argument("--predictive", action="store_true",
                    help="also solve predict_2d.yaml: sinew from its tracking solution and from its default guess, "
                         "Moco from its tracking solution (as example2DWalking)")
    ap.add_argument("--moco-predict-max-wall-time", type=float, default=1800.0, help="s, Moco's predictive cap")
    args = ap.parse_args()

    runs = {}
    runs["sinew"], tracked = run_sinew(args.intervals, guess=args.sinew_guess)
    bw = runs["sinew"]["body_weight_n"]
    shipped_matches = abs(shipped_grf_weight() * bw - 1.0) < 1e-3  # the file already uses Moco's scale
    print(f"sinew (shipped yaml): {runs['sinew']['status']}, {runs['sinew']['wall_s']:.1f} s", flush=True)
    if not args.no_matched and not shipped_matches:
        runs["sinew_moco_normalisation"], _ = run_sinew(args.intervals, {"goals.grf.weight": 1.0 / bw},
                                                    guess=args.sinew_guess)
        print(f"sinew (Moco's normalisation): {runs['sinew_moco_normalisation']['status']}, "
              f"{runs['sinew_moco_normalisation']['wall_s']:.1f} s", flush=True)
    moco = None
    if not args.skip_moco:
        load = os.getloadavg()[0]
        moco = run_moco(args.intervals, args.moco_max_wall_time, args.moco_interpolate_control_midpoints)
        moco["load_average_1min_at_start"] = load
        print(f"Moco: {moco['status']}, {moco.get('wall_s', float('nan')):.1f} s", flush=True)
    have_moco = moco is not None and "time" in moco
    if have_moco and not args.no_matched:  # is Moco's optimum one of sinew's NLP too?
        runs["sinew_moco_normalisation_from_moco"], _ = run_sinew(args.intervals, {"goals.grf.weight": 1.0 / bw},
                                                              guess=moco["solution_file"])
        print(f"sinew (Moco's normalisation) from Moco's solution: "
              f"{runs['sinew_moco_normalisation_from_moco']['status']}", flush=True)

    translational = moco["translational"] if have_moco else ["pelvis_tx", "pelvis_ty"]
    grid = np.linspace(0.0, FINAL_TIME, 2 * args.intervals + 1)
    ref = references()
    labels = {"sinew": "sinew, track_2d.yaml as shipped", "sinew_moco_normalisation": "sinew, GRF goal / m g (Moco's)",
              "sinew_moco_normalisation_from_moco": "sinew, GRF goal / m g, from Moco's solution"}
    rows = ([("moco", "Moco 4.6", moco)] if moco is not None else []) + [(k, labels[k], v) for k, v in runs.items()]
    out = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
           "intervals": args.intervals, "body_weight_n": bw, "moco": moco, **runs, "comparison": {}}

    print()
    print("| tool | guess | status | wall s | iterations | variables | constraints | objective | objective, sinew's "
          "normalisation | objective, Moco's normalisation | breakdown |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for key, label, r in rows:
        if "objective" not in r:
            print(f"| {label} | - | {r['status']} | - | - | - | - | - | - | - | - |")
            continue
        rw = reweighted(r["objective_terms"], "moco" if key == "moco" else "sinew", bw,
                        1.0 if key == "moco" else r["overrides"].get("goals.grf.weight", shipped_grf_weight()))
        r["objective_reweighted"] = rw
        wall = (f"{r['wall_s']:.1f}" if key == "moco" else
                f"{r['wall_s']:.1f} (build {r['build_s']:.1f}, solve {r['solve_s']:.1f})")
        breakdown = ", ".join(f"{k} {v:.4g}" for k, v in r["objective_terms"].items() if k != "symmetry")
        status = "converged" if r["success"] else f"not converged ({r['status']})"
        guess = ("tracked states (filtered reference)" if key == "moco" else
                 {"reference": "reference coordinates", "default": "default (bounds)"}.get(r["guess"], "Moco's solution"))
        print(f"| {label} | {guess} | {status} | {wall} | {r['iterations']} | {r['n_variables']} | {r['n_constraints']} | "
              f"{r['objective']:.6g} | {rw['sinew_normalisation']:.6g} | {rw['moco_normalisation']:.6g} | {breakdown} |")

    # RMS differences (and tracking errors against the references)
    pairs = [(f"{k}_vs_moco", r, moco) for k, r in runs.items()] if have_moco else []
    if "sinew_moco_normalisation" in runs:
        pairs.append(("sinew_vs_sinew_moco_normalisation", runs["sinew"], runs["sinew_moco_normalisation"]))
    pairs += [(f"{k}_vs_reference", r, ref) for k, r in ([("moco", moco)] if have_moco else []) + list(runs.items())]
    for name, a, b in pairs:
        out["comparison"][name] = compare(a, b, grid, translational)
    if out["comparison"]:
        coords = list(next(iter(out["comparison"].values()))["coordinates"])
        print()
        print("RMS differences on a common grid (2N+1 points): coordinates in deg (rotations) / mm "
              "(translations), ground reactions in N")
        print("| comparison | " + " | ".join(f"{c} ({coordinate_scale(c, translational)[1]})" for c in coords)
              + " | rotations (deg) | translations (mm) | " + " | ".join(f"GRF {g}" for g in GRF_COMPONENTS)
              + " | GRF overall |")
        print("|---|" + "---|" * (len(coords) + 3 + len(GRF_COMPONENTS)))
        for name, c in out["comparison"].items():
            print(f"| {name} | " + " | ".join(f"{c['coordinates'][k]:.2f}" for k in coords)
                  + f" | {c['rotations_overall_deg']:.2f} | {c['translations_overall_mm']:.2f} | "
                  + " | ".join(f"{c['grf_n'][g]:.1f}" for g in GRF_COMPONENTS) + f" | {c['grf_overall_n']:.1f} |")

    if have_moco:
        summary = {}
        for key, r in runs.items():
            rel = {n: (r["objective_reweighted"][n] - moco["objective_reweighted"][n]) / moco["objective_reweighted"][n]
                   for n in ("sinew_normalisation", "moco_normalisation")}
            summary[key] = {"speed_ratio_moco_over_sinew": moco["wall_s"] / r["wall_s"],
                            "speed_ratio_moco_over_sinew_solve_only": moco["wall_s"] / r["solve_s"],
                            "objective_relative_difference_as_solved": (r["objective"] - moco["objective"])
                            / moco["objective"],
                            "objective_relative_difference_reweighted": rel,
                            "objectives_within_2_percent_as_solved": abs(r["objective"] - moco["objective"])
                            <= 0.02 * abs(moco["objective"])}
            print(f"{labels[key]}: Moco/sinew wall time {summary[key]['speed_ratio_moco_over_sinew']:.1f}x "
                  f"({summary[key]['speed_ratio_moco_over_sinew_solve_only']:.1f}x over the solve alone); objective "
                  f"difference as solved {100 * summary[key]['objective_relative_difference_as_solved']:+.2f}%, "
                  f"in Moco's normalisation {100 * rel['moco_normalisation']:+.2f}%, "
                  f"in sinew's {100 * rel['sinew_normalisation']:+.2f}%")
        out["summary"] = summary
    if args.predictive:
        out["predictive"] = predictive(args, moco if have_moco else None, translational, tracked)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out}")


def _normalized(r: dict) -> dict:
    t = np.asarray(r["time"])
    return {**r, "time": (t - t[0]) / (t[-1] - t[0]), "grf_time": [0.0, 1.0],
            "grf": {f"ground_force_{s}_v{a}": [0.0, 0.0] for s in FEET for a in "xy"}}


def predictive(args, moco: dict | None, translational: list[str], tracked) -> dict:
    """predict_2d.yaml: sinew from its tracking solution `tracked` and from its default guess; Moco
    (capped) from its tracking solution. Coordinates compared on normalised time (the durations
    differ)."""
    res = {"sinew_from_tracking": run_sinew_predict(args.intervals, tracked),
           "sinew_from_default": run_sinew_predict(args.intervals)}
    for k in ("sinew_from_tracking", "sinew_from_default"):
        print(f"sinew predictive ({k}): {res[k]['status']}, {res[k]['wall_s']:.1f} s", flush=True)
    if moco is not None:
        res["moco_from_tracking"] = run_moco(args.intervals, args.moco_predict_max_wall_time,
                                             args.moco_interpolate_control_midpoints, moco["solution_file"])
        print(f"Moco predictive: {res['moco_from_tracking']['status']}", flush=True)
    print()
    print("| predictive | guess | status | wall s | iterations | objective | half-cycle duration s | metrics |")
    print("|---|---|---|---|---|---|---|---|")
    for k, r in res.items():
        if "objective" not in r:
            print(f"| {k} | tracking solution | {r['status']} | - | - | - | - | - |")
            continue
        wall = f"{r['wall_s']:.1f}" + (f" (build {r['build_s']:.1f}, solve {r['solve_s']:.1f})" if "build_s" in r else "")
        m = r.get("metrics", {})
        metrics = ", ".join(f"{n} {m[n]:.3g}" for n in ("average_speed_mps", "stride_length_m", "stance_fraction",
                                                         "peak_vertical_grf_bw", "peak_hip_joint_reaction_bw",
                                                         "peak_knee_joint_reaction_bw") if n in m)
        status = "converged" if r["success"] else f"not converged ({r['status']})"
        print(f"| {k} | {'default' if k.endswith('default') else 'tracking solution'} | {status} | {wall} | "
              f"{r['iterations']} | {r['objective']:.6g} | {r['time'][-1] - r['time'][0]:.4f} | {metrics} |")
    if "moco_from_tracking" in res and "time" in res["moco_from_tracking"]:
        grid = np.linspace(0.0, 1.0, 2 * args.intervals + 1)
        for k in ("sinew_from_tracking", "sinew_from_default"):
            c = compare(_normalized(res[k]), _normalized(res["moco_from_tracking"]), grid, translational)
            res[f"{k}_vs_moco"] = {key: c[key] for key in ("coordinates", "rotations_overall_deg",
                                                           "translations_overall_mm")}
            m = res["moco_from_tracking"]
            res[f"{k}_vs_moco"].update({"speed_ratio_moco_over_sinew": m["wall_s"] / res[k]["wall_s"],
                                        "objective_relative_difference": (res[k]["objective"] - m["objective"])
                                        / m["objective"]})
            print(f"{k} vs Moco: rotations RMS {c['rotations_overall_deg']:.2f} deg, translations "
                  f"{c['translations_overall_mm']:.1f} mm (normalised time); Moco/sinew wall time "
                  f"{res[f'{k}_vs_moco']['speed_ratio_moco_over_sinew']:.1f}x; objective difference "
                  f"{100 * res[f'{k}_vs_moco']['objective_relative_difference']:+.2f}%")
    return res


if __name__ == "__main__":
    main()
