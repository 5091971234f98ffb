"""A mesh roof's house in POV-Ray, the camera that frames it, and the preview.

The house is the user's mesh as one ``mesh2`` (render.house); the run folder
for the pictures is made by hand (mesh_helpers): the example houses with a
patch of snow on the roof.
"""

from __future__ import annotations

import dataclasses
import re
import shutil

import numpy as np
import pytest

from mesh_helpers import EXAMPLES, example_geometry, frame, snow_on_roof, write_mesh_run
from snowslide.render import povray
from snowslide.render.camera import default_camera, key_points
from snowslide.render.house import house_text, mesh_house_text
from snowslide.roof.looks import triangle_looks

W, H = 200, 150  # [px]
needs_povray = pytest.mark.skipif(
    shutil.which("povray") is None, reason="POV-Ray not installed"
)
# what each example's surfaces are made of (scenarios/meshes/make_examples.py)
EXPECTED_LOOKS = {
    "gable_dormer": {"RoofMetal", "Wall"},
    "standing_seam": {"RoofMetal", "Wall"},
    "porch": {"RoofMetal", "RoofBitumen", "Wall"},
}


def block(text: str, name: str) -> tuple[int, list[str]]:
    """The count and the entries of a ``name { count, entries }`` block."""
    m = re.search(name + r" \{ (\d+),\n(.*?)\n \}", text, re.S)
    assert m, name
    return int(m.group(1)), m.group(2).split(",\n")


@pytest.mark.parametrize("name", EXAMPLES)
def test_mesh2_has_every_vertex_triangle_and_look(name):
    geo = example_geometry(name)
    text = mesh_house_text(geo)
    assert text.count("mesh2 {") == 1
    n_v, verts = block(text, "vertex_vectors")
    corners = np.unique(np.round(geo.tri.reshape(-1, 3), 6), axis=0)
    assert n_v == len(verts) == len(corners)  # each distinct corner once
    n_t, textures = block(text, "texture_list")
    names = [re.search(r"texture \{ (\w+) \}", t).group(1) for t in textures]
    assert n_t == len(names) and set(names) == EXPECTED_LOOKS[name]
    n_f, faces = block(text, "face_indices")
    assert n_f == len(faces) == len(geo.tri)
    rows = np.array([re.findall(r"-?\d+", f) for f in faces], dtype=int)
    v = np.array([re.findall(r"-?[\d.]+", p) for p in verts], dtype=float)
    # each face is its triangle (6 decimals written) and takes its own look
    np.testing.assert_allclose(v[rows[:, :3]], geo.tri, atol=1e-6)
    looks = np.array(names)[rows[:, 3]]
    np.testing.assert_array_equal(looks, triangle_looks(geo))
    walls = ~geo.face_is_roof[geo.tri_face]
    assert walls.any() and (looks[walls] == "Wall").all()
    for look in set(names) - {"RoofMetal", "Wall"}:  # declared where used
        assert f"#declare {look} = texture" in text


def test_materials_map_to_looks_and_unknown_ones_to_neutral():
    geo = example_geometry("porch")  # surfaces roof, walls, porch
    assert list(geo.group_material) == ["metal", "wall", "modified_bitumen"]
    for materials, expect in [
        (["asphalt_shingle", "wall", "epdm"], ("RoofShingle", "RoofMembrane")),
        (["standing_seam_metal", "wall", "TPO"], ("RoofMetal", "RoofMembrane")),
        (["unobtainium", "wall", "wall"], ("RoofNeutral", "Wall")),
    ]:
        other = dataclasses.replace(geo, group_material=np.array(materials))
        looks = triangle_looks(other)
        group = geo.face_group[geo.tri_face]
        roofed = geo.face_is_roof[geo.tri_face]
        assert set(looks[roofed & (group == 0)]) == {expect[0]}
        assert set(looks[roofed & (group == 2)]) == {expect[1]}
        assert set(looks[~roofed]) == {"Wall"}


def test_mesh_scene_has_no_builtin_walls_and_builtin_scene_is_unchanged():
    geo = example_geometry("gable_dormer")
    text = povray.scene_text(geo, default_camera(geo), W / H)
    assert "mesh2 {" in text and "intersection {" not in text and "box {" not in text
    from snowslide.roof.faces import planar_roof

    shed = planar_roof("shed", 40.0, 2.0, 3.0, 3.0)
    text = house_text(shed)
    assert "intersection {" in text and "mesh2" not in text


