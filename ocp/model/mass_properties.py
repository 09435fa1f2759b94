"""Mass, centre of mass and inertia of a uniform-density solid bounded by a triangle mesh.

The mesh file (STL, OBJ, PLY, ... anything ``trimesh.load`` reads) must be in metres; the
density is in kg/m^3. The results are in SI units and in the mesh's own axes:

- mass [kg],
- centre of mass [m], in mesh coordinates,
- inertia [kg m^2] about the centre of mass, axes parallel to the mesh axes.

They come from ``trimesh`` (``Trimesh.mass_properties``, the polyhedral mass-property integrals
of Eberly's "Polyhedral Mass Properties"), which are exact for the polyhedron the mesh bounds:
``center_mass`` is in mesh coordinates, ``moment_inertia`` is taken about ``center_mass`` with
axes aligned with the mesh axes, and both mass and inertia are the volume integrals times the
mesh's ``density`` (trimesh's default density is 1, so it must be set).

The integrals are only meaningful for a closed (watertight) surface whose faces are wound
consistently with outward normals, so other meshes are rejected. ``repair=True`` (the model
file's ``repair_mesh: true``) first runs trimesh's ``repair.fill_holes`` (closes holes that a
triangle or a quad can fill) and ``repair.fix_normals`` (makes the winding consistent and the
normals point outward); the mesh is still rejected if it is not closed afterwards. Both need the
``networkx`` package.

Note that STL stores coordinates as float32: vertices are rounded to about 7 significant digits
when a mesh is written as STL, whatever precision it was made with.
"""
from __future__ import annotations

import importlib.util
import math
import numbers
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["MassProperties", "mesh_mass_properties"]


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body mass properties of a uniform solid.

    Attributes
    ----------
    mass : float
        Mass [kg].
    com : tuple of 3 float
        Centre of mass [m], in mesh coordinates.
    inertia : tuple of 3 tuples of 3 float
        Inertia matrix [kg m^2] about the centre of mass, in the mesh axes (symmetric).
    """

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def mesh_mass_properties(path: str | Path, density: float, *, repair: bool = False,
                         where: str = "") -> MassProperties:
    """Mass properties of the solid bounded by a mesh file, of uniform density.

    Parameters
    ----------
    path : str or Path
        Mesh file in metres (STL, OBJ, PLY, ...; anything ``trimesh.load`` reads).
    density : float
        Density [kg/m^3], finite and positive.
    repair : bool
        Try trimesh's ``repair.fill_holes`` and ``repair.fix_normals`` before the checks
        (needs ``networkx``). Default False: the mesh is used as it is.
    where : str
        Location for error messages, e.g. ``"models/leg/model.yaml: bodies.thigh.mesh"``;
        defaults to the path.

    Returns
    -------
    MassProperties
        Mass [kg], centre of mass [m] and inertia about it [kg m^2], in the mesh axes.

    Raises
    ------
    InputError
        Density not a positive finite number; file missing or unreadable; no faces; mesh not
        watertight (even after a repair, with ``repair=True``); inconsistent winding or inward
        normals; zero volume.
    """
    where = where or str(path)
    density = _check_density(density, where)
    mesh = _load_mesh(Path(path), where)
    if repair:
        _repair(mesh, where)
    _check_closed_volume(mesh, where, repair)
    mesh.density = density
    props = mesh.mass_properties
    inertia = np.asarray(props.inertia, dtype=float)  # trimesh fills it symmetric
    return MassProperties(
        mass=float(props.mass),
        com=tuple(float(c) for c in props.center_mass),
        inertia=tuple(tuple(float(v) + 0.0 for v in row) for row in inertia),  # + 0.0: no -0.0
    )


def _check_density(density: float, where: str) -> float:
    """``density`` as a float, if it is a positive finite number [kg/m^3]."""
    if isinstance(density, bool) or not isinstance(density, numbers.Real) \
            or not math.isfinite(density) or density <= 0.0:
        raise InputError(where, f"density must be a positive number (kg/m^3), got {density!r}")
    return float(density)


def _load_mesh(path: Path, where: str):
    """The mesh in ``path`` as one ``trimesh.Trimesh`` (duplicate vertices merged)."""
    import trimesh  # imported here: only models with mesh bodies need it

    if not path.is_file():
        raise InputError(where, f"mesh file not found: {path}")
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as error:  # trimesh raises many types for unreadable files
        raise InputError(where, f"cannot read mesh file {path}: {error}") from error
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(where, f"mesh file {path} holds no triangles")
    bad = ~np.all(np.isfinite(mesh.vertices), axis=1)
    if bad.any():  # processing would drop their faces silently (and a repair close the hole)
        raise InputError(where, f"mesh file {path} has {int(bad.sum())} vertices with non-finite coordinates")
    mesh.process()
    return mesh


def _repair(mesh, where: str) -> None:
    """trimesh's fill_holes and fix_normals, in place."""
    import trimesh

    if importlib.util.find_spec("networkx") is None:
        raise InputError(where, "repair needs the networkx package (trimesh uses it to fill holes and fix "
                                "normals): pip install networkx, or repair the mesh in a mesh editor")
    trimesh.repair.fill_holes(mesh)
    trimesh.repair.fix_normals(mesh)


def _check_closed_volume(mesh, where: str, repaired: bool) -> None:
    """Reject meshes whose volume integrals are meaningless (open, badly wound, flat)."""
    hint = ("even after repair (trimesh fill_holes and fix_normals); fix the mesh in a mesh editor" if repaired
            else "`repair_mesh: true` attempts trimesh's fill_holes/fix_normals")
    if not mesh.is_watertight:
        _, uses = np.unique(mesh.edges_sorted, axis=0, return_counts=True)
        raise InputError(where, f"mesh is not watertight ({int(np.sum(uses == 1))} open edges, "
                                f"{int(np.sum(uses > 2))} edges shared by more than two faces), so its volume "
                                f"and inertia are undefined; {hint}")
    if not mesh.is_winding_consistent:
        raise InputError(where, f"mesh faces are not wound consistently; {hint}")
    with np.errstate(divide="ignore", invalid="ignore"):  # trimesh divides by the volume for the com
        volume = float(mesh.volume)
    if abs(volume) <= 1e-9 * float(np.prod(mesh.extents)):
        raise InputError(where, f"mesh encloses no volume ({volume:.3g} m^3)")
    if volume < 0.0:
        raise InputError(where, f"mesh normals point inward (volume {volume:.3g} m^3); {hint}")
