"""Mesh roofs (DESIGN §11): reading, facets, the roof test, eaves, the grid."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import Delaunay

from snowslide.scene.mesh import (
    MeshError,
    load_roof_mesh,
    roof_from_arrays,
    triangle_grid,
)
from snowslide.scene.mesh import edges as E
from snowslide.scene.mesh.geometry import point_triangle_d2
from snowslide.scene.mesh.grid import cell_of

EXAMPLES = Path(__file__).parents[2] / "scenarios" / "meshes"


def shed(pitch=30.0, width=6.0, length=4.0, eave=3.0):
    """Corners of a shed face: eave along x at y = 0, descending toward +y."""
    c, s = math.cos(math.radians(pitch)), math.sin(math.radians(pitch))
    w = width / 2
    return np.array(
        [(-w, 0, eave), (w, 0, eave), (w, -length * c, eave + length * s),
         (-w, -length * c, eave + length * s)]
    )  # fmt: skip


def gable(pitch=35.0, width=6.0, length=4.0, eave=3.0):
    c, s = math.cos(math.radians(pitch)), math.sin(math.radians(pitch))
    w, ry, rz = width / 2, -length * c, eave + length * s
    v = [(-w, 0, eave), (w, 0, eave), (w, ry, rz), (-w, ry, rz),
         (-w, 2 * ry, eave), (w, 2 * ry, eave)]  # fmt: skip
    return np.array(v), [(0, 1, 2), (0, 2, 3), (3, 2, 5), (3, 5, 4)]


def write_obj(path: Path, vertices, faces, groups) -> Path:
    """OBJ with ``g``/``usemtl`` lines: groups is a list of (name, material, faces)."""
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in vertices]
    for name, mtl, idx in groups:
        lines += [f"g {name}", f"usemtl {mtl}"]
        lines += ["f " + " ".join(str(i + 1) for i in faces[k]) for k in idx]
    path.write_text("\n".join(lines) + "\n")
    return path


def assert_segments(got: np.ndarray, want: list) -> None:
    """The same undirected segments, up to order, to 1e-9 m (round-off)."""

    def key(s):
        return tuple(sorted([tuple(np.round(p, 9)) for p in s]))

    assert sorted(map(key, got)) == sorted(map(key, np.asarray(want)))


# -- reading ---------------------------------------------------------------


def test_obj_groups_materials_and_quads(tmp_path):
    v = shed()
    walls = [(-3, 0, 0), (3, 0, 0)]
    path = write_obj(
        tmp_path / "house.obj",
        list(v) + walls,
        [(0, 1, 2, 3), (4, 5, 1, 0)],
        [("roof", "pvc", [0]), ("wall", "brick", [1])],
    )
    roof = load_roof_mesh(path)
    assert roof.groups == ("roof", "wall")
    assert roof.group_material == ("pvc", "brick")
    assert roof.n_triangles == 4  # two quads, fanned
    assert np.bincount(roof.tri_group).tolist() == [2, 2]
    assert roof.facet_is_roof[roof.tri_facet[roof.tri_group == 0]].all()
    assert not roof.facet_is_roof[roof.tri_facet[roof.tri_group == 1]].any()


def test_obj_group_with_two_materials_splits(tmp_path):
    v = shed()
    lines = [f"v {x} {y} {z}" for x, y, z in v]
    lines += ["g roof", "usemtl metal", "f 1 2 3", "usemtl pvc", "f 1 3 4"]
    (tmp_path / "two.obj").write_text("\n".join(lines))
    roof = load_roof_mesh(tmp_path / "two.obj")
    assert roof.groups == ("roof:metal", "roof:pvc")
    assert roof.group_material == ("metal", "pvc")


@pytest.mark.parametrize("ext", ["stl", "ply"])
def test_stl_and_ply_through_trimesh(tmp_path, ext):
    v, f = gable()
    path = tmp_path / f"gable.{ext}"
    trimesh.Trimesh(v, f, process=False).export(path)
    roof = load_roof_mesh(path)
    assert roof.groups == ("gable",)  # one group per file, named after it
    assert roof.n_facets == 2 and roof.facet_is_roof.all()
    assert np.allclose(roof.facet_pitch_deg, 35.0)


def test_ascii_stl_solids_are_groups(tmp_path):
    v, f = gable()
    text = []
    for name, tris in (("south", f[:2]), ("north", f[2:])):
        text.append(f"solid {name}")
        for t in tris:
            text += ["facet normal 0 0 0", "outer loop"]
            text += [f"vertex {x} {y} {z}" for x, y, z in v[list(t)]]
            text += ["endloop", "endfacet"]
        text.append(f"endsolid {name}")
    (tmp_path / "solids.stl").write_text("\n".join(text) + "\n")
    roof = load_roof_mesh(tmp_path / "solids.stl")
    assert sorted(roof.groups) == ["north", "south"]
    assert len(roof.vertices) == 6  # the per-facet STL corners are welded


def test_scale_and_y_up(tmp_path):
    """A shed written y-up in centimetres reads back as the z-up metre shed."""
    v = shed(pitch=30.0)
    y_up = np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1) * 100.0  # inverse turn
    path = write_obj(tmp_path / "yup.obj", y_up, [(0, 1, 2, 3)], [("r", "m", [0])])
    roof = load_roof_mesh(path, scale=0.01, up="y")
    assert np.allclose(roof.vertices, v, atol=1e-12)
    assert roof.facet_pitch_deg[0] == pytest.approx(30.0)
    th = math.radians(30)
    assert np.allclose(roof.facet_downslope[0], [0, math.cos(th), -math.sin(th)])
    assert_segments(roof.facet_eave_edges[0], [v[[0, 1]]])  # eave at z = 3 m, y = 0
    # read as z-up, the same file is a wall: nothing could stand on it
    with pytest.raises(MeshError, match="nothing can stand on it"):
        load_roof_mesh(path, scale=0.01, up="z")


# -- facets and the roof test ----------------------------------------------


def test_gable_has_two_facets():
    v, f = gable()
    roof = roof_from_arrays(v, f)
    assert roof.n_facets == 2
    assert np.allclose(roof.facet_area, 24.0)
    assert np.allclose(roof.facet_normal[:, 2], math.cos(math.radians(35.0)))


@pytest.mark.parametrize("n_tri", [2, 200, 2000])
def test_plane_split_into_random_triangles_is_one_facet(n_tri):
    rng = np.random.default_rng(n_tri)
    corners = np.array([(0, 0), (5, 0), (5, 3), (0, 3)], dtype=float)
    # Delaunay of the 4 corners and n interior points: 2 n + 2 triangles
    inner = rng.uniform((0.01, 0.01), (4.99, 2.99), size=((n_tri - 2) // 2, 2))
    pts = np.concatenate([corners, inner])
    tri = Delaunay(pts).simplices.copy()
    assert len(tri) == n_tri
    flip = rng.random(len(tri)) < 0.5
    tri[flip] = tri[flip][:, ::-1]  # mixed winding: still one flat surface
    th = math.radians(25.0)
    v = np.stack(
        [pts[:, 0], -pts[:, 1] * math.cos(th), 2 + pts[:, 1] * math.sin(th)], 1
    )
    roof = roof_from_arrays(v, tri)
    assert roof.n_facets == 1
    assert roof.facet_is_roof[0] and roof.facet_normal[0, 2] > 0.0
    assert roof.facet_area[0] == pytest.approx(15.0, rel=1e-12)
    assert np.allclose(roof.tri_normal, roof.facet_normal[0], atol=1e-9)
    assert_segments(roof.facet_eave_edges[0], [v[[0, 1]]])  # split eave, merged


def test_sheet_wound_downward_is_turned_up():
    v = shed()
    roof = roof_from_arrays(v, [(0, 2, 1), (0, 3, 2)])  # normals point down
    assert roof.facet_is_roof[0] and roof.facet_normal[0, 2] > 0.0


def test_closed_house_soffit_floor_and_steep_faces_hold_no_snow():
    """A closed box with a slab roof: only the slab's top is roof."""
    m = trimesh.creation.box(extents=(6, 6, 3))
    m.apply_translation((0, 0, 1.5))
    slab = trimesh.creation.box(extents=(7, 7, 0.2))
    slab.apply_transform(trimesh.transformations.rotation_matrix(0.3, (1, 0, 0)))
    slab.apply_translation((0, 0, 4.0))
    th = math.radians(70.0)  # a 70 deg sheet standing on the slab
    steep = trimesh.Trimesh(
        [(1, 0, 5), (2, 0, 5), (2, -math.cos(th), 5 + math.sin(th)),
         (1, -math.cos(th), 5 + math.sin(th))], [(0, 1, 2), (0, 2, 3)],
    )  # fmt: skip
    both = trimesh.util.concatenate([m, slab, steep])
    roof = roof_from_arrays(both.vertices, both.faces)
    top = roof.roof_facets
    assert len(top) == 1  # slab top; not the floor, the soffit, the 70 deg cap
    assert roof.facet_pitch_deg[top[0]] == pytest.approx(math.degrees(0.3))


