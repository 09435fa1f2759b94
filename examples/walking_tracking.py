"""Tracking walking (problems/gait/track_2d.yaml): a planar 9-coordinate, 18-muscle model
tracking half a gait cycle of measured joint angles and ground reactions, on a coarse mesh."""
import numpy as np

import ocp

problem = ocp.load_problem("gait/track_2d")
problem["mesh.intervals"] = 10   # the file: 50
result = problem.solve()
assert result.success, result.status
print({k: v for k, v in result.metrics.items() if not isinstance(v, dict)})
t = np.linspace(0.0, result.summary["final_time"], 5)
print("knee angle (deg) over the half cycle:", np.degrees(result.sample("/q/knee_angle_r", t)).round(1))
result.plot(["/q/hip_flexion_r", "/q/knee_angle_r", "/q/ankle_angle_r"], path="walking_angles.png")
