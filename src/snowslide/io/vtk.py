"""VTK XML export for ParaView: particles, bonds and surface meshes over time.

Written by hand (no VTK or meshio needed at run time) as VTK XML
UnstructuredGrid files with inline base64 binary arrays (header and data
encoded apart, the layout meshio writes; ParaView, VTK and meshio read it --
meshio 5.3 misreads some raw-appended files, and Blender's Sequence Loader
reads VTU through meshio), zlib-compressed:

- ``DIR/vtk/particles_NNNNN.vtu``: one vertex cell per particle and one line
  cell per intact bond; point data ``velocity, omega, radius, mass, density,
  moisture, fragment, on_roof`` (``on_roof`` as UInt8: VTK has no booleans).
- ``DIR/vtk/snow_NNNNN.vtu``: the snow surface, triangles with ``Normals``
  (float32, like the PLY and USD exports).
- ``DIR/snow.pvd``: the time series (timestep = frame ``t`` [s]); part 0 is
  the particles, part 1 the surface. ``DIR/vtk/particles.pvd`` and
  ``DIR/vtk/surface.pvd`` hold each part alone (Glyph filters want only the
  particles).
- ``DIR/roof/roof.vtu``: the roof, once (``io.roof_mesh``): open it next to
  ``snow.pvd``; same world frame.

``NNNNN`` is the run's frame number (``frames/frame_NNNNN.npz``).
"""

from __future__ import annotations

import base64
import zlib
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from snowslide.io.frames import write_atomic
from snowslide.io.roof_mesh import RoofMesh, roof_dir

VTK_VERTEX, VTK_LINE, VTK_TRIANGLE = 1, 3, 5

_VTK_TYPES = {
    np.dtype(np.float64): "Float64",
    np.dtype(np.float32): "Float32",
    np.dtype(np.int64): "Int64",
    np.dtype(np.int32): "Int32",
    np.dtype(np.uint8): "UInt8",
    np.dtype(np.int8): "Int8",
}

# frame key -> VTU point-data name (frame keys missing from a frame are skipped)
POINT_DATA = {
    "v": "velocity",
    "omega": "omega",
    "radius": "radius",
    "mass": "mass",
    "density": "density",
    "moisture": "moisture",
    "fragment": "fragment",
    "on_roof": "on_roof",
}