# -- eaves -----------------------------------------------------------------


def test_shed_eave_ridge_and_rakes():
    v = shed()
    roof = roof_from_arrays(v, [(0, 1, 2), (0, 2, 3)])
    assert_segments(roof.facet_eave_edges[0], [v[[0, 1]]])
    assert_segments(roof.facet_ridge_edges[0], [v[[2, 3]]])
    assert (roof.edge_kind == E.OPEN).all()  # nothing beyond any edge


def test_gable_eaves_and_shared_ridge():
    v, f = gable()
    roof = roof_from_arrays(v, f)
    eaves = {
        tuple(np.round(s.mean(axis=0), 9)) for e in roof.facet_eave_edges for s in e
    }
    assert eaves == {tuple(np.round(v[[0, 1]].mean(0), 9)),
                     tuple(np.round(v[[4, 5]].mean(0), 9))}  # fmt: skip
    for fct in range(2):
        assert_segments(roof.facet_ridge_edges[fct], [v[[2, 3]]])
    ridge = roof.edge_side == E.UPPER
    assert (roof.edge_kind[ridge] == E.JOINED).all()


def test_kink_and_wall_below_a_lower_edge_are_no_eaves():
    """A steep face onto a shallow one (bell-cast), a shed running into a wall."""
    v = [
        (-2, 0, 3),
        (2, 0, 3),
        (2, -2, 3.6),
        (-2, -2, 3.6),  # shallow, 16.7 deg
        (2, -4, 5.6),
        (-2, -4, 5.6),
    ]  # fmt: skip  steep, 45 deg
    roof = roof_from_arrays(v, [(0, 1, 2), (0, 2, 3), (3, 2, 4), (3, 4, 5)])
    steep = roof.tri_facet[2]
    assert len(roof.facet_eave_edges[steep]) == 0  # its lower edge is joined
    lower = (roof.edge_facet == steep) & (roof.edge_side == E.LOWER)
    assert (roof.edge_kind[lower] == E.JOINED).all()
    assert_segments(roof.facet_eave_edges[roof.tri_facet[0]], [np.array(v)[[0, 1]]])
    # the same shallow face descending into a wall that rises above it
    wall = [(-2, 0, 0), (2, 0, 0), (2, 0, 5), (-2, 0, 5)]
    v2 = np.array(v[:4] + wall)
    roof2 = roof_from_arrays(v2, [(0, 1, 2), (0, 2, 3), (4, 5, 6), (4, 6, 7)],
                             ("roof", "wall"), np.array([0, 0, 1, 1]))  # fmt: skip
    f0 = roof2.tri_facet[0]
    assert len(roof2.facet_eave_edges[f0]) == 0
    lower = (roof2.edge_facet == f0) & (roof2.edge_side == E.LOWER)
    assert (roof2.edge_kind[lower] == E.WALLED).all()


