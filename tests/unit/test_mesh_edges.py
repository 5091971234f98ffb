"""Mesh roofs at their edges: winding, twisted quads, and the inputs that must
be one-line errors (DESIGN §8, §11)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from snowslide.config import Scenario, ScenarioError
from snowslide.kernels.surfaces import Mesh, nearest_mesh_faces
from snowslide.scene.build import build_scene
from snowslide.scene.mesh import roof_from_arrays
from snowslide.scene.mesh.grid import triangle_grid
from snowslide.scene.mesh.roof import roof_geometry

# a 6 x 5 m quad at z = 3, tilted 30 degrees about x
C, S = np.cos(np.radians(30.0)), np.sin(np.radians(30.0))
QUAD = np.array([(0, 0, 3), (6, 0, 3), (6, -5 * C, 3 + 5 * S), (0, -5 * C, 3 + 5 * S)])


def test_on_roof_whatever_the_winding():
    """A single-sided sheet exported upside down (triangles wound downward)
    still holds snow, and a centre above it is on the roof."""
    for tri in ([(0, 1, 2), (0, 2, 3)], [(0, 2, 1), (0, 3, 2)]):
        geo = roof_geometry(roof_from_arrays(QUAD, tri))
        above = QUAD.mean(axis=0) + 0.1 * geo.normal[0]
        below = QUAD.mean(axis=0) - 0.1 * geo.normal[0]
        assert geo.normal[0, 2] > 0.0
        assert geo.covers(np.array([above, below])).tolist() == [True, False]


def test_a_twisted_quad_is_found_from_each_triangles_own_plane():
    """One corner 1.5 mm off the plane of the others (within the facet
    tolerance, so one surface): a centre 0.99 r from a triangle touches it,
    though it is more than r from the surface's mean plane."""
    v = QUAD.astype(float).copy()
    v[2, 2] += 0.0015
    roof = roof_from_arrays(v, [(0, 1, 2), (0, 2, 3)])
    geo = roof_geometry(roof)
    assert geo.n_faces == 1
    r = 0.03
    grid = triangle_grid(roof, 2 * r, reach=r)
    for t in range(2):
        corners = geo.tri[t]
        n = geo.tri_normal[t]
        p = corners.mean(axis=0) + 0.99 * r * n
        mesh = Mesh(geo.tri, geo.tri_face, geo.tri_normal, grid.lo, grid.shape,
                    1 / (2 * r), grid.cell_ptr, grid.cell_tri)  # fmt: skip
        got = nearest_mesh_faces((p[0], p[1], p[2]), r, mesh, geo.normal)
        assert got.face == 0
        assert got.point.distance == pytest.approx(0.99 * r, rel=1e-9)


def _mesh_scenario(tmp_path, **sets):
    path = tmp_path / "roof.obj"
    lines = [f"v {x} {y} {z}" for x, y, z in QUAD]
    lines += ["g roof", "usemtl metal", "f 1 2 3", "f 1 3 4"]
    path.write_text("\n".join(lines) + "\n")
    base = {"roof.shape": "mesh", "roof.mesh": str(path), "snowpack.radius": 0.2}
    return Scenario().with_overrides({**base, **sets})


@pytest.mark.parametrize(
    ("sets", "text"),
    [
        ({"materials.metal.like": ["metal"]}, "materials.metal.like = ['metal']"),
        ({"snowpack.radius": 0.002}, "contact cells"),
        ({"materials.rof.like": "metal"}, "[materials.rof] names no surface"),
    ],
)
def test_bad_mesh_inputs_are_one_line_errors(tmp_path, sets, text):
    sc = _mesh_scenario(tmp_path)
    with pytest.raises(ScenarioError) as info:
        build_scene(sc.with_overrides(sets))
    assert text in str(info.value) and "\n" not in str(info.value)


def test_materials_on_a_built_in_roof_are_refused():
    with pytest.raises(ScenarioError, match=r"materials name the surfaces of a mesh"):
        Scenario().with_overrides({"materials.metal.mu_static": 0.3}).resolved()


def test_a_mesh_path_from_the_command_line_is_the_shells(tmp_path):
    sc = _mesh_scenario(tmp_path)
    here = os.getcwd()
    try:
        os.chdir(tmp_path)
        moved = sc.with_overrides({"roof.mesh": "roof.obj"})
    finally:
        os.chdir(here)
    assert moved.roof.mesh == str(tmp_path / "roof.obj")
    assert build_scene(moved).model.roof.is_mesh


def test_a_rail_on_a_hip_stops_at_the_facets_edges(tmp_path):
    """A rail on a triangular (hip) facet spans the facet along its level
    line, not the facet's bounding rectangle: halfway up, half the eave."""
    from snowslide.scene.guards import build_guards

    tri = np.array([(0, 0, 3), (6, 0, 3), (3, -3 * C, 3 + 3 * S)])
    geo = roof_geometry(roof_from_arrays(tri, [(0, 1, 2)]))
    sc = Scenario.from_dict({"guards": [{"kind": "rail", "slope_distance": 1.5}]})
    guards = build_guards(sc.guards, geo)
    assert guards.plate_width.tolist() == pytest.approx([3.0])
    start = guards.plate_origin[0]
    assert start[0] == pytest.approx(1.5)  # from x = 1.5 to 4.5


def test_walls_are_not_roof_to_the_thaw():
    """A contact with a wall (a face that holds no snow) is not a roof
    contact: no roof heat, no glide along it (simulate.thermal, slow)."""
    from snowslide.scene.mesh import load_roof_mesh
    from snowslide.scene.mesh.roof import roof_geometry as geometry_of

    path = Path(__file__).parents[2] / "scenarios" / "meshes" / "porch.obj"
    geo = geometry_of(load_roof_mesh(path))
    wall = int(np.flatnonzero(~geo.face_is_roof)[0])
    roof = int(np.flatnonzero(geo.face_is_roof)[0])
    got = geo.touches_roof(np.array([-1, wall, roof]))
    assert got.tolist() == [False, False, True]


def test_resuming_on_a_changed_mesh_is_refused(tmp_path):
    """A mesh run resumes only on the roof it started on (its geometry.npz)."""
    from snowslide.errors import RunError
    from snowslide.simulate import run
    from snowslide.simulate.runner import _same_roof

    sc = _mesh_scenario(tmp_path, **{"simulation.duration": 0.02})
    out = tmp_path / "run"
    run(sc, out=out)
    _same_roof(out, build_scene(sc).model)  # the same file: fine
    obj = tmp_path / "roof.obj"
    obj.write_text(obj.read_text().replace("v 6.0 0.0 3.0", "v 6.5 0.0 3.0", 1))
    with pytest.raises(RunError, match="no longer gives the roof"):
        _same_roof(out, build_scene(sc).model)
