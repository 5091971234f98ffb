"""Marching-cubes snow surfaces: analytic sphere, closedness, outward normals."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from snowslide import surface
from snowslide.io.meshes import write_ply
from snowslide.surface import ISO, KERNEL_SUPPORT, Mesh, extract

R = 0.03  # [m] particle radius (the paper's Table II)


def field(points: np.ndarray, x: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """The implicit field summed by brute force, straight from its definition."""
    d2 = ((points[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    s2 = d2 / (KERNEL_SUPPORT * radius[None, :]) ** 2
    return (np.clip(1.0 - s2, 0.0, None) ** 3).sum(axis=1)


def pack(nx: int = 4, ny: int = 3, nz: int = 2, spacing: float = 2 * R) -> dict:
    """A cubic block of touching particles, one fragment."""
    ijk = np.stack(np.meshgrid(range(nx), range(ny), range(nz), indexing="ij"), -1)
    x = ijk.reshape(-1, 3) * spacing + np.array([0.31, -0.17, 3.05])
    n = len(x)
    return {"x": x, "radius": np.full(n, R), "fragment": np.zeros(n, np.int32)}


def closed(mesh: Mesh) -> trimesh.Trimesh:
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    assert tm.is_watertight and tm.is_winding_consistent
    return tm


@pytest.mark.parametrize("voxel", [R / 8, R / 12])
@pytest.mark.parametrize("centre", [(0.0, 0.0, 0.0), (0.123, -4.567, 2.0031)])
def test_lone_particle_mesh_has_area_and_volume_of_its_sphere(voxel, centre):
    # ISO = K(1/KERNEL_SUPPORT), so a lone particle's iso-surface is exactly the
    # sphere of its radius r: area 4 pi r^2, volume 4/3 pi r^3.
    frame = {"x": np.array([centre]), "radius": np.array([R])}
    mesh = extract(frame, voxel_size=voxel)
    closed(mesh)
    assert mesh.area() == pytest.approx(4 * math.pi * R**2, rel=0.02)  # chord error
    assert mesh.volume() == pytest.approx(4 / 3 * math.pi * R**3, rel=0.02)
    dist = np.linalg.norm(mesh.vertices - centre, axis=1)
    assert np.allclose(dist, R, rtol=0.01)  # vertices interpolate the sphere


def test_iso_level_puts_a_lone_particles_surface_at_its_radius():
    x, radius = np.zeros((1, 3)), np.array([R])
    assert field(np.array([[R, 0.0, 0.0]]), x, radius)[0] == pytest.approx(ISO)


def test_default_voxel_is_half_the_radius_and_still_closed():
    assert surface.default_voxel_size(np.array([R, R, 2 * R])) == pytest.approx(R / 2)
    mesh = extract({"x": np.zeros((1, 3)), "radius": np.array([R])})
    closed(mesh)
    assert mesh.volume() == pytest.approx(4 / 3 * math.pi * R**3, rel=0.2)  # coarse


def test_pack_mesh_is_closed_with_outward_normals():
    frame = pack()
    mesh = extract(frame)
    tm = closed(mesh)
    assert len(tm.split(only_watertight=False)) == 1  # touching particles blend
    assert mesh.volume() > 0.0  # faces wound counter-clockwise from outside
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    # outward: the field falls along +normal and rises along -normal
    eps = 0.2 * R
    outside = field(mesh.vertices + eps * mesh.normals, frame["x"], frame["radius"])
    inside = field(mesh.vertices - eps * mesh.normals, frame["x"], frame["radius"])
    assert np.all(outside < ISO) and np.all(inside > ISO)


def test_tiles_weld_into_the_same_closed_mesh():
    frame = pack(5, 4, 3)
    whole = extract(frame)
    tiled = extract(frame, max_tile_samples=10**3)  # many tiles per axis
    closed(tiled)
    assert len(tiled.vertices) == len(whole.vertices)
    # rel: the tiles sum the kernels in another order (rounding, not geometry)
    assert tiled.area() == pytest.approx(whole.area(), rel=1e-6)
    assert tiled.volume() == pytest.approx(whole.volume(), rel=1e-6)


def test_fragments_mesh_apart_and_debris_blends():
    frame = pack(4, 3, 1)
    frame["fragment"] = np.repeat(np.arange(2, dtype=np.int32), 6)  # two blocks
    blocks = trimesh.Trimesh(*_vf(extract(frame, min_block=2)), process=False)
    assert len(blocks.split(only_watertight=True)) == 2  # the crack stays visible
    blended = extract(frame, min_block=10)
    heap = trimesh.Trimesh(*_vf(blended), process=False)
    assert len(heap.split(only_watertight=True)) == 1  # small fragments: one heap
    merged = extract(frame, by_fragment=False)
    assert merged.volume() == pytest.approx(blended.volume(), rel=1e-12)


def _vf(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    return mesh.vertices, mesh.faces


def test_far_particles_are_separate_spheres():
    x = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 5.0, 0.0]])
    frame = {"x": x, "radius": np.full(3, R), "fragment": np.arange(3)}
    one = extract({"x": x[:1], "radius": np.array([R])}, voxel_size=R / 6)
    three = extract(frame, voxel_size=R / 6)
    closed(three)
    assert three.volume() == pytest.approx(3 * one.volume(), rel=1e-6)


def test_taubin_smoothing_keeps_the_mesh_closed_and_its_volume():
    frame = pack()
    raw, smooth = extract(frame), extract(frame, smooth=5)
    closed(smooth)
    assert smooth.volume() == pytest.approx(raw.volume(), rel=0.02)  # no shrinkage
    assert smooth.area() < raw.area()  # terraces ironed out


def test_empty_frame_gives_empty_mesh(tmp_path):
    mesh = extract({"x": np.zeros((0, 3)), "radius": np.zeros(0)})
    assert mesh.vertices.shape == (0, 3) and mesh.faces.shape == (0, 3)
    assert mesh.area() == 0.0 and mesh.volume() == 0.0
    write_ply(mesh, tmp_path / "empty.ply")
    assert (tmp_path / "empty.ply").read_bytes().startswith(b"ply\n")


def test_bad_voxel_size_is_refused():
    with pytest.raises(ValueError, match="voxel_size"):
        extract({"x": np.zeros((1, 3)), "radius": np.array([R])}, voxel_size=-1.0)


def test_ply_round_trip(tmp_path):
    mesh = extract(pack(2, 2, 1))
    path = write_ply(mesh, tmp_path / "snow.ply")
    assert not list(tmp_path.glob(".*"))  # no temporary file left behind
    back = trimesh.load(path, process=False)
    assert back.faces.shape == mesh.faces.shape
    np.testing.assert_array_equal(back.faces, mesh.faces)
    np.testing.assert_allclose(back.vertices, mesh.vertices, atol=1e-6)  # float32


def test_mesh_run_writes_one_ply_per_strided_frame(tmp_path):
    from snowslide.io.frames import write_frame
    from snowslide.render.meshes import mesh_run

    frame = pack(2, 2, 1)
    for k in range(5):
        write_frame(tmp_path, k, {"t": np.float64(0.1 * k), **frame})
    paths = mesh_run(tmp_path, stride=2, workers=1)
    names = [p.name for p in paths]
    assert names == ["frame_00000.ply", "frame_00002.ply", "frame_00004.ply"]
    assert all(p.parent == tmp_path / "meshes" and p.stat().st_size for p in paths)


@pytest.mark.parametrize("lattice", ["hcp", "cubic"])
@pytest.mark.parametrize("nz", [2, 3, 5])
def test_flat_pack_is_flat_and_holds_its_snow_volume(lattice, nz):
    """Issue 34: a flat pack as the scene lays it (jitter included) meshes as
    the render does (4 Taubin passes): volume within 5 % of its snow's (sum
    of mass / density, the packing cell of each particle); on the default
    hcp lattice, normals within 5 degrees of the face's away from its edges
    (no rows of bumps; the cubic lattice's square rows tilt them up to 7)."""
    from snowslide.config import Scenario
    from snowslide.scene.snowpack import lattice_local, particle_volume

    pack = Scenario().with_overrides(
        {"snowpack.nx": 20, "snowpack.ny": 20, "snowpack.nz": nz,
         "snowpack.lattice": lattice, "snowpack.radius": 0.075}
    ).resolved().snowpack  # fmt: skip
    x = lattice_local(pack, np.random.default_rng(0))
    n, r = len(x), pack.radius
    density = np.random.default_rng(1).uniform(250.0, 450.0, n)
    frame = {"x": x, "radius": np.full(n, r), "fragment": np.zeros(n, np.int32),
             "density": density, "mass": density * particle_volume(pack)}  # fmt: skip
    mesh = extract(frame, smooth=4)
    closed(mesh)
    snow = float((frame["mass"] / frame["density"]).sum())
    assert mesh.volume() == pytest.approx(snow, rel=0.05)
    lo, hi = x.min(axis=0) + 4 * r, x.max(axis=0) - 4 * r
    v = mesh.vertices
    top = np.all((v[:, :2] > lo[:2]) & (v[:, :2] < hi[:2]), axis=1) & (
        v[:, 2] > x[:, 2].max()
    )
    assert top.sum() > 100
    tilt = np.degrees(np.arccos(np.clip(mesh.normals[top, 2], -1.0, 1.0)))
    assert tilt.max() < (5.0 if lattice == "hcp" else 8.0)


def test_without_mass_and_density_a_block_keeps_the_kernels_surface():
    """Frames without ``mass``/``density`` (no snow volume to hold) mesh the
    kernels' iso-surface as before; with them a block holds its snow's volume
    (a cubic cell, 8 r^3: more than the kernels' surface holds)."""
    frame = pack(6, 5, 3)
    plain = extract(frame)
    n = len(frame["x"])
    cell = (2 * R) ** 3
    heavy = extract(frame | {"mass": np.full(n, 300.0 * cell),
                             "density": np.full(n, 300.0)})  # fmt: skip
    closed(heavy)
    assert heavy.volume() == pytest.approx(n * cell, rel=0.01)
    assert heavy.volume() > 1.01 * plain.volume()
    # a lone particle is debris (fewer than min_block): its sphere, not its cell
    lone = {"x": np.zeros((1, 3)), "radius": np.array([R]), "fragment": np.zeros(1),
            "mass": np.array([300.0 * cell]), "density": np.array([300.0])}  # fmt: skip
    sphere = extract(lone, voxel_size=R / 8)
    assert sphere.volume() == pytest.approx(4 / 3 * math.pi * R**3, rel=0.02)


def test_debris_is_drawn_as_rough_chunks_that_keep_their_shape():
    """Issue 34: small fragments as chunks of broken snow, not balls: each
    particle's own polytope (seeded by its index: the same shape in every
    frame, another particle another), about the sphere's volume on average,
    closed; blocks are not carved."""
    n = 40
    x = np.array([[10.0 * R * i, 0.0, 0.0] for i in range(n)])  # far apart
    frame = {"x": x, "radius": np.full(n, R), "fragment": np.arange(n)}
    balls, chunks = extract(frame), extract(frame, chunks=True)
    closed(chunks)
    # CHUNK_DEPTH is set so that the mean chunk holds its sphere's volume
    assert chunks.volume() == pytest.approx(balls.volume(), rel=0.1)
    pieces = trimesh.Trimesh(chunks.vertices, chunks.faces, process=False).split(
        only_watertight=True
    )
    assert len(pieces) == n
    shapes = []
    for k in (0, 1):
        piece = pieces[int(np.argmin([abs(p.centroid[0] - x[k, 0]) for p in pieces]))]
        dist = np.linalg.norm(piece.vertices - x[k], axis=1)
        assert dist.max() / dist.min() > 1.3  # far from a sphere
        shapes.append(np.sort(dist))
    assert not np.allclose(shapes[0], shapes[1])  # each particle its own shape
    # a later frame, moved by whole voxels (the same samples): the same shapes
    shift = np.array([27, -87, 147]) * surface.default_voxel_size(frame["radius"])
    again = extract(frame | {"x": x + shift}, chunks=True)
    # atol: the field summed at other coordinates rounds differently (~1e-8 m)
    np.testing.assert_allclose(again.vertices - shift, chunks.vertices, atol=1e-6)
    block = pack(5, 4, 3)
    assert np.array_equal(extract(block, chunks=True).vertices, extract(block).vertices)