def test_dormer_valleys_are_not_eaves():
    roof = load_roof_mesh(EXAMPLES / "gable_dormer.obj")
    main = [f for f in roof.roof_facets if roof.groups[roof.facet_group[f]] == "roof"]
    dormer = [
        f for f in roof.roof_facets if roof.groups[roof.facet_group[f]] == "dormer"
    ]
    assert len(main) == 2 and len(dormer) == 2
    for f in main:  # eaves: only the 9.6 m line at |y| = 4.4, z = 2.66
        eave = roof.facet_eave_edges[f]
        assert np.allclose(np.abs(eave[:, :, 1]), 4.4)
        assert np.linalg.norm(eave[:, 1] - eave[:, 0], axis=1).sum() == pytest.approx(
            9.6
        )
    south = max(main, key=lambda f: roof.facet_point[f, 1])
    valleys = (roof.edge_facet == south) & (roof.edge_kind == E.JOINED)
    valleys &= roof.edge_side == E.LOWER
    assert valleys.sum() == 2  # the two valleys face down-slope, yet no eaves
    for f in dormer:  # its eave runs along y at the cheek top, x = 0.5 or 2.5
        eave = roof.facet_eave_edges[f]
        assert np.ptp(eave[:, :, 0]) == pytest.approx(0.0, abs=1e-9)
        assert np.isin(np.round(eave[0, 0, 0], 9), [0.5, 2.5])
        lower = (roof.edge_facet == f) & (roof.edge_side == E.LOWER)
        assert (roof.edge_kind[lower] == E.JOINED).sum() == 1  # its valley


