"""The snow cover's dents read from a run's frames (analysis.dents), and the
reader of selected frame arrays they use (io.frames.load_arrays).

A sphere of radius r sunk d into the cover leaves the cover at its lower
surface: height ``z - sqrt(r^2 - rho^2)`` at plan distance rho from its
centre, ``-d`` under the centre, 0 beyond the footprint radius
``sqrt(r^2 - (r - d)^2)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from snowslide.analysis.dents import (
    DENT_THRESHOLD,
    DentField,
    dent_fields,
    dent_mesh,
    ground_meshes,
    run_dents,
)
from snowslide.io.frames import (
    MissingArray,
    load_arrays,
    load_frame,
    write_frame,
    write_particles,
)
from snowslide.io.geometry import write_geometry
from snowslide.roof.faces import planar_roof

R = 0.075  # [m] the default scene's particle radius


def sphere(x: float, y: float, sunk: float, r: float = R) -> np.ndarray:
    """(1, 3) the centre of a sphere whose bottom is ``sunk`` [m] below z = 0."""
    return np.array([[x, y, r - sunk]])


def node_xy(field: DentField) -> tuple[np.ndarray, np.ndarray]:
    ny, nx = field.height.shape
    return (field.origin[0] + field.cell * np.arange(nx)[None, :],
            field.origin[1] + field.cell * np.arange(ny)[:, None])  # fmt: skip


def cap(field: DentField, c: np.ndarray, r: float = R) -> np.ndarray:
    """The analytic cover under one sphere at ``c`` (3,), at the field's nodes."""
    x, y = node_xy(field)
    rho2 = (x - c[0]) ** 2 + (y - c[1]) ** 2
    below = c[2] - np.sqrt(np.maximum(r * r - rho2, 0.0))
    return np.where(rho2 < r * r, np.minimum(below, 0.0), 0.0)


@pytest.mark.parametrize("centre", [(0.0, 0.0), (0.013, -0.021), (3.31, 7.07)])
def test_a_sphere_sunk_2_cm_leaves_its_cap(centre):
    x = sphere(*centre, sunk=0.02)
    (field,) = dent_fields([(x, np.array([R]))], [0])
    assert field is not None
    # 1e-12: the nodes' positions are sums of float cells
    np.testing.assert_allclose(field.height, cap(field, x[0]), atol=1e-12)
    gx, gy = node_xy(field)
    rho = np.hypot(gx - centre[0], gy - centre[1])
    footprint = np.sqrt(R**2 - (R - 0.02) ** 2)
    assert (field.height[rho >= footprint] == 0.0).all()
    assert (field.height[rho < footprint - 1e-9] < 0.0).all()
    if centre == (0.0, 0.0):  # a node under the centre: the full 2 cm
        assert field.height.min() == pytest.approx(-0.02, abs=1e-12)
    assert field.height[:2].max() == field.height[-2:].max() == 0.0  # level rim


def test_the_dent_stays_when_the_sphere_lifts_off():
    r = np.array([R])
    frames = [(sphere(0, 0, -0.5), r), (sphere(0, 0, 0.02), r),
              (sphere(0, 0, -1.0), r), (sphere(2, 0, -1.0), r)]  # fmt: skip
    before, sunk, lifted, gone = dent_fields(frames, [0, 1, 2, 3])
    assert before is None
    assert sunk is not None and sunk.depth == pytest.approx(0.02, abs=1e-12)
    assert lifted is sunk and gone is sunk  # unchanged: the same field


def test_the_deepest_of_every_frame_so_far_and_none_from_later_ones():
    r = np.array([R])
    frames = [(sphere(0, 0, 0.02), r), (sphere(0, 0, 0.01), r),
              (sphere(0, 0, 0.04), r), (sphere(1, 0, 0.03), r)]  # fmt: skip
    fields = dent_fields(frames, [3, 0, 1, 2])  # any order
    depths = [f.depth for f in fields]
    assert depths == pytest.approx([0.04, 0.02, 0.02, 0.04], abs=1e-12)
    # frame 3's dent at x = 1 m is in its field only
    assert fields[0].corners[1][0] > 1.0 > fields[3].corners[1][0]
    assert (fields[0].height <= fields[3].on(fields[0]) + 1e-12).all()


@pytest.mark.parametrize(
    ("sunk", "dented"),
    [(DENT_THRESHOLD * 0.8, False), (DENT_THRESHOLD * 1.2, True), (-0.01, False)],
)
def test_below_the_threshold_no_dent(sunk, dented):
    (field,) = dent_fields([(sphere(0, 0, sunk), np.array([R]))], [0])
    assert (field is not None) is dented
    if dented:
        assert field.depth == pytest.approx(sunk, abs=1e-12)


def test_a_sphere_sunk_past_its_centre_makes_a_round_pit():
    x = sphere(0.0, 0.0, 1.5 * R)  # its centre R/2 below the cover
    (field,) = dent_fields([(x, np.array([R]))], [0])
    np.testing.assert_allclose(field.height, cap(field, x[0]), atol=1e-12)
    gx, gy = node_xy(field)
    assert (field.height[np.hypot(gx, gy) < R - 1e-9] <= -0.5 * R).all()


