"""Write the small test meshes next to this script: ``python tests/data/meshes/make_meshes.py``.

- ``box.stl``: a closed box, 0.5 x 0.25 x 0.125 m, centred at (0.125, -0.25, 0.5) m. Every
  vertex coordinate is a short binary fraction, so STL's float32 storage keeps it exactly and
  the analytic mass properties hold to rounding: volume 0.015625 m^3, and about the centre
  ``I = m / 12 * diag(b^2 + c^2, a^2 + c^2, a^2 + b^2)``.
- ``open_box.stl``: the same box without its +z face (two triangles), so it is not watertight;
  the hole is a quad, which trimesh's ``repair.fill_holes`` can close.

Binary STL written by trimesh is deterministic (the 80-byte header is zeros), so running this
again reproduces the files byte for byte.
"""
from __future__ import annotations

from pathlib import Path

import trimesh

HERE = Path(__file__).resolve().parent
BOX_EXTENTS = (0.5, 0.25, 0.125)  # m
BOX_CENTRE = (0.125, -0.25, 0.5)  # m


def box() -> trimesh.Trimesh:
    """The closed box of ``box.stl``."""
    return trimesh.creation.box(extents=BOX_EXTENTS, transform=trimesh.transformations.translation_matrix(BOX_CENTRE))


def open_box() -> trimesh.Trimesh:
    """The box without the two triangles of its +z face."""
    closed = box()
    keep = closed.face_normals[:, 2] < 0.5
    return trimesh.Trimesh(closed.vertices, closed.faces[keep], process=False)


def main() -> None:
    for name, mesh in (("box.stl", box()), ("open_box.stl", open_box())):
        mesh.export(HERE / name, file_type="stl")
        print(f"wrote {HERE / name}: {len(mesh.faces)} triangles, watertight: {mesh.is_watertight}")


if __name__ == "__main__":
    main()
