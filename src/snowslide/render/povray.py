"""POV-Ray scenes of a run and the POV-Ray runner (paper §III: marching cubes,
then POV-Ray).

A frame's scene is ``scene.inc`` (sky, light, ground, house, roof, camera:
the same for every frame) plus the frame's snow as a ``mesh2``. Where the snow
has dented the ground's snow cover (analysis.dents) in a rendered frame, the
ground is no longer the same for every frame: ``scene.inc`` then leaves it
out and each frame draws its own (:func:`ground_text`: the plane, and the
dented cover as a mesh once there are dents), because POV-Ray can neither
remove nor clip an object an included file has declared, and a plane at
z = 0 would hide the dents below it; a run without dents keeps its ground in
``scene.inc``, as before. POV-Ray's
default I/O policy only reads and writes the current folder (and /tmp, $HOME),
so POV-Ray runs inside ``DIR/render`` with plain file names.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from snowslide.analysis.dents import DentField, dent_mesh
from snowslide.io.frames import write_atomic
from snowslide.render.camera import Camera, house_box
from snowslide.render.colour import ColourScale, texture_list_text
from snowslide.render.house import house_text
from snowslide.render.house import pov_vector as _vec
from snowslide.roof.faces import RoofGeometry
from snowslide.roof.guards import GuardSet
from snowslide.surface import Mesh

SCENE_INC = "scene.inc"

# Snow: a white that scatters light inside it, drawn without POV-Ray's
# subsurface light transport (4x to 18x the time of a frame: benchmarks/LOG.md,
# 2026-12-25): the light that comes back out of the snow's depth is a bluish
# glow in its shade (emission: the blue of the long paths through ice) and a
# soft terminator (brilliance < 1: the lit side wraps round a block as light
# diffused under the surface does); diffuse 0.68 keeps sunlit snow below
# white, so its shape reads; a fine grain; and a faint sparkle in the sun:
# GLINT_FRACTION of cells GLINT_CELL across (about a pixel of the default view)
# are ice facets, each tilted its own way, with a sharp highlight; in the
# shade they do not glint.
GLINT_CELL = 0.012  # [m]
GLINT_FRACTION = 0.02  # [-]
_MATERIALS = """\
#declare SnowFinish = finish {
  ambient 0 emission rgb <0.045, 0.06, 0.1>
  diffuse 0.68 brilliance 0.7
  specular 0.04 roughness 0.08
}
// plain snow (the coloured fields paint their pigment on it)
#declare SnowMatte = texture {
  pigment { rgb <0.92, 0.95, 1.0> }
  normal { granite 0.15 scale 0.012 }
  finish { SnowFinish }
}
// a glint: a clear layer over the snow that adds only a highlight, its ice
// facets tilted every way (the snow under it keeps its own shading)
#declare GlintLayer = texture {
  pigment { rgbt 1 } normal { granite 2 scale 0.015 }
  finish { ambient 0 diffuse 0 specular 2.5 roughness 0.1 }
}
// the glints' cells as a function: a texture scaled as a whole would scale
// its entries' grain as well
#declare GlintCells = function { pattern { cells scale <GLINT_CELL> } }
#declare SnowGlint = texture { SnowMatte } texture { GlintLayer }
#declare Snow = texture {
  function { GlintCells(x, y, z) }
  texture_map { [<GLINT_LEVEL> SnowMatte] [<GLINT_LEVEL> SnowGlint] }
}
#declare RoofMetal = texture {
  pigment { rgb <0.16, 0.19, 0.22> }
  finish { ambient 0 diffuse 0.6 specular 0.25 roughness 0.03 metallic 0.6 }
}
#declare Fascia = texture {
  pigment { rgb <0.85, 0.84, 0.8> } finish { ambient 0 diffuse 0.7 }
}
#declare Wall = texture {
  pigment { gradient z scale 0.16 color_map {
    [0.0 rgb <0.47, 0.3, 0.19>] [0.9 rgb <0.5, 0.32, 0.2>]
    [0.9 rgb <0.36, 0.22, 0.14>] [1.0 rgb <0.36, 0.22, 0.14>] } }
  finish { ambient 0 diffuse 0.75 }
}
#declare Paving = texture {
  pigment { granite color_map { [0 rgb <0.23, 0.22, 0.2>] [1 rgb <0.33, 0.32, 0.3>] }
    scale 0.4 }
  normal { bumps 0.3 scale 0.05 }
  finish { ambient 0 diffuse 0.8 }
}
// a snow cover: the snow's white, a little rougher, softly undulating, as
// faintly sparkling (its grain and glints as the snow's); beyond 36-60 m from
// the house smooth (sub-pixel bumps there only grey the ground toward the
// horizon, where it should meet the sky's pale rim)
#declare SnowCoverFar = texture {
  pigment { rgb <0.9, 0.93, 0.97> } finish { SnowFinish diffuse 0.82 }
}
#declare SnowCoverNear = texture {
  pigment { rgb <0.9, 0.93, 0.97> }
  normal { average normal_map {
    [1 bumps 0.25 scale 0.6] [1 granite 0.12 scale 0.012] } }
  finish { SnowFinish diffuse 0.82 }
}
#declare SnowCoverGlint = texture { SnowCoverNear } texture { GlintLayer }
#declare SnowCover = texture {
  function { min(1, sqrt(x * x + y * y) / 60) }  // [-] 1 at 60 m out
  texture_map { [0.6 function { GlintCells(x, y, z) } texture_map {
      [<GLINT_LEVEL> SnowCoverNear] [<GLINT_LEVEL> SnowCoverGlint] }]
    [1.0 SnowCoverFar] }
}
"""
GROUND_TEXTURES = {"snow": "SnowCover", "rigid": "Paving"}

_SKY_AND_LIGHT = """\
sky_sphere { pigment { gradient z
  color_map { [0.0 rgb <0.78, 0.83, 0.9>] [0.06 rgb <0.56, 0.68, 0.88>]
              [0.3 rgb <0.3, 0.47, 0.8>] [1.0 rgb <0.2, 0.36, 0.72>] } } }
