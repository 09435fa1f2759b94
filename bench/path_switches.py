"""The ConditionalPathPoint switches of the shipped OpenSim models and their gate bands.

Prints the table of docs/paths.md ("The switches inside the coordinate ranges"): per switch
inside its coordinate's range (right side), OpenSim's switch, sinew's band (centre ±
half-width, rad), the largest length jump Δ sampled in the band (mm) and the largest amount by
which the moment arm leaves the interval between OpenSim's moment arms with and without the
point (mm; ocp/model/paths.py, MusclePaths.switches). Writes bench/path_switches.json.

    .venv/bin/python bench/path_switches.py
"""
from __future__ import annotations

import dataclasses
import json
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before bench/: bench/ocp.py must not shadow the ocp package

from ocp.model.osim import UnsupportedOsimWarning, load_osim  # noqa: E402
from ocp.model.paths import MusclePaths  # noqa: E402
from ocp.model.skeleton import Skeleton  # noqa: E402

MODELS = ["2D_gait", "gait10dof18musc", "gait2354_simbody"]


def main() -> None:
    rows = []
    print("| model | muscle (point) | coordinate, switch at | band centre ± half-width | largest Δ in band (mm) "
          "| moment arm beyond both sides, sampled (mm) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name in MODELS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnsupportedOsimWarning)
            spec = load_osim(ROOT / "models" / "opensim" / f"{name}.osim")
        for s in MusclePaths(Skeleton(spec)).switches:
            rows.append({"model": name, **dataclasses.asdict(s)})
            if s.muscle.endswith("_l") or not s.in_range:
                continue
            print(f"| {name} | {s.muscle[:-2]} ({s.point.replace('_r', '')}) | {s.coordinate[:-2]} {s.at:+.3f} "
                  f"| {s.centre:+.3f} ± {s.half_width:.3f} | {s.jump_mm:.2f} | {s.excess_mm:.1f} |")
    (ROOT / "bench" / "path_switches.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
