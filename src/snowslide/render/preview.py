"""Quick preview frames without POV-Ray: a painter's-algorithm rasteriser in
matplotlib (Agg) through the same :class:`Camera` as the POV-Ray scenes, so a
preview frames the scene exactly as the final render does.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from snowslide.io.frames import write_atomic
from snowslide.render.camera import Camera
from snowslide.render.house import body_box, builtin_look
from snowslide.roof.faces import RoofGeometry
from snowslide.roof.looks import RGB
from snowslide.surface import Mesh

SUN = np.array([14.0, 18.0, 22.0]) / np.linalg.norm([14.0, 18.0, 22.0])
# linear colours, as in the POV-Ray scene; displayed through the sRGB gamma
SKY_TOP, SKY_LOW = (0.3, 0.47, 0.8), (0.7, 0.78, 0.88)
SNOW = (0.94, 0.96, 1.0)
WALL, GROUND = (0.48, 0.31, 0.19), (0.28, 0.27, 0.25)
GAMMA = 1.0 / 2.2
PIECE = 0.6  # [m] longest edge of a mesh house's pieces in the preview


def _roof_z(roof: RoofGeometry, x: float, y: float) -> float:
    """Height [m] of the lowest roof plane above the point (x, y)."""
    z = np.inf
    for f in roof.roof_faces:
        n, o = roof.normal[f], roof.origin[f]
        z = min(z, o[2] - (n[0] * (x - o[0]) + n[1] * (y - o[1])) / n[2])
    return float(z)


def static_polygons(roof: RoofGeometry) -> list[tuple[NDArray, tuple]]:
    """(polygon (4, 3) [m], base colour) of the house walls and the roof faces;
    walls are quads whose tops follow the roof (a gable end as two quads).
    A mesh roof: its triangles (the whole house) in their looks' colours
    (snowslide.roof.looks), cut to pieces of at most :data:`PIECE` so that the
    painter's sort by depth holds near the snow, each as a quad whose last
    corner repeats the third."""
    if roof.is_mesh:
        from snowslide.roof.looks import triangle_looks

        tri, looks = _pieces(roof.tri, triangle_looks(roof))
        quads = np.concatenate([tri, tri[:, 2:]], axis=1)
        return [(q, RGB[look]) for q, look in zip(quads, looks, strict=True)]
    lo, hi = body_box(roof)  # the walls the snow meets, as POV-Ray draws them
    x0, x1, y0, y1 = lo[0], hi[0], lo[1], hi[1]
    ys = [y0, y1]
    ridge_y = float(roof.origin[0, 1] + roof.length[0] * roof.up[0, 1])
    if roof.is_gable and y0 < ridge_y < y1:
        ys = [y0, ridge_y, y1]
    polys: list[tuple[NDArray, tuple]] = []
    for x in (x0, x1):  # side walls, in strips between the sample points
        for ya, yb in zip(ys[:-1], ys[1:], strict=True):
            quad = [(x, ya, 0), (x, yb, 0), (x, yb, _roof_z(roof, x, yb)),
                    (x, ya, _roof_z(roof, x, ya))]  # fmt: skip
            polys.append((np.array(quad, dtype=np.float64), WALL))
    for y in (y0, y1):  # front and back walls
        z = _roof_z(roof, 0.0, y)
        quad = [(x0, y, 0), (x1, y, 0), (x1, y, z), (x0, y, z)]
        polys.append((np.array(quad, dtype=np.float64), WALL))
    for f in roof.roof_faces:
        o, a, b = roof.origin[f], roof.across[f], roof.up[f]
        w, length = roof.width[f], roof.length[f]
        quad = np.array([o, o + w * a, o + w * a + length * b, o + length * b])
        polys.append((quad, RGB[builtin_look(roof, int(f))]))
    return polys


def _pieces(tri: NDArray, looks: NDArray, levels: int = 5):
    """Triangles (T, 3, 3) split in four at their edge midpoints, up to
    ``levels`` times, until every edge is at most :data:`PIECE` [m]."""
    for _ in range(levels):
        edge = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
        big = edge > PIECE
        if not big.any():
            break
        a, b, c = tri[big, 0], tri[big, 1], tri[big, 2]
        ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
        split = np.concatenate(
            [
                np.stack(t, axis=1)
                for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))
            ]
        )
        tri = np.concatenate([tri[~big], split])  # fmt: skip
        looks = np.concatenate([looks[~big], np.tile(looks[big], 4)])
    return tri, looks


def render_preview(
    mesh: Mesh,
    roof: RoofGeometry,
    camera: Camera,
    path: str | Path,
    width: int,
    height: int,
    vertex_rgb: NDArray[np.float64] | None = None,
) -> Path:
    """Write a shaded preview PNG of the snow mesh on its roof.

    vertex_rgb : (V, 3) linear RGB of the snow at each vertex (--color); each
                 triangle takes its corners' mean. None: white snow
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width / 100.0, height / 100.0), dpi=100)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.axis("off")
    sky = np.linspace(0.0, 1.0, 64)[:, None, None]
    gradient = ((1 - sky) * np.array(SKY_TOP) + sky * np.array(SKY_LOW)) ** GAMMA
    ax.imshow(gradient, extent=(0, width, height, 0), aspect="auto", zorder=0)
    ground = _ground_polygon(camera, width, height)
    if ground is not None:
        ax.fill(
            ground[:, 0], ground[:, 1], color=np.array(GROUND) ** GAMMA, zorder=1, lw=0
        )

    polys = static_polygons(roof)
    quads = np.array([p for p, _ in polys])  # (Q, 4, 3)
    tris = mesh.vertices[mesh.faces] if len(mesh.faces) else np.zeros((0, 3, 3))
    quad_n = np.cross(quads[:, 1] - quads[:, 0], quads[:, 2] - quads[:, 0])
    to_eye = np.asarray(camera.location) - quads.mean(axis=1)
    quad_n *= np.sign(np.einsum("ij,ij->i", quad_n, to_eye))[:, None]  # lit side
    tri_n = mesh.normals[mesh.faces].mean(axis=1) if len(tris) else np.zeros((0, 3))
    normals = np.concatenate([quad_n, tri_n])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    snow = (
        np.array([SNOW] * len(tris)).reshape(-1, 3)
        if vertex_rgb is None
        else np.asarray(vertex_rgb)[mesh.faces].mean(axis=1).reshape(-1, 3)
    )
    base = np.concatenate([np.array([c for _, c in polys]).reshape(-1, 3), snow])
    shade = 0.4 + 0.6 * np.clip(normals @ SUN, 0.0, 1.0)
    pq, dq = camera.project(quads.reshape(-1, 3), width, height)
    pt, dt = camera.project(tris.reshape(-1, 3), width, height)
    shapes = list(pq.reshape(-1, 4, 2)) + list(pt.reshape(-1, 3, 2))
    depth = np.concatenate(
        [dq.reshape(-1, 4).min(axis=1), dt.reshape(-1, 3).min(axis=1)]
    )
    far = np.concatenate(
        [dq.reshape(-1, 4).mean(axis=1), dt.reshape(-1, 3).mean(axis=1)]
    )
    order = np.argsort(-far)
    order = order[depth[order] > 0.05]
    collection = PolyCollection(
        [shapes[i] for i in order],
        facecolors=np.clip(base[order] * shade[order, None], 0.0, 1.0) ** GAMMA,
        edgecolors="none",
        antialiaseds=False,
        zorder=2,
    )
    ax.add_collection(collection)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    write_atomic(path, lambda fh: fh.write(buf.getvalue()))
    return Path(path)


def _ground_polygon(camera: Camera, width: int, height: int) -> NDArray | None:
    """Pixels below the horizon, as a polygon (None if the ground is out of view)."""
    forward, _, _ = camera.basis()
    far = 500.0
    flat = np.array([forward[0], forward[1], 0.0])
    flat /= max(np.linalg.norm(flat), 1e-12)
    side = np.cross(flat, [0.0, 0.0, 1.0])
    centre = np.array(camera.location) * [1.0, 1.0, 0.0] + far * flat
    horizon = [centre - far * side, centre + far * side]
    pix, depth = camera.project(np.array(horizon), width, height)
    if np.any(depth <= 0.0):
        return None
    row = float(np.clip(pix[:, 1].mean(), -1.0, height + 1.0))
    return np.array([[0, row], [width, row], [width, height + 1], [0, height + 1]])
