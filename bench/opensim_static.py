"""OpenSim side of the static-optimisation comparison (run with a Python that has opensim; it must
not import casadi, so it imports nothing of sinew). Reads a JSON request on stdin:

    {"model", "coordinates", "external_loads": paths; "lowpass_hz": Hz; "time": [t0, t1] s;
     "physiology": bool; "tolerance": OpenSim's convergence criterion; "reserve_optimal_force"}

adds one CoordinateActuator ``reserve_<c>`` (that optimal force, unbounded control) per
coordinate through a force-set file, runs AnalyzeTool with StaticOptimization (exponent 2) and
prints, after ``@@JSON@@``: the activations per actuator at the analysed times, the wall time of
``AnalyzeTool.run()``, the frames at which OpenSim's optimizer reported no solution, and the
kinematics StaticOptimization used (q and u of its states storage, and u's quintic GCV spline
derivative, at those times). Used by tests/integration/test_static.py and
bench/static_vs_opensim.py.
"""
import json, sys, os, tempfile, math, time
import opensim as osim
req = json.load(sys.stdin)
out = tempfile.mkdtemp()
base = osim.Model(req["model"])
coords = [base.getCoordinateSet().get(i).getName() for i in range(base.getCoordinateSet().getSize())]
forces = "".join(f"<CoordinateActuator name=\"reserve_{c}\"><coordinate>{c}</coordinate>"
                 f"<optimal_force>{req['reserve_optimal_force']}</optimal_force><min_control>-Inf</min_control>"
                 f"<max_control>Inf</max_control></CoordinateActuator>" for c in coords)
reserves = os.path.join(out, "reserves.xml")
open(reserves, "w").write(f'<?xml version="1.0" encoding="UTF-8" ?><OpenSimDocument Version="40000">'
                          f'<ForceSet name="reserves"><objects>{forces}</objects></ForceSet></OpenSimDocument>')
tool = osim.AnalyzeTool()
tool.setName("so")
tool.setModelFilename(req["model"])
tool.setReplaceForceSet(False)
files = osim.ArrayStr(); files.append(reserves); tool.setForceSetFiles(files)
tool.setCoordinatesFileName(req["coordinates"])
tool.setLowpassCutoffFrequency(req["lowpass_hz"])
tool.setInitialTime(req["time"][0]); tool.setFinalTime(req["time"][1])
tool.setExternalLoadsFileName(req["external_loads"])
tool.setResultsDir(out)
so = osim.StaticOptimization()
so.setUseMusclePhysiology(req["physiology"])
so.setActivationExponent(2.0)
so.setConvergenceCriterion(req["tolerance"])
so.setMaxIterations(1000)
tool.getAnalysisSet().cloneAndAppend(so)
setup = os.path.join(out, "setup.xml")
tool.printToXML(setup)
log = os.path.join(out, "opensim.log")  # OpenSim's messages (stdout, fd 1) go to this file during the run
sys.stdout.flush()
saved, sink = os.dup(1), os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
os.dup2(sink, 1)
try:
    t0 = time.perf_counter()
    run_tool = osim.AnalyzeTool(setup)
    ok = run_tool.run()
    wall = time.perf_counter() - t0
finally:
    os.dup2(saved, 1)
    os.close(sink)
table = osim.TimeSeriesTable(os.path.join(out, "so_StaticOptimization_activation.sto"))
times = list(table.getIndependentColumn())
acts = {l: list(table.getDependentColumn(l).to_numpy()) for l in table.getColumnLabels()}
# the kinematics StaticOptimization used: the states storage and its quintic GCV spline derivative
m2 = osim.Model(req["model"])
s = m2.initSystem()
t2 = osim.AnalyzeTool(m2)
t2.setCoordinatesFileName(req["coordinates"]); t2.setLowpassCutoffFrequency(req["lowpass_hz"])
t2.setInitialTime(req["time"][0]); t2.setFinalTime(req["time"][1])
t2.loadStatesFromFile(s)
states = t2.getStatesStorage()
spl = osim.GCVSplineSet(5, states)
labels = [states.getColumnLabels().get(i) for i in range(states.getColumnLabels().getSize())]
kin = {}
for c in coords:
    j = m2.getCoordinateSet().get(c).getJoint().getName()
    qi = labels.index(f"/jointset/{j}/{c}/value") - 1
    ui = labels.index(f"/jointset/{j}/{c}/speed") - 1
    d1 = osim.StdVectorInt(); d1.push_back(0)
    kin[c] = {"q": [spl.get(qi).calcValue(osim.Vector(1, t)) for t in times],
              "u": [spl.get(ui).calcValue(osim.Vector(1, t)) for t in times],
              "udot": [spl.get(ui).calcDerivative(d1, osim.Vector(1, t)) for t in times]}
failed = [float(line.split("time =")[1].strip().rstrip("."))  # "... could not find a solution at time = 1.2."
          for line in open(log) if "could not find a solution" in line]
print("@@JSON@@" + json.dumps({"ok": bool(ok), "wall_time_s": wall, "time": times, "activations": acts,
                               "no_solution_times": failed, "kinematics": kin}))
