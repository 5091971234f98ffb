"""Reading roof meshes: OBJ, STL and PLY into named triangle groups (DESIGN §11).

OBJ is read here, line by line: its ``g``/``o`` names and ``usemtl`` material
names are what the roof's surfaces are called, and trimesh keeps material
names only when the ``.mtl`` file is present (it names the pieces after the
object otherwise). STL and PLY go through trimesh: one group per STL
``solid`` (or per file) and one per PLY file. Every problem is a
:class:`MeshError` of one line naming the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from snowslide.config import ScenarioError
from snowslide.scene.mesh.geometry import triangle_normals

FORMATS = (".obj", ".stl", ".ply")
WELD_REL = 1e-6  # vertices closer than this x the mesh's diagonal are one vertex
DEGENERATE_REL = 1e-12  # triangles of area below this x diagonal^2 are dropped


class MeshError(ScenarioError):
    """A roof mesh that cannot be used; the message is one line naming the file."""


@dataclass(slots=True, frozen=True)
class RawMesh:
    """Welded triangles in the world frame (SI, z up), grouped into surfaces.

    vertices       : (V, 3) float64 [m]
    triangles      : (T, 3) int64   vertex indices
    tri_group      : (T,)   int32   index into ``groups``
    groups         : surface names, from OBJ g/o (else usemtl), STL solids, files
    group_material : material name of each surface (OBJ usemtl, else its name)
    source         : the file, as given (for messages)
    """

    vertices: NDArray[np.float64]
    triangles: NDArray[np.int64]
    tri_group: NDArray[np.int32]
    groups: tuple[str, ...]
    group_material: tuple[str, ...]
    source: str


def _one_line(text: object) -> str:
    return " ".join(str(text).split())[:200]


def _read_obj(path: Path) -> tuple[list, list, list[tuple[str, str]]]:
    """Vertices, fan-triangulated faces and each face's (surface, material).

    Polygons are fanned from their first corner (exporters write convex
    faces); ``v`` extra values (w, colours) and ``vt``/``vn``/``l`` are ignored.
    """
    verts: list[tuple[float, float, float]] = []
    faces: list[tuple[int, int, int]] = []
    keys: list[tuple[str, str]] = []
    obj = group = material = None
    text = path.read_text(encoding="utf-8", errors="replace")
    for lineno, raw in enumerate(text.splitlines(), 1):
        parts = raw.split("#", 1)[0].split()
        if not parts:
            continue
        tag, rest = parts[0], parts[1:]
        if tag == "v":
            try:
                verts.append((float(rest[0]), float(rest[1]), float(rest[2])))
            except (ValueError, IndexError):
                raise MeshError(
                    f"{path}: line {lineno}: cannot read vertex {raw.strip()!r}"
                ) from None
        elif tag == "f":
            idx = []
            for tok in rest:
                try:
                    k = int(tok.split("/")[0])
                except ValueError:
                    raise MeshError(
                        f"{path}: line {lineno}: cannot read face {raw.strip()!r}"
                    ) from None
                k = k - 1 if k > 0 else len(verts) + k
                if not 0 <= k < len(verts):
                    raise MeshError(
                        f"{path}: line {lineno}: face refers to vertex {tok!r}, "
                        f"but {len(verts)} vertices are defined so far"
                    )
                idx.append(k)
            name = group or obj or material or path.stem
            for j in range(1, len(idx) - 1):
                faces.append((idx[0], idx[j], idx[j + 1]))
                keys.append((name, material or name))
        elif tag == "o":
            obj, group = (" ".join(rest) or None), None
        elif tag == "g":
            group = " ".join(rest) or None
        elif tag == "usemtl":
            material = " ".join(rest) or None
    return verts, faces, keys


def _check_binary_stl(path: Path) -> None:
    """A binary STL holds 84 + 50 n bytes for the n triangles its header declares."""
    with path.open("rb") as fh:
        head = fh.read(84)
    if head[:5].lower() == b"solid" or len(head) < 84:
        return  # ASCII (or too short to be binary): trimesh decides
    n = int.from_bytes(head[80:84], "little")
    size = path.stat().st_size
    if size != 84 + 50 * n:
        raise MeshError(
            f"{path}: cannot read as STL: a binary STL declaring {n} triangles "
            f"has {84 + 50 * n} bytes, this file {size}"
        )


def _read_trimesh(path: Path) -> tuple[list, list, list[tuple[str, str]]]:
    """STL/PLY through trimesh: a group per STL solid, else one per file."""
    import trimesh

    kind = path.suffix.lstrip(".").upper()
    if kind == "STL":
        _check_binary_stl(path)
    try:
        scene = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many kinds for a bad file
        raise MeshError(
            f"{path}: cannot read as {kind}: {type(exc).__name__}: {_one_line(exc)}"
        ) from None
    verts: list = []
    faces: list = []
    keys: list[tuple[str, str]] = []
    for name, geom in scene.geometry.items():
        tri = np.asarray(getattr(geom, "faces", np.zeros((0, 3))), dtype=np.int64)
        if tri.size == 0:
            continue
        label = path.stem if name in (path.name, path.stem) else str(name)
        base = len(verts)
        verts.extend(np.asarray(geom.vertices, dtype=np.float64).tolist())
        faces.extend((tri + base).tolist())
        keys.extend([(label, label)] * len(tri))
    return verts, faces, keys


def _surfaces(keys: list[tuple[str, str]]) -> tuple[NDArray[np.int32], tuple, tuple]:
    """Surface index per face; a name used with two materials splits by material."""
    order: dict[tuple[str, str], int] = {}
    for key in keys:
        order.setdefault(key, len(order))
    materials_of: dict[str, set[str]] = {}
    for name, mat in order:
        materials_of.setdefault(name, set()).add(mat)
    names = tuple(
        name if len(materials_of[name]) == 1 else f"{name}:{mat}" for name, mat in order
    )
    mats = tuple(mat for _, mat in order)
    index = np.array([order[k] for k in keys], dtype=np.int32)
    return index, names, mats


def _weld(vertices: NDArray[np.float64], tol: float) -> NDArray[np.int64]:
    """New index of each vertex: those within ``tol`` [m] become one, in file order."""
    n = len(vertices)
    pairs = cKDTree(vertices).query_pairs(tol, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    first = np.full(label.max() + 1, n, dtype=np.int64)
    np.minimum.at(first, label, np.arange(n))
    rank = np.empty_like(first)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    return rank[label]


def check_transform(source: str, scale: float, up: str) -> None:
    """One-line errors for ``roof.mesh_scale`` and ``roof.mesh_up``."""
    if isinstance(scale, bool) or not isinstance(scale, int | float):
        raise MeshError(f"{source}: roof.mesh_scale = {scale!r}: allowed a number > 0")
    if not (math.isfinite(scale) and 0.0 < scale <= 1.0e6):
        raise MeshError(
            f"{source}: roof.mesh_scale = {scale!r}: allowed 0 < scale <= 1e6 "
            "(metres per mesh unit)"
        )
    if up not in ("z", "y"):
        raise MeshError(f"{source}: roof.mesh_up = {up!r}: allowed 'z' or 'y'")


def z_up(vertices: NDArray[np.float64], up: str) -> NDArray[np.float64]:
    """World coordinates (z up) of mesh coordinates whose up axis is ``up``.

    A y-up file (glTF, Maya, Blender's OBJ default "Y up, -Z forward") turns
    by +90 degrees about x: (x, y, z) -> (x, -z, y), a rotation (det +1), so
    the winding and the handedness are kept and the file's y becomes height.
    """
    if up == "z":
        return vertices
    return np.stack([vertices[:, 0], -vertices[:, 2], vertices[:, 1]], axis=1)


def read_mesh(path: str | Path, scale: float = 1.0, up: str = "z") -> RawMesh:
    """Read, scale, turn to z up, weld and clean a roof mesh file."""
    path = Path(path)
    check_transform(str(path), scale, up)
    ext = path.suffix.lower()
    if ext not in FORMATS:
        raise MeshError(
            f"{path}: unknown mesh format {ext or '(no extension)'!r}; "
            f"allowed {', '.join(FORMATS)}"
        )
    if not path.exists():
        raise MeshError(f"{path}: no such file")
    if not path.is_file():
        raise MeshError(f"{path}: not a file")
    try:
        verts, faces, keys = _read_obj(path) if ext == ".obj" else _read_trimesh(path)
    except OSError as exc:
        raise MeshError(f"{path}: cannot read: {_one_line(exc.strerror)}") from None
    return clean_mesh(verts, faces, keys, str(path), scale, up)


def clean_mesh(verts, faces, keys, source: str, scale=1.0, up="z") -> RawMesh:
    """Checks, scaling, z-up turn, welding and degenerate-triangle removal."""
    if len(faces) == 0:
        raise MeshError(f"{source}: no triangles")
    v = np.asarray(verts, dtype=np.float64).reshape(-1, 3)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        raise MeshError(
            f"{source}: {int(bad.sum())} vertices are not finite (NaN or inf), "
            f"the first is vertex {int(np.argmax(bad)) + 1}"
        )
    tri = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    v = z_up(v * float(scale), up)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    new = _weld(v, max(WELD_REL * diag, 1e-12))
    first = np.full(int(new.max()) + 1, len(v), dtype=np.int64)
    np.minimum.at(first, new, np.arange(len(v)))
    welded = v[first]  # each cluster at its first vertex, in file order
    tri = new[tri]
    _, area = triangle_normals(welded, tri)
    distinct = (
        (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    )
    keep = distinct & (area > DEGENERATE_REL * diag * diag)
    if not keep.any():
        raise MeshError(
            f"{source}: all {len(tri)} triangles are degenerate (zero area)"
        )
    index, names, mats = _surfaces([k for k, ok in zip(keys, keep, strict=True) if ok])
    tri = tri[keep]
    used, tri = np.unique(tri, return_inverse=True)
    return RawMesh(
        vertices=np.ascontiguousarray(welded[used]),
        triangles=tri.reshape(-1, 3).astype(np.int64),
        tri_group=index,
        groups=names,
        group_material=mats,
        source=source,
    )
