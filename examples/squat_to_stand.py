"""Squat to stand (problems/squat/squat_to_stand_torque.yaml), torque-driven as in Moco's
example: solved into a run directory (as `sinew solve` writes it), reopened with load_run, and
given its report page."""
import ocp

written = ocp.load_problem("squat/squat_to_stand_torque").solve(out="results")
assert written.success, written.status
run = ocp.load_run(written.run_dir)  # the same results, read back from the folder
print(run)
print("knee angle (rad) at 0, 0.5, 1 s:", run.sample("/q/knee_angle_r", [0.0, 0.5, 1.0]).round(3))
print("report:", run.report())
