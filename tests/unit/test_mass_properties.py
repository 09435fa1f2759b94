"""Mesh mass properties (ocp.model.mass_properties) against closed-form solids.

A box and a faceted cylinder (a regular n-gon prism, which is what a cylinder mesh really is)
have closed-form mass, centre of mass and inertia, and trimesh's polyhedral integrals are exact
for polyhedra, so they must agree to rounding (1e-9 relative is asked; ~1e-15 is seen).

File formats: STL stores float32 coordinates. The box's dimensions are short binary fractions,
exact in float32, so it goes through STL unchanged. A cylinder's vertices (R cos(2 pi k/n), ...)
are not, so STL would move them by ~1e-8 relative and the inertia by ~1e-7; the cylinder is
therefore written as OBJ with every float in full (repr) precision, which trimesh reads back as
the same float64 values, and separately as STL with a float32-sized tolerance.
"""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from ocp.errors import InputError
from ocp.model import mass_properties as mp
from ocp.model.mass_properties import MassProperties, mesh_mass_properties

MESHES = Path(__file__).resolve().parents[1] / "data" / "meshes"
DENSITY = 1100.0  # kg/m^3, about that of muscle
RTOL = 1e-9

needs_networkx = pytest.mark.skipif(importlib.util.find_spec("networkx") is None,
                                    reason="trimesh's repair functions need networkx")


# ---------------------------------------------------------------------------------------------
# Closed forms and helpers
# ---------------------------------------------------------------------------------------------
def box_inertia(extents, density: float) -> tuple[float, np.ndarray]:
    """Mass [kg] and inertia about the centre [kg m^2] of a solid box a x b x c [m]."""
    a, b, c = extents
    mass = density * a * b * c
    return mass, mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def prism_inertia(sections: int, radius: float, height: float, density: float) -> tuple[float, np.ndarray]:
    """Mass [kg] and inertia about the centroid [kg m^2] of a regular n-gon prism along z.

    The n-gon of circumradius R is n triangles (centre, two adjacent vertices) of area
    R^2 sin(t)/2, t = 2 pi/n; a triangle with a vertex at the origin and the others at p, q has
    polar moment A (p.p + p.q + q.q)/6. So the polygon has area n R^2 sin(t)/2 and polar moment
    J = n R^4 sin(t) (2 + cos(t))/12, split equally between x and y for n >= 3 by symmetry.
    """
    t = 2.0 * math.pi / sections
    area = 0.5 * sections * radius**2 * math.sin(t)
    polar = sections * radius**4 * math.sin(t) * (2.0 + math.cos(t)) / 12.0
    mass = density * area * height
    transverse = density * height * polar / 2.0 + mass * height**2 / 12.0
    return mass, np.diag([transverse, transverse, density * height * polar])