@pytest.mark.parametrize("name", EXAMPLES)
def test_camera_frames_the_house_and_the_ground_before_the_main_eave(name):
    from snowslide.roof.eaves import eaves

    geo = example_geometry(name)
    cam = default_camera(geo, aspect=W / H)
    corners = geo.tri.reshape(-1, 3)
    e = eaves(geo)
    k = e.main()
    mid = 0.5 * (e.a[k] + e.b[k])
    before = np.array([[*(mid + 0.4 * e.height[k] * e.outward[k]), 0.0]])
    for pts in (corners, before, key_points(geo)):
        pix, depth = cam.project(pts, W, H)
        assert (depth > 0).all()
        assert ((pix >= 0) & (pix <= [W, H])).all()
    # the camera stands on the main eave's side of the house
    loc = np.asarray(cam.location[:2]) - corners[:, :2].mean(axis=0)
    assert loc @ e.outward[k] > 0


@pytest.fixture(scope="module")
def mesh_runs(tmp_path_factory):
    """Per example: a run folder with a patch of snow on the face of the main
    eave, the face the camera looks at (x < 0: half of it, so the roof shows)."""
    from snowslide.analysis.hazard_mesh import on_face
    from snowslide.roof.eaves import eaves

    runs = {}
    for name in EXAMPLES:
        geo = example_geometry(name)
        e = eaves(geo)
        x = snow_on_roof(geo, spacing=0.16, radius=0.08)
        x = x[(x[:, 0] < 0.0) & on_face(geo, int(e.face[e.main()]), x)]
        frames = [frame(t, x, geo, radius=0.08) for t in (0.0, 0.1)]
        runs[name] = write_mesh_run(tmp_path_factory.mktemp(name) / "run", geo, frames)
    return runs


def rgb(path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0


def _wall_and_snow_pixels(run, name, img):
    """Image pixels of a wall triangle's centre and of the snow's centre."""
    from snowslide.io.frames import load_frame

    geo = example_geometry(name)
    cam = default_camera(geo, aspect=W / H)
    fr = load_frame(run / "frames" / "frame_00000.npz")
    walls = geo.tri[~geo.face_is_roof[geo.tri_face]]
    pix, depth = cam.project(walls.mean(axis=1), W, H)
    # the nearest wall triangle centre in view: not hidden behind the house
    order = np.argsort(depth)
    wall = pix[order[0]].astype(int)
    snow_pix, _ = cam.project(fr["x"], W, H)
    return img[wall[1], wall[0]], snow_pix


@needs_povray
@pytest.mark.parametrize("name", EXAMPLES)
def test_povray_renders_the_house(mesh_runs, name):
    from snowslide.render.pipeline import render_run

    run = mesh_runs[name]
    res = render_run(run, width=W, height=H, workers=1, max_frames=1)
    img = rgb(res.frames[0])
    assert img.shape == (H, W, 3)
    assert img.std(axis=(0, 1)).min() > 0.05  # not blank: sky, house, snow
    wall, snow_pix = _wall_and_snow_pixels(run, name, img)
    assert wall[0] > wall[2] + 0.1  # brick: red over blue (sky and snow: blue)
    # the snow patch is bright where its particles project
    cols, rows = np.clip(snow_pix.astype(int), 0, [W - 1, H - 1]).T
    assert np.median(img[rows, cols].mean(axis=1)) > 0.6


@pytest.mark.parametrize("name", EXAMPLES)
def test_preview_draws_the_mesh_house(mesh_runs, name, tmp_path):
    from snowslide.render.pipeline import render_run

    run = mesh_runs[name]
    res = render_run(run, width=W, height=H, preview=True, workers=1, max_frames=1)
    img = rgb(res.frames[0])
    assert img.std(axis=(0, 1)).min() > 0.05
    wall, _ = _wall_and_snow_pixels(run, name, img)
    assert wall[0] > wall[2] + 0.1


def test_camera_frames_a_mesh_house_without_eaves():
    geo = example_geometry("porch")
    shut = dataclasses.replace(geo, eave_segments=np.zeros((0, 2, 3)))
    cam = default_camera(shut, aspect=W / H)
    pix, depth = cam.project(shut.tri.reshape(-1, 3), W, H)
    assert (depth > 0).all() and ((pix >= 0) & (pix <= [W, H])).all()