def vtu_bytes(
    points: NDArray[np.floating],
    cells: list[tuple[int, NDArray[np.integer]]],
    point_data: dict[str, NDArray[Any]] | None = None,
    field_data: dict[str, NDArray[Any]] | None = None,
    active: dict[str, str] | None = None,
    compress: bool = True,
    cell_data: dict[str, NDArray[Any]] | None = None,
) -> bytes:
    """One VTK XML UnstructuredGrid file as bytes (inline base64 binary).

    points     : (N, 3) float64 or float32 [m], written in that precision
    cells      : [(vtk_cell_type, (M, k) int connectivity), ...]
    point_data : name -> (N,) or (N, c) array; bools are written as UInt8
    field_data : name -> small array (e.g. ``TimeValue``)
    active     : VTK attribute -> point-data name, e.g. ``{"Normals": "Normals"}``
    cell_data  : name -> (C,) or (C, c) array, one row per cell in ``cells`` order
    compress   : zlib (level 1, 64 KiB blocks): about 2x smaller for meshes
    """
    points = np.asarray(points)
    if points.dtype not in (np.float32, np.float64):
        points = points.astype(np.float64)
    points = points.reshape(-1, 3)
    n = len(points)
    conn = [np.asarray(c) for _, c in cells]
    conn = [c[:, None] if c.ndim == 1 else c for c in conn]
    sizes = [np.full(len(c), c.shape[1], dtype=np.int64) for c in conn]
    offsets = np.cumsum(np.concatenate(sizes or [np.zeros(0, np.int64)]))
    last = int(offsets[-1]) if len(offsets) else 0
    index = np.int32 if max(n, last) < 2**31 else np.int64
    connectivity = np.concatenate(
        [c.ravel().astype(index) for c in conn] or [np.zeros(0, index)]
    )
    types = np.concatenate(
        [
            np.full(len(c), kind, dtype=np.uint8)
            for (kind, _), c in zip(cells, conn, strict=True)
        ]
        or [np.zeros(0, np.uint8)]
    )

    def array(arr: NDArray[Any], name: str, extra: str = "") -> str:
        arr = np.asarray(arr)
        if arr.dtype == np.bool_:
            arr = arr.astype(np.uint8)
        kind = _VTK_TYPES[arr.dtype.newbyteorder("=")]
        comps = 1 if arr.ndim <= 1 else int(np.prod(arr.shape[1:]))
        data = np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<")).tobytes()
        if comps != 1:
            extra += f' NumberOfComponents="{comps}"'
        return (
            f'<DataArray type="{kind}" Name={quoteattr(name)}{extra} '
            f'format="binary">{_encode(data, compress)}</DataArray>'
        )

    xml = [
        '<?xml version="1.0"?>',
        '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt64"'
        + (' compressor="vtkZLibDataCompressor">' if compress else ">"),
        "<UnstructuredGrid>",
    ]
    if field_data:
        xml.append("<FieldData>")
        for name, arr in field_data.items():
            arr = np.atleast_1d(np.asarray(arr))
            xml.append(array(arr, name, f' NumberOfTuples="{len(arr)}"'))
        xml.append("</FieldData>")
    xml.append(f'<Piece NumberOfPoints="{n}" NumberOfCells="{len(types)}">')
    marks = "".join(f" {k}={quoteattr(v)}" for k, v in (active or {}).items())
    xml.append(f"<PointData{marks}>")
    for name, arr in (point_data or {}).items():
        xml.append(array(arr, name))
    xml.append("</PointData>")
    if cell_data:
        xml.append("<CellData>")
        for name, arr in cell_data.items():
            if len(arr) != len(types):
                raise ValueError(
                    f"cell data {name!r}: {len(arr)} rows, {len(types)} cells"
                )
            xml.append(array(arr, name))
        xml.append("</CellData>")
    xml += ["<Points>", array(points, "Points"), "</Points>"]
    xml += [
        "<Cells>",
        array(connectivity, "connectivity"),
        array(offsets.astype(index), "offsets"),
        array(types, "types"),
        "</Cells>",
        "</Piece>",
        "</UnstructuredGrid>",
        "</VTKFile>",
        "",
    ]
    return "\n".join(xml).encode("ascii")


_BLOCK = 1 << 16  # [bytes] uncompressed zlib block


def _encode(data: bytes, compress: bool) -> str:
    """A binary DataArray's text: base64(UInt64 header) + base64(data).

    Header and data are encoded apart, the layout meshio writes and VTK reads.
    Compressed: header = [#blocks, block size, last block size, compressed
    sizes...] (VTK's vtkZLibDataCompressor layout).
    """
    if not compress:
        header = np.array([len(data)], dtype="<u8")
        body = data
    else:
        chunks = [
            zlib.compress(data[i : i + _BLOCK], 1) for i in range(0, len(data), _BLOCK)
        ]
        last = len(data) - (len(chunks) - 1) * _BLOCK if chunks else 0
        header = np.array([len(chunks), _BLOCK, last, *map(len, chunks)], dtype="<u8")
        body = b"".join(chunks)
    return (base64.b64encode(header.tobytes()) + base64.b64encode(body)).decode()


def particles_vtu(
    frame: dict[str, NDArray[Any]],
    bond_i: NDArray[np.integer] | None = None,
    bond_j: NDArray[np.integer] | None = None,
) -> bytes:
    """The particles of one frame, with its intact bonds as line cells."""
    x = np.asarray(frame["x"], dtype=np.float64)
    n = len(x)
    cells: list[tuple[int, NDArray[np.int64]]] = [
        (VTK_VERTEX, np.arange(n, dtype=np.int64)[:, None])
    ]
    if bond_i is not None and bond_j is not None and len(bond_i):
        intact = np.asarray(frame.get("intact", np.ones(len(bond_i), dtype=bool)))
        lines = np.stack([bond_i[intact], bond_j[intact]], axis=1)
        cells.append((VTK_LINE, lines.astype(np.int64)))
    data = {name: frame[key] for key, name in POINT_DATA.items() if key in frame}
    active = {"Vectors": "velocity"} if "velocity" in data else None
    return vtu_bytes(x, cells, data, {"TimeValue": np.float64(frame["t"])}, active)


