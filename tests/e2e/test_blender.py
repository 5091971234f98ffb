"""Blender opens a run's USD (issue 34 item 6): ``bpy`` (Blender as a Python
module, ``pip install bpy``, Python 3.11 only, several hundred MB: not a
dependency) imports ``snowslide export DIR --format usd,obj`` of a small
real run, the way an artist would, and finds the animation, the snow's
closed mesh where the particles are, z up, the looks, and renders a frame
with Cycles; and the OBJ sequence and the house's OBJ, z up. Opt-in:
``pytest -m blender tests/e2e/test_blender.py``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from snowslide.io import frame_paths, load_frame
from snowslide.io.usd import GROUND_RGB, SNOW_RGB
from snowslide.roof.looks import RGB, material_look
from snowslide.surface import CHUNK_BULGE, default_voxel_size

pytestmark = [pytest.mark.blender, pytest.mark.slow]

EAVE = 3.0  # [m] roof.eave_height
R = 0.05  # [m] snowpack.radius
# a warm gable's wet packs on both faces slide off within seconds (release
# regime (a), as tests/verification/test_house_walls.py's shed) and land
# around the house: a few hundred particles, a ~30-frame export
SCENE = {
    "roof.shape": "gable", "snowpack.faces": "all", "roof.length": 2.0,
    "roof.width": 2.0, "roof.eave_height": EAVE, "roof.overhang": 0.5,
    "roof.adhesion": "paper", "snowpack.radius": R, "snowpack.nx": 8,
    "snowpack.ny": 8, "snowpack.nz": 3, "snowpack.eave_gap": 0.1,
    "weather.model": "constant", "weather.air_c": 2.0,
    "thermal.snow_initial_c": -0.3, "thermal.roof_u_value": 2.5,
    "thermal.inside_c": 20.0, "simulation.duration": 70.0,
    "simulation.threads": 1, "output.frame_interval": 0.1,
    "output.slow_frame_interval": 20.0,
}  # fmt: skip
FLAT = 1e-6  # float32 coordinates of an exactly horizontal/vertical face


@pytest.fixture(scope="module")
def bpy():
    """Blender's module; skips if it is missing or does not load (a wheel
    for another Python, a system library it lacks)."""
    try:
        import bpy
    except ImportError as err:
        pytest.skip(f"import bpy failed ({err}); pip install bpy, Python 3.11")
    return bpy


@pytest.fixture(scope="module")
def exported(tmp_path_factory, cli) -> Path:
    out = tmp_path_factory.mktemp("blender") / "run"
    empty = out.parent / "empty.toml"
    empty.write_text("")
    sets = [a for k, v in SCENE.items() for a in ("--set", f"{k}={v}")]
    done = cli("run", empty, "--out", out, *sets, "--quiet")
    assert done.returncode == 0, done.stderr
    done = cli("export", out, "--format", "usd,obj", "--quiet")
    assert done.returncode == 0, done.stderr
    return out


def _world_vertices(obj, bpy) -> np.ndarray:
    """The evaluated object's vertices in world coordinates, (n, 3)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    m = np.array(ev.matrix_world)
    ev.to_mesh_clear()
    return co.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


def _world_normals(obj) -> np.ndarray:
    """The (static) mesh's face normals in world coordinates, (n, 3)."""
    n = np.empty(3 * len(obj.data.polygons))
    obj.data.polygons.foreach_get("normal", n)
    m = np.array(obj.matrix_world)[:3, :3]
    n = n.reshape(-1, 3) @ np.linalg.inv(m)  # normals take the inverse transpose
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _closed(obj, bpy) -> bool:
    """Every edge of the evaluated mesh has exactly two faces (bmesh)."""
    import bmesh

    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    bm = bmesh.new()
    bm.from_mesh(ev.to_mesh())
    ok = len(bm.faces) > 0 and all(len(e.link_faces) == 2 for e in bm.edges)
    bm.free()
    ev.to_mesh_clear()
    return ok


