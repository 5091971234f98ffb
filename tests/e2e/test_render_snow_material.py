"""The snow material in POV-Ray (issue 34): a slab of snow on paving in front
of the default house, rendered, reads as snow: its sunlit top bright but not
clipped (its shape shows), its face away from the sun a light blue-grey (the
light scattered inside the snow), not black, and a faint sparkle on the top."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.render import povray
from snowslide.render.camera import default_camera
from snowslide.scene.roof import build_roof
from snowslide.surface import Mesh

W, H = 640, 360  # [px] the top of the slab ~80 x 20 px
LO, HI = np.array([-1.0, 1.0, 0.0]), np.array([1.0, 3.0, 0.5])  # [m] the slab

pytestmark = pytest.mark.skipif(
    shutil.which("povray") is None, reason="POV-Ray not installed"
)


def box_mesh(lo: np.ndarray, hi: np.ndarray) -> Mesh:
    """A closed box, four vertices a face with that face's normal (flat)."""
    verts, faces, normals = [], [], []
    for axis in range(3):
        for side, n in ((lo, -1.0), (hi, 1.0)):
            u, v = [a for a in range(3) if a != axis]
            quad = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = lo.copy()
                p[axis] = side[axis]
                p[u] = (lo, hi)[a][u]
                p[v] = (lo, hi)[b][v]
                quad.append(p)
            k = len(verts)
            verts += quad
            normal = np.zeros(3)
            normal[axis] = n
            normals += [normal] * 4
            faces += [[k, k + 1, k + 2], [k, k + 2, k + 3]]
    return Mesh(np.array(verts), np.array(faces), np.array(normals))


@pytest.fixture(scope="module")
def slab(tmp_path_factory):
    from PIL import Image

    roof = build_roof(Scenario().resolved().roof)
    camera = default_camera(roof, aspect=W / H)
    out = tmp_path_factory.mktemp("snow")
    povray.write_scene(out, roof, camera, W / H, "rigid")
    png = out / "slab.png"
    text = povray.frame_text(box_mesh(LO, HI))
    povray.render_pov(text, png, W, H, "povray")
    with Image.open(png) as im:
        img = np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0
    return img, camera


def face_pixels(img, camera, corners: np.ndarray) -> np.ndarray:
    """(K, 3) pixel colours inside the middle half of a face (its corners)."""
    pix, depth = camera.project(corners, W, H)
    assert (depth > 0).all()
    centre = pix.mean(axis=0)
    half = 0.25 * (pix.max(axis=0) - pix.min(axis=0))
    c0, r0 = np.floor(centre - half).astype(int)
    c1, r1 = np.ceil(centre + half).astype(int)
    assert c1 - c0 >= 6 and r1 - r0 >= 4, "the face is too small in the image"
    return img[r0:r1, c0:c1].reshape(-1, 3)


def test_sunlit_top_is_bright_white_and_not_clipped(slab):
    img, camera = slab
    top = np.array([[x, y, HI[2]] for x in (LO[0], HI[0]) for y in (LO[1], HI[1])])
    rgb = face_pixels(img, camera, top)
    mean = rgb.mean(axis=0)
    assert 0.7 < mean.mean() < 0.95  # bright, but below white: its shading shows
    assert np.ptp(mean) < 0.1  # white, a little cool
    assert (rgb.min(axis=1) > 0.995).mean() < 0.05  # (almost) nothing clipped


def test_face_away_from_the_sun_is_light_blue_grey(slab):
    img, camera = slab
    # the +x face: the camera sees it, the sun (from -x) does not
    side = np.array([[HI[0], y, z] for y in (LO[1], HI[1]) for z in (LO[2], HI[2])])
    rgb = face_pixels(img, camera, side).mean(axis=0)
    top = np.array([[x, y, HI[2]] for x in (LO[0], HI[0]) for y in (LO[1], HI[1])])
    lit = face_pixels(img, camera, top).mean(axis=0)
    assert rgb[2] > rgb[0] + 0.04  # blue over red: the shade of snow
    assert 0.3 < rgb.mean() < lit.mean() - 0.1  # shaded, yet far from black


def test_top_has_a_faint_sparkle(slab):
    """Glints: a few pixels of the sunlit top well above its median (2 % of
    12 mm cells are ice facets, each glinting where its tilt catches the sun:
    0.7 % of the top's ~1 cm pixels; none without them), not so many that the
    snow looks like glitter."""
    img, camera = slab
    top = np.array([[x, y, HI[2]] for x in (LO[0], HI[0]) for y in (LO[1], HI[1])])
    grey = face_pixels(img, camera, top).mean(axis=1)
    glints = (grey > np.median(grey) + 0.04).mean()
    assert 0.001 < glints < 0.05  # none without glints (measured 0)
