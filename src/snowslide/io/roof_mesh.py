"""The roof (a mesh roof: the whole house) as a triangle mesh for the exports.

The snow's exports are in the run's world frame (DESIGN §1: metres, z up);
so is the roof here, straight from the run's ``geometry.npz``, so the two
line up in ParaView, Blender and Houdini:

All roof files are in ``DIR/roof/`` (apart from the frame sequences, whose
folders hold nothing but the sequence):

- ``DIR/roof/roof.vtu``: triangles with cell data ``group`` (surface index),
  ``face`` (flat face), ``material`` (index into the sorted material names)
  and ``is_roof`` (UInt8: holds snow);
- ``/Run/House/Roof`` and ``/Run/House/Walls`` in ``snow.usdc`` (io.usd);
- ``DIR/roof/roof.ply``: float32 positions, face properties ``group``,
  ``face``, ``is_roof`` (trimesh's writer);
- ``DIR/roof/roof.obj`` + ``roof.mtl``: one ``g`` (surface name) and
  ``usemtl`` (its material) per surface; each material's ``Kd`` is its look's
  linear RGB (snowslide.roof.looks; Blender's importer reads Kd as linear).

A built-in roof exports its faces, two triangles each (eave left, eave right,
ridge right / eave left, ridge right, ridge left), one surface per face. Every
triangle is wound to face along its face's normal (:func:`outward`): a roof
face's front is its snow side, a wall's the outside of the house.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from snowslide.io.frames import write_atomic
from snowslide.roof.faces import RoofGeometry

WELD = 1e-9  # [m] corners closer than this are one vertex
ROOF_DIR = "roof"


def roof_dir(run_dir: str | Path) -> Path:
    """``DIR/roof/``, made if missing."""
    path = Path(run_dir) / ROOF_DIR
    path.mkdir(parents=True, exist_ok=True)
    return path


@dataclass(frozen=True)
class RoofMesh:
    """vertices (V, 3) float64 [m]; faces (T, 3) int64; per triangle:
    group, face (T,) int64, is_roof (T,) bool; groups, materials (G,) names
    of the surfaces."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    group: NDArray[np.int64]
    face: NDArray[np.int64]
    is_roof: NDArray[np.bool_]
    groups: tuple[str, ...]
    materials: tuple[str, ...]

    def material_index(self) -> tuple[NDArray[np.int64], tuple[str, ...]]:
        """(T,) index of each triangle's material into the sorted names."""
        names = tuple(sorted(set(self.materials)))
        of_group = np.array([names.index(m) for m in self.materials], dtype=np.int64)
        return of_group[self.group], names


def welded(roof: RoofGeometry) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """(V, 3) distinct corners [m] and (T, 3) vertex indices of a mesh roof's
    triangles; corners within :data:`WELD` are one vertex."""
    corners = roof.tri.reshape(-1, 3)
    key = np.round(corners / WELD).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    return corners[first], inverse.reshape(-1, 3).astype(np.int64)


def outward(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], normal: NDArray[np.float64]
) -> NDArray[np.int64]:
    """``faces`` (T, 3) with each triangle wound (right-handed) to face along
    its face's ``normal`` (T, 3): out of the snow side of a roof face, out of
    the house for a wall, as renderers and Blender take a face's front."""
    v = vertices[faces]
    wound = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    flip = np.einsum("tk,tk->t", wound, normal) < 0.0
    out = faces.copy()
    out[flip] = out[flip][:, [0, 2, 1]]
    return out


def roof_mesh(roof: RoofGeometry) -> RoofMesh:
    """The triangles of a run's roof (see the module docstring)."""
    if roof.is_mesh:
        vertices, faces = welded(roof)
        face = np.asarray(roof.tri_face, dtype=np.int64)
    else:
        vertices = np.concatenate([roof.corners(f) for f in range(roof.n_faces)])
        base = 4 * np.arange(roof.n_faces)[:, None, None]
        faces = (base + np.array([[0, 1, 2], [0, 2, 3]])).reshape(-1, 3)
        face = np.repeat(np.arange(roof.n_faces, dtype=np.int64), 2)
    faces = outward(vertices, faces, np.asarray(roof.normal)[face])
    return RoofMesh(
        vertices=np.ascontiguousarray(vertices, dtype=np.float64),
        faces=faces.astype(np.int64),
        group=np.asarray(roof.face_group, dtype=np.int64)[face],
        face=face,
        is_roof=np.asarray(roof.face_is_roof, dtype=np.bool_)[face],
        groups=tuple(str(g) for g in roof.groups),
        materials=tuple(str(m) for m in roof.group_material),
    )


def write_roof_ply(mesh: RoofMesh, path: str | Path) -> Path:
    import trimesh

    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    tm.face_attributes["group"] = mesh.group.astype(np.int32)
    tm.face_attributes["face"] = mesh.face.astype(np.int32)
    tm.face_attributes["is_roof"] = mesh.is_roof.astype(np.uint8)
    data = trimesh.exchange.ply.export_ply(tm, encoding="binary")
    write_atomic(path, lambda fh: fh.write(data))
    return Path(path)


def write_roof_obj(mesh: RoofMesh, path: str | Path) -> list[Path]:
    """``roof.obj`` and its ``roof.mtl`` (same folder and stem)."""
    from snowslide.roof.looks import RGB, WALL, material_look

    path = Path(path)
    mtl = path.with_suffix(".mtl")
    lines = [
        "# snowslide roof: the run's geometry, metres, z up",
        f"mtllib {mtl.name}",
        "o roof",
    ]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.vertices]
    used: dict[str, str] = {}  # material -> look
    for g, (group, material) in enumerate(zip(mesh.groups, mesh.materials,
                                              strict=True)):  # fmt: skip
        tris = mesh.faces[mesh.group == g] + 1  # OBJ indices start at 1
        if not len(tris):
            continue
        # a material on no face that holds snow is a wall's (looks.WALL)
        roofed = bool(mesh.is_roof[mesh.group == g].any())
        if roofed or material not in used:
            used[material] = material_look(material) if roofed else WALL
        lines += [f"g {group}", f"usemtl {material}"]
        lines += [f"f {a} {b} {c}" for a, b, c in tris]
    text = "\n".join(lines) + "\n"
    materials = []
    for material, look in used.items():
        r, g_, b = RGB[look]
        materials += [f"newmtl {material}", f"Kd {r:.4f} {g_:.4f} {b:.4f}", ""]
    mtl_text = "# snowslide roof materials (looks: snowslide.roof.looks)\n" + "\n".join(
        materials
    )
    write_atomic(path, lambda fh: fh.write(text), binary=False)
    write_atomic(mtl, lambda fh: fh.write(mtl_text), binary=False)
    return [path, mtl]