def write_obj(mesh: trimesh.Trimesh, path: Path) -> Path:
    """Write vertices and faces as OBJ with every float at full precision (repr round-trips)."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in mesh.vertices.tolist()]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces.tolist()]
    path.write_text("\n".join(lines) + "\n")
    return path


def assert_mass_properties(props: MassProperties, mass: float, com, inertia, rtol: float = RTOL) -> None:
    """Mass and inertia to `rtol` relative (inertia norm-wise), com to `rtol` of the mesh size."""
    inertia = np.asarray(inertia)
    assert isinstance(props, MassProperties)
    assert props.mass == pytest.approx(mass, rel=rtol)
    scale = max(1.0, float(np.max(np.abs(com))))
    np.testing.assert_allclose(props.com, com, rtol=0, atol=rtol * scale)
    np.testing.assert_allclose(props.inertia, inertia, rtol=0, atol=rtol * np.max(np.abs(inertia)))
    assert np.array_equal(np.asarray(props.inertia), np.asarray(props.inertia).T)


def rotation(axis, angle: float) -> np.ndarray:
    return trimesh.transformations.rotation_matrix(angle, axis)[:3, :3]


# ---------------------------------------------------------------------------------------------
# Closed-form solids
# ---------------------------------------------------------------------------------------------
def test_box_through_stl_matches_closed_form(tmp_path):
    extents = (0.375, 0.25, 0.0625)  # m, exact in float32
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=extents).export(path)
    mass, inertia = box_inertia(extents, DENSITY)
    assert_mass_properties(mesh_mass_properties(path, DENSITY), mass, [0.0, 0.0, 0.0], inertia)


@pytest.mark.parametrize("sections", [3, 7, 64, 512])
def test_cylinder_through_obj_matches_faceted_prism(tmp_path, sections):
    radius, height = 0.045, 0.31  # m
    mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=sections)
    path = write_obj(mesh, tmp_path / "cylinder.obj")
    mass, inertia = prism_inertia(sections, radius, height, DENSITY)
    assert_mass_properties(mesh_mass_properties(path, DENSITY), mass, [0.0, 0.0, 0.0], inertia)


def test_cylinder_through_stl_is_float32_accurate(tmp_path):
    radius, height, sections = 0.045, 0.31, 128
    path = tmp_path / "cylinder.stl"
    trimesh.creation.cylinder(radius=radius, height=height, sections=sections).export(path)
    mass, inertia = prism_inertia(sections, radius, height, DENSITY)
    props = mesh_mass_properties(path, DENSITY)
    assert_mass_properties(props, mass, [0.0, 0.0, 0.0], inertia, rtol=1e-6)
    error = np.max(np.abs(np.asarray(props.inertia) - inertia)) / np.max(inertia)
    assert error > 1e-9  # float32 vertices: ~1.5e-8 here, hence OBJ for the 1e-9 test above
    # ... and the faceted prism is far from the round cylinder at this section count:
    assert mass == pytest.approx(DENSITY * math.pi * radius**2 * height, rel=1e-3)
    assert mass != pytest.approx(DENSITY * math.pi * radius**2 * height, rel=1e-5)


def test_offset_rotated_box_gives_its_centre_and_rotated_inertia(tmp_path):
    """trimesh's convention checked: com in mesh coordinates; inertia about the com (so a
    translation leaves it unchanged) in the mesh axes (so a rotation R gives R I R^T)."""
    extents, centre = (0.3, 0.12, 0.07), np.array([0.41, -0.23, 1.7])
    R = rotation([1.0, 2.0, -0.5], 0.83)
    transform = np.eye(4)
    transform[:3, :3], transform[:3, 3] = R, centre
    path = write_obj(trimesh.creation.box(extents=extents, transform=transform), tmp_path / "moved_box.obj")
    mass, inertia = box_inertia(extents, DENSITY)
    props = mesh_mass_properties(path, DENSITY)
    assert_mass_properties(props, mass, centre, R @ inertia @ R.T)
    assert np.max(np.abs(np.asarray(props.inertia) - np.diag(np.diag(props.inertia)))) > 1e-3 * np.max(inertia)


def test_mass_and_inertia_scale_with_density(tmp_path):
    path = MESHES / "box.stl"
    light, heavy = mesh_mass_properties(path, 1.0), mesh_mass_properties(path, 2500.0)
    assert heavy.mass == pytest.approx(2500.0 * light.mass, rel=1e-15)
    np.testing.assert_allclose(heavy.inertia, 2500.0 * np.asarray(light.inertia), rtol=1e-15, atol=0)
    assert heavy.com == light.com


# ---------------------------------------------------------------------------------------------
# The shipped meshes (tests/data/meshes, written by make_meshes.py)
# ---------------------------------------------------------------------------------------------
def test_shipped_box_matches_closed_form():
    from importlib import util

    spec = util.spec_from_file_location("make_meshes", MESHES / "make_meshes.py")
    make_meshes = util.module_from_spec(spec)
    spec.loader.exec_module(make_meshes)
    mass, inertia = box_inertia(make_meshes.BOX_EXTENTS, DENSITY)
    props = mesh_mass_properties(MESHES / "box.stl", DENSITY, where="bodies.box.mesh")
    assert_mass_properties(props, mass, make_meshes.BOX_CENTRE, inertia)
    assert props.mass == DENSITY * 0.015625  # exact: every coordinate is a short binary fraction


def test_shipped_open_box_is_rejected_with_a_clear_message():
    where = "models/leg/model.yaml: bodies.thigh.mesh"
    with pytest.raises(InputError, match=r"not watertight \(4 open edges") as info:
        mesh_mass_properties(MESHES / "open_box.stl", DENSITY, where=where)
    assert info.value.where == where
    assert "`repair_mesh: true` attempts trimesh's fill_holes/fix_normals" in info.value.message


@needs_networkx
def test_repair_closes_the_open_box():
    mass, inertia = box_inertia((0.5, 0.25, 0.125), DENSITY)
    props = mesh_mass_properties(MESHES / "open_box.stl", DENSITY, repair=True)
    assert_mass_properties(props, mass, (0.125, -0.25, 0.5), inertia)


@needs_networkx
def test_repair_that_leaves_a_hole_still_raises(tmp_path):
    """An open tube: its 32-gon ends are too big for fill_holes (it fills triangles and quads)."""
    cylinder = trimesh.creation.cylinder(radius=0.05, height=0.2, sections=32)
    tube = trimesh.Trimesh(cylinder.vertices, cylinder.faces[np.abs(cylinder.face_normals[:, 2]) < 0.5])
    path = write_obj(tube, tmp_path / "tube.obj")
    with pytest.raises(InputError, match="not watertight .* even after repair"):
        mesh_mass_properties(path, DENSITY, repair=True, where="tube")


@needs_networkx
def test_inward_normals_are_rejected_unless_repaired(tmp_path):
    inverted = trimesh.creation.box(extents=(0.5, 0.25, 0.125))
    inverted.invert()
    path = write_obj(inverted, tmp_path / "inverted.obj")
    with pytest.raises(InputError, match="normals point inward .*`repair_mesh: true`"):
        mesh_mass_properties(path, DENSITY)
    mass, inertia = box_inertia((0.5, 0.25, 0.125), DENSITY)
    assert_mass_properties(mesh_mass_properties(path, DENSITY, repair=True), mass, [0.0, 0.0, 0.0], inertia)


def test_repair_without_networkx_says_so(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(mp.importlib.util, "find_spec", lambda name, *a: None if name == "networkx" else real(name, *a))
    with pytest.raises(InputError, match="repair needs the networkx package"):
        mesh_mass_properties(MESHES / "open_box.stl", DENSITY, repair=True)


# ---------------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("density", [0.0, -1000.0, math.nan, math.inf, True, "1000"])
def test_bad_density_is_rejected(density):
    with pytest.raises(InputError, match=r"density must be a positive number \(kg/m\^3\)") as info:
        mesh_mass_properties(MESHES / "box.stl", density, where="bodies.box.density")
    assert info.value.where == "bodies.box.density"


def test_missing_and_unreadable_files_are_rejected(tmp_path):
    with pytest.raises(InputError, match="mesh file not found"):
        mesh_mass_properties(tmp_path / "nope.stl", DENSITY)
    garbage = tmp_path / "garbage.stl"
    garbage.write_bytes(b"not a mesh at all")
    with pytest.raises(InputError, match=f"{garbage}: (cannot read mesh file|mesh file .* holds no triangles)"):
        mesh_mass_properties(garbage, DENSITY)


def test_flat_closed_mesh_has_no_volume(tmp_path):
    """Two triangles back to back: watertight and consistently wound, but no volume."""
    flat = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 1]], process=False)
    path = write_obj(flat, tmp_path / "flat.obj")
    with pytest.raises(InputError, match=r"mesh encloses no volume \(0 m\^3\)"):
        mesh_mass_properties(path, DENSITY)