def test_a_gap_narrower_than_a_particle_between_dents_is_pressed_too():
    # two spheres sunk 5 cm (footprints 14 cm across) 20 cm apart: the 6 cm
    # of cover between them would stand at z = 0 on the node between them
    x = np.concatenate([sphere(0.0, 0.0, 0.05), sphere(0.2, 0.0, 0.05)])
    (field,) = dent_fields([(x, np.full(2, R))], [0])
    raw = np.minimum(cap(field, x[0]), cap(field, x[1]))
    assert (field.height <= raw + 1e-12).all()  # only ever deeper
    gx, gy = node_xy(field)
    mid = np.unravel_index(np.argmin(np.hypot(gx - 0.1, gy)), field.height.shape)
    assert raw[mid] == 0.0 and field.height[mid] < -0.02


def test_the_mesh_covers_the_rectangle_facing_up_at_the_field_heights():
    x = np.concatenate([sphere(0.0, 0.0, 0.03), sphere(0.6, 0.2, 0.02)])
    (field,) = dent_fields([(x, np.full(2, R))], [0])
    mesh = dent_mesh(field)
    a, b, c = (mesh.vertices[mesh.faces[:, k]] for k in range(3))
    up = np.cross(b - a, c - a)[:, 2]
    assert (up > 0).all()  # every triangle faces up
    (x0, y0), (x1, y1) = field.corners
    assert 0.5 * up.sum() == pytest.approx((x1 - x0) * (y1 - y0), rel=1e-9)
    # the vertices lie on the field: the nodes' heights, 0 for the level runs
    j = np.rint((mesh.vertices[:, 0] - x0) / field.cell).astype(int)
    i = np.rint((mesh.vertices[:, 1] - y0) / field.cell).astype(int)
    np.testing.assert_allclose(mesh.vertices[:, 2], field.height[i, j], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    assert (mesh.normals[:, 2] > 0).all()


def _run(tmp_path, frames, ground="snow", format2=False):
    run = tmp_path / "run"
    if format2:
        write_particles(run, frames[0][1], np.ones(len(frames[0][1])),
                        ["x", "v", "radius", "mass"], "float32")  # fmt: skip
    for k, (x, r) in enumerate(frames):
        arrays = {"t": np.float64(0.1 * k), "x": x, "v": np.zeros_like(x),
                  "radius": r, "mass": np.ones(len(r))}  # fmt: skip
        write_frame(run, k, arrays)
    write_geometry(run, planar_roof("gable", 40.0, 4.0, 3.0, 3.0), ground=ground)
    return run


@pytest.mark.parametrize("format2", [False, True])
def test_a_run_folder_dents_only_on_a_snow_cover(tmp_path, format2):
    r = np.array([R])
    frames = [(sphere(0, 4, -1.0), r), (sphere(0, 4, 0.02), r)]
    snow = _run(tmp_path / "snow", frames, "snow", format2)
    rigid = _run(tmp_path / "rigid", frames, "rigid", format2)
    none, field = run_dents(snow, [0, 1])
    assert none is None and field.depth == pytest.approx(0.02, abs=1e-6)  # float32
    assert run_dents(rigid, [0, 1]) == [None, None]
    meshes = ground_meshes(snow, [0, 1])
    assert meshes[0] is None and meshes[1] is not None
    assert ground_meshes(rigid, [0, 1]) == [None, None]


def test_meshes_of_a_run_share_the_last_frames_triangles(tmp_path):
    r = np.array([R])
    frames = [(sphere(0, 4, 0.02), r), (sphere(0, 4, -1.0), r),
              (sphere(0.5, 4.3, 0.04), r)]  # fmt: skip
    run = _run(tmp_path, frames)
    first, held, last = ground_meshes(run, [0, 1, 2])
    assert held is first
    np.testing.assert_array_equal(first.faces, last.faces)
    np.testing.assert_array_equal(first.vertices[:, :2], last.vertices[:, :2])
    assert first.vertices[:, 2].min() == pytest.approx(-0.02, abs=1e-6)
    assert last.vertices[:, 2].min() == pytest.approx(-0.04, abs=1e-6)


@pytest.mark.parametrize("format2", [False, True])
def test_load_arrays_reads_what_load_frame_reads(tmp_path, format2):
    rng = np.random.default_rng(3)
    x = rng.normal(size=(5, 3))
    run = _run(tmp_path, [(x, np.full(5, R))], format2=format2)
    path = run / "frames" / "frame_00000.npz"
    whole, part = load_frame(path), load_arrays(path, ("x", "radius", "t"))
    assert list(part) == ["x", "radius", "t"]
    for name in part:
        np.testing.assert_array_equal(part[name], whole[name])
        assert part[name].dtype == whole[name].dtype
    with pytest.raises(MissingArray, match="no 'density'"):
        load_arrays(path, ("x", "density"))