// parallel: the same sun on the house and on the ground out to the horizon
// (a point light 200 m off dims the far ground to a grey band)
light_source { <SUN> rgb <1.0, 0.97, 0.9> * 1.25 parallel point_at <0, 0, 0>
  area_light <0.9, 0, 0>, <0, 0.9, 0>, 3, 3 adaptive 0 jitter orient circular }
light_source { <FILL> rgb <0.5, 0.6, 0.75> * 0.42 shadowless
  parallel point_at <0, 0, 0> }
light_source { <BOUNCE> rgb <0.32, 0.3, 0.28> * 0.35 shadowless }
"""


class PovrayMissing(RuntimeError):
    """No POV-Ray executable; the message says how to get one."""


class PovrayFailed(RuntimeError):
    """POV-Ray ran but made no image; the message ends with its last errors."""


def find_povray() -> str:
    """Path of the POV-Ray executable (``$SNOWSLIDE_POVRAY`` or ``povray``)."""
    exe = os.environ.get("SNOWSLIDE_POVRAY") or "povray"
    found = shutil.which(exe)
    if not found:
        raise PovrayMissing(
            f"POV-Ray not found ({exe!r}): install it with "
            "`sudo apt-get install povray`, or use --preview for a quick "
            "matplotlib render"
        )
    return found


def camera_text(camera: Camera, aspect: float) -> str:
    direction, right, up = camera.screen(aspect)
    return (
        "camera { perspective\n"
        f"  location {_vec(camera.location)}\n"
        f"  direction {_vec(direction)}\n"
        f"  right {_vec(right)}\n"
        f"  up {_vec(up)}\n}}\n"
    )


def sun_positions(roof: RoofGeometry) -> dict[str, str]:
    lo, hi = house_box(roof)
    s = max(float(np.max(hi - lo)), 3.0)
    return {
        "<SUN>": _vec((-7.0 * s, 14.0 * s, 15.0 * s)),
        "<FILL>": _vec((12.0 * s, 2.0 * s, 9.0 * s)),
        "<BOUNCE>": _vec((2.0 * s, 4.0 * s, -6.0 * s)),
    }


def scene_text(
    roof: RoofGeometry, camera: Camera, aspect: float, ground: str = "snow",
    ground_in_scene: bool = True,
) -> str:  # fmt: skip
    """``scene.inc``: everything but the snow; ``ground``: the ground's kind
    (a snow cover or paving); ``ground_in_scene`` False: without the ground,
    which each frame then draws (:func:`ground_text`)."""
    sky = _SKY_AND_LIGHT
    for key, value in sun_positions(roof).items():
        sky = sky.replace(key, value)
    head = "// snowslide: static scene (sky, light, ground, house, roof, camera)\n"
    if not ground_in_scene:
        head = (
            "// snowslide: static scene (sky, light, house, roof, camera; each\n"
            "// frame draws the ground, its snow cover dented by the snow)\n"
        )
    return (
        head + "#version 3.7;\n"
        "global_settings { assumed_gamma 1.0 max_trace_level 6 }\n"
        + _MATERIALS.replace("<GLINT_CELL>", f"{GLINT_CELL:g}").replace(
            "<GLINT_LEVEL>", f"{1.0 - GLINT_FRACTION:g}"
        )
        + sky
        + camera_text(camera, aspect)
        + (ground_text(ground) if ground_in_scene else "")
        + house_text(roof)
    )


def ground_text(ground: str = "snow", dents: DentField | None = None) -> str:
    """The ground: the plane z = 0 in the texture of its kind ``ground``.

    dents : the snow cover's dents (analysis.dents): the plane is clipped
            away over their rectangle but for half a cell at its rim (the
            rectangle's rim is level, so plane and mesh overlap there
            without a gap) and the cover inside is a ``mesh2`` of the same
            texture, which is a function of the world position, so the two
            meet unseen. None: the plane alone, the old scene's text.
    """
    texture = GROUND_TEXTURES[ground]
    if dents is None:
        return f"plane {{ z, 0 texture {{ {texture} }} }}\n"
    (x0, y0), (x1, y1) = dents.corners
    inset = 0.5 * dents.cell
    lo = _vec((x0 + inset, y0 + inset, -1.0))
    hi = _vec((x1 - inset, y1 - inset, 1.0))
    return (
        "// the snow cover, dented where the snow pressed into it\n"
        f"plane {{ z, 0 texture {{ {texture} }}\n"
        f"  clipped_by {{ box {{ {lo}, {hi} inverse }} }} }}\n"
        + mesh2_text(dent_mesh(dents), texture=texture)
    )


def _rows(array: np.ndarray, fmt: str) -> str:
    """Rows as POV-Ray vectors ``<a,b,c>``, comma separated (one ``%`` over
    the whole array: numpy.savetxt formats row by row in Python, a third of
    a frame's time for a house's meshes)."""
    return _formatted(array, f"<{fmt},{fmt},{fmt}>")


def _formatted(array: np.ndarray, row: str) -> str:
    """``row % tuple(each row of array)``, joined by ",\n"."""
    if len(array) == 0:
        return ""
    return ",\n".join([row] * len(array)) % tuple(array.ravel().tolist())


def mesh2_text(
    mesh: Mesh,
    texture: str = "Snow",
    vertex_colour: tuple[ColourScale, NDArray[np.float64]] | None = None,
) -> str:
    """A ``mesh2`` with per-vertex normals; empty string for an empty mesh.

    vertex_colour : (scale, (V,) field values at the vertices): each vertex
                    takes the ``texture`` in the scale's colour, blended over
                    the faces (a ``texture_list``, three indices per face)
    """
    if len(mesh.faces) == 0:
        return ""
    v, n, f = mesh.vertices, mesh.normals, mesh.faces
    head = (
        f"mesh2 {{\n vertex_vectors {{ {len(v)},\n{_rows(v, '%.4f')}\n }}\n"
        f" normal_vectors {{ {len(n)},\n{_rows(n, '%.3f')}\n }}\n"
    )
    if vertex_colour is None:
        return (
            head + f" face_indices {{ {len(f)},\n{_rows(f, '%d')}\n }}\n"
            f" texture {{ {texture} }}\n}}\n"
        )
    scale, values = vertex_colour
    level = scale.levels(values)[f]  # (F, 3) texture index of each corner
    rows = _formatted(np.hstack([f, level]), "<%d,%d,%d>,%d,%d,%d")
    return (
        head + texture_list_text(scale, f"{texture}Matte")
        + f" face_indices {{ {len(f)},\n{rows}\n }}\n"
        f" texture {{ {texture} }}\n}}\n"
    )  # fmt: skip


def frame_text(
    mesh: Mesh,
    vertex_colour: tuple[ColourScale, NDArray[np.float64]] | None = None,
    ground: str = "",
) -> str:
    """One frame's scene: ``scene.inc``, ``ground`` (the frame's own ground,
    :func:`ground_text`, where scene.inc has none) and the snow (see
    :func:`mesh2_text`)."""
    return (
        f'#include "{SCENE_INC}"\n'
        + ground
        + mesh2_text(mesh, vertex_colour=vertex_colour)
    )


GUARD_THICKNESS = 0.008  # [m] a guard plate drawn as a box this thick


def guards_text(guards: GuardSet) -> str:
    """The snow guards' plates as thin galvanised-steel boxes standing on the
    roof, each behind (down the slope of) the face the snow pushes; empty
    without guards. Drawn in every frame, failed ones too (the geometry is
    the run's, io.guards; when one failed is in summary.json)."""
    if guards.n_plates == 0:
        return ""
    out = [
        "#declare GuardMetal = texture {\n  pigment { rgb <0.62, 0.64, 0.66> }\n"
        "  finish { ambient 0 diffuse 0.55 specular 0.5 roughness 0.02 "
        "metallic 0.8 reflection 0.08 }\n}\n"
    ]
    for p in range(guards.n_plates):
        a, n, u = guards.plate_across[p], guards.plate_normal[p], guards.plate_up[p]
        m = ", ".join(f"{v:.6g}" for v in (*a, *n, *u, *guards.plate_origin[p]))
        w, h = guards.plate_width[p], guards.plate_length[p]
        out.append(
            f"box {{ <0, {-GUARD_THICKNESS:.6g}, 0>, <{w:.6g}, 0, {h:.6g}> "
            f"texture {{ GuardMetal }} matrix <{m}> }}\n"
        )
    return "".join(out)


def write_scene(
    render_dir: Path, roof: RoofGeometry, camera: Camera, aspect: float,
    ground: str = "snow", guards: GuardSet | None = None,
    ground_in_scene: bool = True,
):  # fmt: skip
    text = scene_text(roof, camera, aspect, ground, ground_in_scene)
    text += guards_text(guards) if guards is not None else ""
    write_atomic(render_dir / SCENE_INC, lambda fh: fh.write(text), binary=False)


def render_pov(
    pov_text: str,
    png: Path,
    width: int,
    height: int,
    povray: str,
    threads: int = 1,
    quality: int = 9,
    antialias: float = 0.3,
) -> None:
    """Render one scene to ``png`` (atomically) in ``png``'s folder."""
    folder = png.parent
    stem = f".{png.stem}.{os.getpid()}"
    pov, tmp = folder / f"{stem}.pov", folder / f"{stem}.png"
    pov.write_text(pov_text, encoding="utf-8")
    cmd = [
        povray,
        f"+I{pov.name}",
        f"+O{tmp.name}",
        f"+W{width}",
        f"+H{height}",
        f"+Q{quality}",
        f"+WT{threads}",
        "+FN8",
        "-D",
        "-V",
        "+GA",
    ]
    if antialias:
        cmd += [f"+A{antialias}", "+AM2", "+R2"]
    try:
        proc = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        if proc.returncode != 0 or not tmp.exists():
            tail = " | ".join(proc.stderr.strip().splitlines()[-4:])
            raise PovrayFailed(f"POV-Ray failed on {png.name}: {tail}")
        os.replace(tmp, png)
    finally:
        pov.unlink(missing_ok=True)
        tmp.unlink(missing_ok=True)
