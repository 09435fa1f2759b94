"""OpenSim side of the muscle-redundancy comparison: MocoInverse on a walk (run with a Python that
has opensim; it imports nothing of sinew, which cannot share a process with it). Reads a JSON
request on stdin:

    {"model", "coordinates", "external_loads": paths; "lowpass_hz": Hz; "time": [t0, t1] s;
     "mesh_interval": s; "reserve_optimal_force"; "tolerance": convergence and constraint;
     "guess_activation": optional, see below}

and builds MocoInverse as OpenSim's example does: the model with its external loads, tendon
compliance ignored, muscles replaced by DeGrooteFregly2016, reserves of that optimal force on
every coordinate; the coordinates low-passed and given as absolute state names. It prints,
after ``@@JSON@@``: the wall time of ``solve()``, the solver's iterations and status, the
objective, and the activations at the mesh times.

Without ``guess_activation`` it times ``MocoInverse.solve()`` from Moco's own guess (bounds
midpoints: activations and excitations 0.505, reserves 0). With it, the same problem is taken
from ``MocoInverse.initialize()`` and ``MocoStudy.solve()`` is timed from that guess with every
muscle activation and excitation set to ``guess_activation`` (sinew's default guess is 0.05),
so both tools can start from one guess (DECISIONS.md).
"""
import json
import sys
import time

import opensim as osim

req = json.load(sys.stdin)
osim.Logger.setLevelString("error")
processor = osim.ModelProcessor(req["model"])
processor.append(osim.ModOpAddExternalLoads(req["external_loads"]))
processor.append(osim.ModOpIgnoreTendonCompliance())
processor.append(osim.ModOpReplaceMusclesWithDeGrooteFregly2016())
processor.append(osim.ModOpAddReserves(req["reserve_optimal_force"]))
kinematics = osim.TableProcessor(req["coordinates"])
kinematics.append(osim.TabOpLowPassFilter(req["lowpass_hz"]))
kinematics.append(osim.TabOpUseAbsoluteStateNames())
inverse = osim.MocoInverse()
inverse.setModel(processor)
inverse.setKinematics(kinematics)
inverse.set_initial_time(req["time"][0])
inverse.set_final_time(req["time"][1])
inverse.set_mesh_interval(req["mesh_interval"])
inverse.set_kinematics_allow_extra_columns(True)
inverse.set_convergence_tolerance(req["tolerance"])
inverse.set_constraint_tolerance(req["tolerance"])
if req.get("guess_activation") is None:
    t0 = time.perf_counter()
    result = inverse.solve()  # kept: getMocoSolution() returns a reference into it
    solution = result.getMocoSolution()
    wall = time.perf_counter() - t0
else:
    study = inverse.initialize()
    solver = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
    solver.resetProblem(study.getProblem())  # createGuess needs the problem (it crashes without)
    guess = solver.createGuess("bounds")
    value = osim.Vector(guess.getNumTimes(), float(req["guess_activation"]))
    for name in guess.getStateNames():
        if name.endswith("/activation"):
            guess.setState(name, value)
    for name in guess.getControlNames():
        if "/reserve_" not in name:
            guess.setControl(name, value)
    solver.setGuess(guess)
    t0 = time.perf_counter()
    solution = study.solve()
    wall = time.perf_counter() - t0
solution.unseal()
times = list(solution.getTimeMat())
acts = {}
for name in solution.getStateNames():
    if name.endswith("/activation"):
        acts[name.split("/")[2]] = list(solution.getStateMat(name))
print("@@JSON@@" + json.dumps({"wall_time_s": wall, "iterations": int(solution.getNumIterations()),
                               "status": solution.getStatus(), "success": bool(solution.success()),
                               "objective": float(solution.getObjective()), "time": times, "activations": acts}))
