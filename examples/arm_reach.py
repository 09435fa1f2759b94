"""Arm reach (problems/arm/reach.yaml): OpenSim's arm26 (2 coordinates, 6 muscles) reaching in
1 s with minimum effort; peak activations and a muscle force taken from the model outputs."""
import numpy as np

import ocp

result = ocp.load_problem("arm/reach").solve()
assert result.success, result.status
muscles = [n.split("/")[2] for n in result.names() if n.startswith("/muscle/") and n.endswith("/activation")]
for m in muscles:
    a = result.sample(f"/muscle/{m}/activation", np.linspace(0.0, 1.0, 101))
    print(f"{m:8s} peak activation {a.max():.3f} at {0.01 * a.argmax():.2f} s")
forces = [n for n in result.names() if n.endswith("/tendon_force")]
print("model outputs with tendon forces (N):", forces[:3], "...")
result.plot([f"/muscle/{m}/activation" for m in muscles], path="arm_reach_activations.png")