def _base_color(material) -> tuple[float, ...]:
    node = next(n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    return tuple(node.inputs["Base Color"].default_value)[:3]


def test_blender_imports_the_runs_usd_and_renders_it(bpy, exported, tmp_path):
    """The frame range is the export's frames; at every frame the snow's
    mesh is closed and its box holds the particles' centres, at most a
    chunk's reach (CHUNK_BULGE r) and a voxel beyond them (the surface
    reaches at least half a radius past a centre: MAX_SHRINK); the ground
    faces +z at z = 0, the walls stand vertical from the footing to the
    eave, the roof faces up above it; the snow, roof, walls and ground have
    their looks; the hidden particles come in on request; a Cycles frame
    lit by a sun is not blank."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    paths = frame_paths(exported)
    done = bpy.ops.wm.usd_import(filepath=str(exported / "snow.usdc"))
    assert done == {"FINISHED"}
    scene, objects = bpy.context.scene, bpy.data.objects
    codes = [int(p.stem.split("_")[-1]) for p in paths]
    assert (scene.frame_start, scene.frame_end) == (codes[0], codes[-1])
    assert scene.frame_end - scene.frame_start + 1 == len(paths)
    assert "Particles" not in objects  # invisible: only the surface renders

    surface = objects["Surface"]
    lows = []
    for code, path in zip(codes, paths, strict=True):
        scene.frame_set(code)
        x = load_frame(path)["x"]
        v = _world_vertices(surface, bpy)
        lo = v.min(axis=0)
        assert _holds_particles(v, x), code
        assert _closed(surface, bpy), code
        lows.append(lo)
    assert lows[0][2] > EAVE - R  # the pack at first on the roof, above the eave
    moved = np.abs(np.array(lows) - lows[0]).max()
    assert moved > 1.0  # [m] the animation plays: the snow slid off and fell

    ground = objects["Ground"]
    assert np.allclose(_world_normals(ground), [0.0, 0.0, 1.0], atol=FLAT)
    assert np.abs(_world_vertices(ground, bpy)[:, 2]).max() < FLAT
    walls = objects["Walls"]
    assert (np.abs(_world_normals(walls)[:, 2]) < FLAT).all()  # vertical
    wz = _world_vertices(walls, bpy)[:, 2]
    assert wz.min() <= 0.0 and wz.max() > EAVE  # footing up past the eave
    roof = objects["Roof"]
    assert (_world_normals(roof)[:, 2] > math.cos(math.radians(60.0))).all()
    assert _world_vertices(roof, bpy)[:, 2].min() == pytest.approx(EAVE, abs=FLAT)

    looks = {name: objects[name].active_material for name in
             ("Surface", "Roof", "Walls", "Ground")}  # fmt: skip
    assert all(looks.values()), looks
    assert _base_color(looks["Surface"]) == pytest.approx(SNOW_RGB, abs=FLAT)
    assert _base_color(looks["Ground"]) == pytest.approx(GROUND_RGB["snow"], abs=FLAT)

    png = _render(bpy, scene, codes[len(codes) // 4], tmp_path / "frame.png")
    from PIL import Image

    pixels = np.asarray(Image.open(png).convert("L"), dtype=float)
    assert pixels.shape == (90, 160)
    # an unlit or empty frame is uniform (measured: std 0.3 of 255 with no
    # light); the sunlit snow, house and ground span tens of levels
    assert pixels.std() > 10.0 and np.ptp(pixels) > 100.0

    bpy.ops.wm.read_factory_settings(use_empty=True)
    done = bpy.ops.wm.usd_import(filepath=str(exported / "snow.usdc"),
                                 import_visible_only=False)  # fmt: skip
    assert done == {"FINISHED"}
    scene = bpy.context.scene
    scene.frame_set(codes[-1])
    particles = bpy.data.objects["Particles"].evaluated_get(
        bpy.context.evaluated_depsgraph_get()
    )
    assert len(particles.data.points) == len(load_frame(paths[-1])["x"])


def _holds_particles(v: np.ndarray, x: np.ndarray) -> bool:
    """The surface's box ``v`` holds the centres ``x``, reaching at most a
    chunk's bulge (CHUNK_BULGE r) and a voxel beyond them."""
    lo, hi = v.min(axis=0), v.max(axis=0)
    reach = CHUNK_BULGE * R + default_voxel_size(np.full(1, R))
    return bool(
        (lo <= x.min(axis=0)).all() and (hi >= x.max(axis=0)).all()
        and (lo >= x.min(axis=0) - reach).all()
        and (hi <= x.max(axis=0) + reach).all()
    )  # fmt: skip


def test_blender_imports_the_obj_sequence_z_up(bpy, exported):
    """Each ``obj/snow_NNNN.obj`` (file n = run frame n - 1), imported with
    Forward Y, Up Z as docs/exports.md says, is a closed mesh whose box holds
    that frame's particles; ``roof/roof.obj`` brings its surfaces' looks from
    ``roof.mtl`` (Kd: the looks' linear RGB, 4 decimals)."""
    paths = frame_paths(exported)
    files = sorted((exported / "obj").glob("snow_*.obj"))
    assert len(files) == len(paths)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    for n, (obj, path) in enumerate(zip(files, paths, strict=True)):
        assert obj.name == f"snow_{n + 1:04d}.obj"
        done = bpy.ops.wm.obj_import(filepath=str(obj), forward_axis="Y", up_axis="Z")
        assert done == {"FINISHED"}
        (mesh,) = bpy.context.selected_objects
        assert _holds_particles(_world_vertices(mesh, bpy), load_frame(path)["x"])
        assert _closed(mesh, bpy), obj.name
        bpy.data.objects.remove(mesh)
    done = bpy.ops.wm.obj_import(
        filepath=str(exported / "roof" / "roof.obj"), forward_axis="Y", up_axis="Z"
    )
    assert done == {"FINISHED"}
    (roof,) = bpy.context.selected_objects
    names = {m.name for m in roof.data.materials}
    assert names == {"metal", "wall"}  # the gable's metal faces, its walls
    for m in roof.data.materials:
        rgb = RGB[material_look(m.name)]
        assert _base_color(m) == pytest.approx(rgb, abs=5e-5), m.name
    z = _world_vertices(roof, bpy)[:, 2]
    assert z.min() <= 0.0 and z.max() > EAVE  # z up: footing to the ridge


def _render(bpy, scene, code: int, png: Path) -> Path:
    """Add what the export does not carry (a camera three-quarter in front of
    the eave, a sun, a sky colour), render frame ``code`` 160 x 90 with
    Cycles on one CPU thread, 4 samples, into ``png``."""
    from mathutils import Vector

    box = _world_vertices(bpy.data.objects["Roof"], bpy)
    centre = Vector(((box.min(axis=0) + box.max(axis=0)) / 2.0).tolist())
    centre.z /= 2.0  # halfway down the house
    size = float(np.ptp(box, axis=0).max())
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.location = centre + Vector((2.5, 2.5, 1.0)) * size
    camera.rotation_euler = (
        (centre - camera.location).to_track_quat("-Z", "Y").to_euler()
    )
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.data.energy = 3.0  # [W/m^2] a bright day's sun in Blender's units
    sun.rotation_euler = (0.7, 0.2, 0.9)
    for obj in (camera, sun):
        scene.collection.objects.link(obj)
    scene.camera = camera
    scene.world = bpy.data.worlds.new("Sky")
    scene.world.color = (0.4, 0.5, 0.7)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 4
    scene.render.resolution_x, scene.render.resolution_y = 160, 90
    scene.render.resolution_percentage = 100
    scene.render.threads_mode, scene.render.threads = "FIXED", 1
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = str(png)
    scene.frame_set(code)
    bpy.ops.render.render(write_still=True)
    assert png.exists()
    return png
