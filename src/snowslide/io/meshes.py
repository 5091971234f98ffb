"""PLY and OBJ mesh sequences for Blender and Houdini.

Files are numbered from 1 with four digits, ``DIR/ply/snow_0001.ply``,
``snow_0002.ply``, ... (and ``DIR/obj/snow_0001.obj``), one per exported frame
in order, whatever the ``--stride``: Houdini's File SOP reads them as
``snow_$F4.ply`` on its default timeline that starts at frame 1, Blender's
Stop-motion-OBJ "Mesh Sequence" importer and the Sequence Loader add-on find
them by the ``snow_`` prefix. ``sequence.json`` next to them maps each file to
its run frame and time ``t`` and gives the playback rate that makes one
second of animation one second of snow (``fps = 1 / (stride * frame_interval)``).

The roof is written once, ``DIR/roof/roof.ply`` / ``roof.obj`` + ``roof.mtl``
(``io.roof_mesh``), and named in ``sequence.json`` (``roof``, relative).
Coordinates are the world frame of the run (DESIGN §1): metres, z up. PLY is
binary little-endian with float32 positions and normals; OBJ has ``v``,
``vn`` and ``f a//a b//b c//c`` lines.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.constants import MESH_FORMATS as FORMATS
from snowslide.io.frames import write_atomic

SEQUENCE_PREFIX = "snow_"
SEQUENCE_PAD = 4  # Houdini $F4; Blender importers sort by the number


def sequence_name(number: int, ext: str) -> str:
    """``snow_0001.ply`` for ``number = 1`` (numbers start at 1)."""
    return f"{SEQUENCE_PREFIX}{number:0{SEQUENCE_PAD}d}.{ext}"


def _arrays(mesh: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    vertices = np.asarray(mesh.vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    normals = getattr(mesh, "normals", None)
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
        if len(normals) != len(vertices):
            normals = None
    return vertices, faces, normals


def ply_bytes(
    mesh: Any, comment: str = "snowslide snow surface, metres, z up"
) -> bytes:
    """A binary little-endian PLY of ``mesh`` (vertices, faces, optional normals)."""
    vertices, faces, normals = _arrays(mesh)
    props = ["x", "y", "z"] + (["nx", "ny", "nz"] if normals is not None else [])
    header = [
        "ply",
        "format binary_little_endian 1.0",
        f"comment {comment}",
        f"element vertex {len(vertices)}",
        *(f"property float {p}" for p in props),
        f"element face {len(faces)}",
        "property list uchar int vertex_indices",
        "end_header",
        "",
    ]
    vert = np.empty(len(vertices), dtype=[(p, "<f4") for p in props])
    for a, p in enumerate("xyz"):
        vert[p] = vertices[:, a]
    if normals is not None:
        for a, p in enumerate(("nx", "ny", "nz")):
            vert[p] = normals[:, a]
    face = np.empty(len(faces), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    face["n"] = 3
    face["v"] = faces
    return "\n".join(header).encode("ascii") + vert.tobytes() + face.tobytes()


def obj_text(
    mesh: Any,
    comment: str = "snowslide snow surface, metres, z up",
    material: str | None = None,
) -> str:
    """A Wavefront OBJ of ``mesh``: ``v``, ``vn`` (if normals) and ``f`` lines;
    with ``material``, its faces take that material of ``<material>.mtl``
    beside the file (``mtllib``, ``usemtl``)."""
    vertices, faces, normals = _arrays(mesh)
    parts = [f"# {comment}\n"]
    if material:
        parts.append(f"mtllib {material}.mtl\n")
    parts.append(_lines("v %.9g %.9g %.9g\n", vertices))
    if material:
        parts.append(f"usemtl {material}\n")
    one = faces + 1  # OBJ indices start at 1
    if normals is not None:
        parts.append(_lines("vn %.6g %.6g %.6g\n", normals))
        parts.append(_lines("f %d//%d %d//%d %d//%d\n", np.repeat(one, 2, axis=1)))
    else:
        parts.append(_lines("f %d %d %d\n", one))
    return "".join(parts)


def _lines(fmt: str, rows: np.ndarray) -> str:
    """``fmt`` applied to every row (one %-format over all rows: fast)."""
    return (fmt * len(rows)) % tuple(rows.ravel().tolist())


def write_ply(mesh: Any, path: str | Path) -> Path:
    data = ply_bytes(mesh)
    write_atomic(path, lambda fh: fh.write(data))
    return Path(path)


def write_obj(mesh: Any, path: str | Path, material: str | None = None) -> Path:
    text = obj_text(mesh, material=material)
    write_atomic(path, lambda fh: fh.write(text), binary=False)
    return Path(path)


SNOW_MATERIAL = "snow"  # the snow sequence's OBJ material (DIR/obj/snow.mtl)


def write_snow_mtl(folder: str | Path) -> Path:
    """``snow.mtl`` in ``folder``: the snow surface's look, as the USD export's
    snow material (diffuse ``io.usd.SNOW_RGB``, a little sheen)."""
    from snowslide.io.usd import SNOW_RGB

    r, g, b = SNOW_RGB
    text = (
        "# snowslide snow material (as the USD export's)\n"
        f"newmtl {SNOW_MATERIAL}\nKd {r:.4f} {g:.4f} {b:.4f}\n"
        "Ks 0.0400 0.0400 0.0400\nNs 20\nd 1\nillum 2\n"
    )
    path = Path(folder) / f"{SNOW_MATERIAL}.mtl"
    write_atomic(path, lambda fh: fh.write(text), binary=False)
    return path


class MeshSequenceWriter:
    """Streams surface meshes to ``DIR/<fmt>/snow_NNNN.<fmt>`` (1-based, 4 digits)."""

    needs_mesh = True

    def __init__(
        self, run_dir: str | Path, fmt: str, fps: float, roof: Any = None
    ) -> None:
        """roof : the run's ``io.roof_mesh.RoofMesh``, written as
        ``DIR/roof/roof.<fmt>`` on close (None: no roof file)"""
        self.roof, self.run_dir = roof, Path(run_dir)
        if fmt not in FORMATS:
            raise ValueError(f"mesh format {fmt!r}: allowed {', '.join(FORMATS)}")
        self.fmt, self.fps = fmt, fps
        self.dir = Path(run_dir) / fmt
        self.dir.mkdir(parents=True, exist_ok=True)
        for old in self.dir.glob(f"{SEQUENCE_PREFIX}*.{fmt}"):
            old.unlink()  # a shorter re-export must not leave stale frames
        if fmt == "obj":  # the frames' faces take its snow material
            write_snow_mtl(self.dir)
        self.files: list[dict[str, Any]] = []

    def add(self, index: int, frame: dict[str, np.ndarray], mesh: Any) -> None:
        number = len(self.files) + 1
        name = sequence_name(number, self.fmt)
        if self.fmt == "ply":
            write_ply(mesh, self.dir / name)
        else:
            write_obj(mesh, self.dir / name, material=SNOW_MATERIAL)
        self.files.append(
            {"file": name, "number": number, "frame": index, "t": float(frame["t"])}
        )

    def close(self) -> list[Path]:
        path = self.dir / "sequence.json"
        info = {
            "pattern": f"{SEQUENCE_PREFIX}$F{SEQUENCE_PAD}.{self.fmt}",
            "first": 1,
            "last": len(self.files),
            "fps": self.fps,
            "units": "m",
            "up_axis": "Z",
            "files": self.files,
        }
        roof_files: list[Path] = []
        if self.roof is not None:
            from snowslide.io import roof_mesh

            folder = roof_mesh.roof_dir(self.run_dir)
            if self.fmt == "ply":
                roof_files = [roof_mesh.write_roof_ply(self.roof, folder / "roof.ply")]
            else:
                roof_files = roof_mesh.write_roof_obj(self.roof, folder / "roof.obj")
            info["roof"] = f"../{roof_mesh.ROOF_DIR}/{roof_files[0].name}"
        text = json.dumps(info, indent=1) + "\n"
        write_atomic(path, lambda fh: fh.write(text), binary=False)
        return [self.dir, path, *roof_files]
