"""The roof in the exports, read back with each format's own library.

Run folders are made by hand (mesh_helpers): the three example houses and the
built-in shed and gable, a few particles one radius above the roof. The roof
files must hold every triangle of ``geometry.npz`` at its coordinates, with
its surface and roof flag, and the snow must sit on them (same world frame).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

import meshio
import numpy as np
import pytest
import trimesh

from mesh_helpers import EXAMPLES, example_geometry, frame, snow_on_roof, write_mesh_run
from snowslide.io.export import export
from snowslide.roof.faces import planar_roof

R = 0.03  # [m]
# float32 (PLY, USD) keeps 24 bits: 6e-8 relative, < 1e-6 m on a 10 m house
F32 = 2e-6  # [m]
WELD = 1e-9  # [m] corners within this are one vertex (io.roof_mesh.WELD)


@dataclass
class Mesh:
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray


def one_triangle(fr: dict) -> Mesh:
    """A stand-in snow surface (the exports' roof does not depend on it)."""
    v = fr["x"][:3].copy()
    return Mesh(v, np.array([[0, 1, 2]]), np.tile([0.0, 0.0, 1.0], (3, 1)))


def builtin(shape: str):
    if shape == "house":  # a gable on its house's walls, 0.5 m in from the eaves
        return planar_roof("gable", 40.0, 2.0, 3.0, 3.0, overhang=0.5)
    return planar_roof(shape, 40.0, 2.0, 3.0, 3.0)


ROOFS = [*EXAMPLES, "shed", "gable", "house"]


def geometry_of(name: str):
    if name in ("shed", "gable", "house"):
        return builtin(name)
    return example_geometry(name)


def triangles_of(geo) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(T, 3, 3) corners [m], (T,) surface, (T,) holds snow of the geometry's
    triangles; a built-in roof: two a face, in io.roof_mesh's order, wound
    outward."""
    if geo.is_mesh:
        tri, face = geo.tri.copy(), geo.tri_face
    else:
        tri = np.concatenate(
            [geo.corners(f)[[[0, 1, 2], [0, 2, 3]]] for f in range(geo.n_faces)]
        )
        face = np.repeat(np.arange(geo.n_faces), 2)
    # each wound to face along its face's normal (out of the snow side, out of
    # the house): swap the last two corners of those that face the other way
    wound = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    back = (wound * geo.normal[face]).sum(axis=1) < 0
    tri[back] = tri[back][:, [0, 2, 1]]
    return tri, geo.face_group[face], geo.face_is_roof[face]


@pytest.fixture(scope="module", params=ROOFS)
def exported(request, tmp_path_factory):
    geo = geometry_of(request.param)
    x = snow_on_roof(geo, spacing=0.5, radius=R)
    run = write_mesh_run(
        tmp_path_factory.mktemp(request.param) / "run", geo, [frame(0.0, x, geo, R)]
    )
    export(run, ["vtk", "usd", "ply", "obj"], mesher=one_triangle)
    return run, geo, x


def test_vtu_holds_every_triangle_with_its_surface(exported):
    run, geo, _ = exported
    tri, group, is_roof = triangles_of(geo)
    got = meshio.read(run / "roof" / "roof.vtu")
    cells = got.cells_dict["triangle"]
    assert len(cells) == len(tri)
    np.testing.assert_allclose(got.points[cells], tri, rtol=0, atol=WELD)
    data = {k: v[0] for k, v in got.cell_data.items()}
    np.testing.assert_array_equal(data["group"], group)
    np.testing.assert_array_equal(data["is_roof"].astype(bool), is_roof)
    materials = sorted(set(geo.group_material.tolist()))
    np.testing.assert_array_equal(
        np.array(materials)[data["material"]], geo.group_material[group]
    )


def test_snow_sits_on_the_exported_roof(exported):
    """The particles of the VTK export lie one radius above a roof triangle
    of the roof export: the two line up in ParaView."""
    run, geo, x = exported
    roof = meshio.read(run / "roof" / "roof.vtu")
    snow = meshio.read(run / "vtk" / "particles_00000.vtu").points
    np.testing.assert_array_equal(snow, x)
    tri = roof.points[roof.cells_dict["triangle"]]
    # snow_on_roof puts centres R above a face: each is R above the plane of
    # an exported triangle and inside it seen along its normal; 1e-5 m: the
    # example OBJs keep 6 decimals, so a facet's triangles are coplanar only
    # to ~1e-6 m, and the snow was placed along the facet's mean normal
    assert above_a_triangle(snow, tri, R, tol=1e-5).all()


def above_a_triangle(p, tri, height, tol):
    """(M,) whether each point lies ``height`` (within ``tol``) above the plane
    of a triangle of ``tri`` (T, 3, 3), over its inside."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    rel = p[:, None, :] - a[None]  # (M, T, 3)
    h = np.einsum("mtk,tk->mt", rel, n)
    foot = p[:, None, :] - h[..., None] * n[None]
    ok = np.abs(np.abs(h) - height) < tol
    for u, w in ((a, b), (b, c), (c, a)):  # same side of each edge as the normal
        side = np.einsum("mtk,tk->mt", np.cross(w - u, foot - u[None]), n)
        ok &= side >= -tol
    return ok.any(axis=1)


def test_ply_has_the_triangles_and_face_properties(exported):
    run, geo, _ = exported
    tri, group, is_roof = triangles_of(geo)
    got = trimesh.load(run / "roof" / "roof.ply", process=False)
    assert len(got.faces) == len(tri)
    np.testing.assert_allclose(got.vertices[got.faces], tri, atol=F32)
    face = got.metadata["_ply_raw"]["face"]["data"]
    np.testing.assert_array_equal(face["group"], group)
    np.testing.assert_array_equal(face["is_roof"].astype(bool), is_roof)
    info = json.loads((run / "ply" / "sequence.json").read_text())
    assert (run / "ply" / info["roof"]).resolve() == (run / "roof" / "roof.ply")


def test_obj_has_one_group_and_material_per_surface(exported):
    run, geo, _ = exported
    tri, group, _ = triangles_of(geo)
    text = (run / "roof" / "roof.obj").read_text()
    v = np.array(re.findall(r"^v (\S+) (\S+) (\S+)$", text, re.M), dtype=float)
    blocks = re.findall(r"^g (\S+)\nusemtl (\S+)\n((?:f .*\n)+)", text, re.M)
    used = [g for g in range(len(geo.groups)) if (group == g).any()]
    assert [(b[0], b[1]) for b in blocks] == [
        (geo.groups[g], geo.group_material[g]) for g in used
    ]
    for (_, _, faces), g in zip(blocks, used, strict=True):
        f = np.array(re.findall(r"f (\d+) (\d+) (\d+)", faces), dtype=int) - 1
        # 9 significant digits: 1e-8 m on a 10 m house
        np.testing.assert_allclose(v[f], tri[group == g], atol=1e-7)
    # trimesh reads it as a mesh of every triangle
    scene = trimesh.load(run / "roof" / "roof.obj", process=False, force="mesh")
    assert len(scene.faces) == len(tri)
    mtl = (run / "roof" / "roof.mtl").read_text()
    for g in used:
        assert f"newmtl {geo.group_material[g]}\n" in mtl


def usd_house(stage):
    """(T, 3, 3) corners, (T,) group, (T,) is_roof of /Run/House/Roof then
    /Run/House/Walls, and each mesh with its triangles' rows."""
    from pxr import UsdGeom

    tris, groups, roofs, parts = [], [], [], []
    for name in ("Roof", "Walls"):
        prim = stage.GetPrimAtPath(f"/Run/House/{name}")
        if not prim.IsValid():
            continue
        mesh = UsdGeom.Mesh(prim)
        counts = np.array(mesh.GetFaceVertexCountsAttr().Get())
        assert (counts == 3).all()
        idx = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
        tris.append(np.array(mesh.GetPointsAttr().Get())[idx])
        api = UsdGeom.PrimvarsAPI(mesh)
        assert api.GetPrimvar("group").GetInterpolation() == UsdGeom.Tokens.uniform
        groups.append(np.array(api.GetPrimvar("group").Get()))
        roofs.append(np.array(api.GetPrimvar("is_roof").Get()).astype(bool))
        assert roofs[-1].all() == (name == "Roof") and roofs[-1].any() == (
            name == "Roof"
        )
        parts.append((mesh, groups[-1]))
    return np.concatenate(tris), np.concatenate(groups), np.concatenate(roofs), parts


def test_usd_house_prims_with_surfaces_as_subsets(exported):
    from pxr import Usd, UsdGeom, UsdShade

    run, geo, _ = exported
    tri, group, is_roof = triangles_of(geo)
    stage = Usd.Stage.Open(str(run / "snow.usdc"))
    got, got_group, got_roof, parts = usd_house(stage)
    order = np.concatenate([np.flatnonzero(is_roof), np.flatnonzero(~is_roof)])
    assert len(got) == len(tri)
    np.testing.assert_allclose(got, tri[order], atol=F32)
    np.testing.assert_array_equal(got_group, group[order])
    np.testing.assert_array_equal(got_roof, is_roof[order])
    for mesh, mine in parts:
        seen = np.zeros(len(mine), dtype=int)
        for s in UsdGeom.Subset.GetGeomSubsets(mesh, "face", "materialBind"):
            faces = np.array(s.GetIndicesAttr().Get())
            seen[faces] += 1
            name = s.GetPrim().GetAttribute("snowslide:surface").Get()
            g = list(geo.groups).index(name)
            assert (mine[faces] == g).all()
            material = s.GetPrim().GetAttribute("snowslide:material").Get()
            assert material == geo.group_material[g]
            api = UsdShade.MaterialBindingAPI(s.GetPrim())
            bound, _ = api.ComputeBoundMaterial()
            assert bound.GetPrim().IsValid()
        assert (seen == 1).all()  # the subsets partition the triangles


def test_usd_roof_faces_up_and_walls_face_out(exported):
    """Each triangle's winding normal (right-handed) is its face's normal: up
    out of the snow side on the roof, out of the house on a wall."""
    from pxr import Usd

    run, geo, _ = exported
    stage = Usd.Stage.Open(str(run / "snow.usdc"))
    got, _, got_roof, _ = usd_house(stage)
    n = np.cross(got[:, 1] - got[:, 0], got[:, 2] - got[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    _, _, is_roof = triangles_of(geo)
    face = geo.tri_face if geo.is_mesh else np.repeat(np.arange(geo.n_faces), 2)
    order = np.concatenate([np.flatnonzero(is_roof), np.flatnonzero(~is_roof)])
    want = geo.normal[face][order]
    # float32 corners over a >= 0.1 m triangle: normals to well under 1e-4
    assert ((n * want).sum(axis=1) > 0.99).all()
    if not geo.is_mesh:  # a built-in roof: every roof triangle faces up
        assert (n[got_roof, 2] > 0.5).all()