def surface_vtu(mesh: Any, t: float) -> bytes:
    """A triangle mesh (``vertices (V,3)``, ``faces (F,3)``, ``normals (V,3)``).

    Positions and normals in float32 (as in PLY and USD): meshes are large.
    """
    vertices = np.asarray(mesh.vertices, dtype=np.float32).reshape(-1, 3)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    data = {}
    normals = getattr(mesh, "normals", None)
    if normals is not None and len(normals) == len(vertices):
        data["Normals"] = np.asarray(normals, dtype=np.float32)
    active = {"Normals": "Normals"} if data else None
    return vtu_bytes(
        vertices, [(VTK_TRIANGLE, faces)], data, {"TimeValue": np.float64(t)}, active
    )


def pvd_text(entries: list[tuple[float, int, str, str]]) -> str:
    """A ParaView collection: ``(timestep [s], part, file, name)`` per dataset."""
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "<Collection>",
    ]
    for t, part, file, name in entries:
        lines.append(
            f'<DataSet timestep="{t!r}" group="" part="{part}" '
            f"name={quoteattr(name)} file={quoteattr(file)}/>"
        )
    lines += ["</Collection>", "</VTKFile>", ""]
    return "\n".join(lines)


class VtkWriter:
    """Streams frames to ``DIR/vtk/`` and writes the ``.pvd`` files on close."""

    needs_mesh = True

    def __init__(
        self,
        run_dir: str | Path,
        bond_i: NDArray[np.integer] | None = None,
        bond_j: NDArray[np.integer] | None = None,
        roof: Any = None,
    ) -> None:
        """roof : the run's ``io.roof_mesh.RoofMesh`` (None: no roof file)"""
        self.run_dir = Path(run_dir)
        self.roof = roof
        self.dir = self.run_dir / "vtk"
        self.dir.mkdir(parents=True, exist_ok=True)
        for old in [*self.dir.glob("particles_*.vtu"), *self.dir.glob("snow_*.vtu")]:
            old.unlink()
        self.bond_i, self.bond_j = bond_i, bond_j
        self.particles: list[tuple[float, str]] = []
        self.surfaces: list[tuple[float, str]] = []

    def add(self, index: int, frame: dict[str, NDArray[Any]], mesh: Any) -> None:
        t = float(frame["t"])
        name = f"particles_{index:05d}.vtu"
        data = particles_vtu(frame, self.bond_i, self.bond_j)
        write_atomic(self.dir / name, lambda fh: fh.write(data))
        self.particles.append((t, name))
        if mesh is not None:
            name = f"snow_{index:05d}.vtu"
            data = surface_vtu(mesh, t)
            write_atomic(self.dir / name, lambda fh: fh.write(data))
            self.surfaces.append((t, name))

    def close(self) -> list[Path]:
        both = [(t, 0, f"vtk/{f}", "particles") for t, f in self.particles]
        both += [(t, 1, f"vtk/{f}", "surface") for t, f in self.surfaces]
        both.sort(key=lambda e: (e[0], e[1]))
        outputs = {
            self.run_dir / "snow.pvd": both,
            self.dir / "particles.pvd": [
                (t, 0, f, "particles") for t, f in self.particles
            ],
        }
        if self.surfaces:
            outputs[self.dir / "surface.pvd"] = [
                (t, 0, f, "surface") for t, f in self.surfaces
            ]
        for path, entries in outputs.items():
            text = pvd_text(entries)
            write_atomic(path, lambda fh, s=text: fh.write(s), binary=False)
        written = list(outputs)
        if self.roof is not None:
            path = roof_dir(self.run_dir) / "roof.vtu"
            written.append(write_roof_vtu(self.roof, path))
        return written


def write_roof_vtu(mesh: RoofMesh, path: str | Path) -> Path:
    """The roof mesh as a VTU of triangles, with each triangle's surface
    (group), face, material index and whether it holds snow."""
    material, _ = mesh.material_index()
    cells = {
        "group": mesh.group.astype(np.int32),
        "face": mesh.face.astype(np.int32),
        "material": material.astype(np.int32),
        "is_roof": mesh.is_roof.astype(np.uint8),
    }
    data = vtu_bytes(mesh.vertices, [(VTK_TRIANGLE, mesh.faces)], cell_data=cells)
    write_atomic(path, lambda fh: fh.write(data))
    return Path(path)