# -- the triangle grid ------------------------------------------------------


@pytest.mark.parametrize(("cell", "reach"), [(0.3, 0.15), (0.25, 0.6), (0.4, 0.0)])
def test_grid_lists_every_triangle_within_reach(cell, reach):
    rng = np.random.default_rng(11)
    v = rng.uniform(0, 3, size=(60, 3))
    tri = rng.integers(0, 60, size=(40, 3))
    tri = tri[
        (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    ]

    class Mesh:
        vertices, triangles = v, tri

    grid = triangle_grid(Mesh, cell, reach)
    # random points, and points on the triangles moved by up to reach
    on = rng.dirichlet((1, 1, 1), size=2000)
    t_of = rng.integers(0, len(tri), size=2000)
    near_pts = np.einsum("pk,pkd->pd", on, v[tri[t_of]])
    step = rng.normal(size=(2000, 3))
    step *= (reach * rng.random(2000) / np.linalg.norm(step, axis=1))[:, None]
    p = np.concatenate([rng.uniform(-1.0, 4.0, size=(2000, 3)), near_pts + step])
    c = cell_of(grid, cell, p)
    listed = 0
    for t in range(len(tri)):
        a, b, cc = (np.broadcast_to(v[tri[t, k]], p.shape) for k in range(3))
        d2, _ = point_triangle_d2(p, a, b, cc)
        near = np.flatnonzero(d2 <= reach * reach)
        assert (c[near] >= 0).all()  # a point near a triangle lies in the grid
        for i in near:
            members = grid.cell_tri[grid.cell_ptr[c[i]] : grid.cell_ptr[c[i] + 1]]
            assert t in members
            listed += 1
    assert listed > 100  # the test exercised the guarantee
    assert grid.cell_ptr[-1] < 0.5 * len(tri) * (len(grid.cell_ptr) - 1)  # pruned


# -- errors -----------------------------------------------------------------


def _error(path, **kw) -> str:
    with pytest.raises(MeshError) as info:
        load_roof_mesh(path, **kw)
    msg = str(info.value)
    assert "\n" not in msg and str(path) in msg
    return msg


def test_errors_are_one_line_naming_the_file(tmp_path):
    assert "no such file" in _error(tmp_path / "missing.obj")
    (tmp_path / "house.fbx").write_text("x")
    assert "unknown mesh format '.fbx'" in _error(tmp_path / "house.fbx")
    (tmp_path / "dir.obj").mkdir()
    assert "not a file" in _error(tmp_path / "dir.obj")
    (tmp_path / "empty.obj").write_text("v 0 0 0\nv 1 0 0\n")
    assert "no triangles" in _error(tmp_path / "empty.obj")
    (tmp_path / "nan.obj").write_text("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert "not finite" in _error(tmp_path / "nan.obj")
    (tmp_path / "flat.obj").write_text("v 0 0 1\nv 1 0 1\nv 2 0 1\nf 1 2 3\n")
    assert "degenerate" in _error(tmp_path / "flat.obj")
    (tmp_path / "idx.obj").write_text("v 0 0 1\nv 1 0 1\nf 1 2 7\n")
    assert "line 3" in _error(tmp_path / "idx.obj")
    (tmp_path / "bad.obj").write_text("v 0 zero 1\n")
    assert "cannot read vertex" in _error(tmp_path / "bad.obj")
    (tmp_path / "junk.stl").write_bytes(b"x" * 80 + (1000).to_bytes(4, "little"))
    assert "cannot read as STL" in _error(tmp_path / "junk.stl")
    (tmp_path / "junk.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n"
    )
    assert "cannot read as PLY" in _error(tmp_path / "junk.ply")
    (tmp_path / "wall.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 3\n")
    assert "nothing can stand on it" in _error(tmp_path / "wall.obj")
    (tmp_path / "roof.obj").write_text("v 0 0 3\nv 1 0 3\nv 1 -1 3.2\nf 1 2 3\n")
    for scale in (0.0, -1.0, float("nan"), "1"):
        assert "roof.mesh_scale" in _error(tmp_path / "roof.obj", scale=scale)
    assert "roof.mesh_up = 'x'" in _error(tmp_path / "roof.obj", up="x")
    load_roof_mesh(tmp_path / "roof.obj")  # and the good one loads
