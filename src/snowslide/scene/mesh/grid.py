"""A uniform grid over a roof mesh listing, per cell, the triangles near it.

The rule (and why it is enough): triangle t is listed in cell C when the
distance from C's centre to t is at most ``reach + (sqrt(3)/2) cell``. Any
point p of C is within (sqrt(3)/2) cell of the centre, so if t has a point q
with |p - q| <= reach, the centre is within reach + (sqrt(3)/2) cell of q,
and t is listed. The grid spans the mesh's bounding box grown by
max(1, ceil(reach / cell)) cells on every side, so a point outside the grid
has no triangle within ``reach``. Candidates are the cells of the triangle's
box grown by ``reach``; the distance test keeps a sloped triangle out of most
cells of its box.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from snowslide.scene.mesh.geometry import covers_from_above, point_triangle_d2

MAX_CELLS = 50_000_000  # the CSR pointer array alone is 8 bytes a cell


class TriangleGrid(NamedTuple):
    """CSR index of triangles per cell, cells in C order (ix, iy, iz).

    lo       : (3,)   float64 [m]  corner of cell (0, 0, 0)
    shape    : (3,)   int64        cells per axis
    cell_ptr : (C+1,) int64        cell c lists cell_tri[cell_ptr[c]:cell_ptr[c+1]]
    cell_tri : (M,)   int32        triangle indices, ascending within a cell
    """

    lo: NDArray[np.float64]
    shape: NDArray[np.int64]
    cell_ptr: NDArray[np.int64]
    cell_tri: NDArray[np.int32]


def triangle_grid(roof, cell: float, reach: float | None = None) -> TriangleGrid:
    """The grid of ``roof`` (anything with ``vertices`` and ``triangles``).

    cell  : float  cell edge [m], > 0
    reach : float  listed triangles include every one within ``reach`` [m] of
            any point of the cell; default cell / 2 (a contact grid of cell
            2 r_max with reach r_max)
    """
    return build_grid(roof.vertices, roof.triangles, cell, reach)


def grid_frame(vertices, cell: float, reach: float):
    """(lo (3,) [m], shape (3,) int64) of the grid over ``vertices``: their box
    grown by max(1, ceil(reach / cell)) cells on every side (module doc)."""
    v = np.asarray(vertices, dtype=np.float64)
    pad = max(1, math.ceil(reach / cell)) * cell
    lo = v.min(axis=0) - pad
    return lo, np.ceil((v.max(axis=0) + pad - lo) / cell).astype(np.int64)


def build_grid(vertices, triangles, cell: float, reach: float | None = None):
    """:func:`triangle_grid` of bare arrays (V, 3) [m] and (T, 3)."""
    if not (math.isfinite(cell) and cell > 0.0):
        raise ValueError(f"cell = {cell!r}: allowed a finite number > 0 [m]")
    reach = 0.5 * cell if reach is None else float(reach)
    if not (math.isfinite(reach) and reach >= 0.0):
        raise ValueError(f"reach = {reach!r}: allowed a finite number >= 0 [m]")
    v = np.asarray(vertices, dtype=np.float64)
    tri = np.asarray(triangles, dtype=np.int64)
    lo, shape = grid_frame(v, cell, reach)
    if float(np.prod(shape.astype(np.float64))) > MAX_CELLS:
        raise ValueError(
            f"cell = {cell!r} m: {int(np.prod(shape)):,} cells over the mesh, "
            f"at most {MAX_CELLS:,}; use a coarser cell"
        )
    limit = reach + 0.5 * math.sqrt(3.0) * cell
    cells, owners = [], []
    for t, (ia, ib, ic) in enumerate(tri):
        corners = v[[ia, ib, ic]]
        i0 = np.clip(np.floor((corners.min(0) - reach - lo) / cell), 0, shape - 1)
        i1 = np.clip(np.floor((corners.max(0) + reach - lo) / cell), 0, shape - 1)
        axes = [np.arange(i0[k], i1[k] + 1, dtype=np.int64) for k in range(3)]
        ix, iy, iz = (a.ravel() for a in np.meshgrid(*axes, indexing="ij"))
        centre = lo + (np.stack([ix, iy, iz], axis=1) + 0.5) * cell
        n = len(centre)
        d2, _ = point_triangle_d2(
            centre,
            np.broadcast_to(corners[0], (n, 3)),
            np.broadcast_to(corners[1], (n, 3)),
            np.broadcast_to(corners[2], (n, 3)),
        )
        near = d2 <= limit * limit
        cells.append((ix[near] * shape[1] + iy[near]) * shape[2] + iz[near])
        owners.append(np.full(int(near.sum()), t, dtype=np.int32))
    flat = np.concatenate(cells) if cells else np.zeros(0, np.int64)
    who = np.concatenate(owners) if owners else np.zeros(0, np.int32)
    order = np.lexsort((who, flat))
    counts = np.bincount(flat, minlength=int(np.prod(shape)))
    ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return TriangleGrid(lo=lo, shape=shape, cell_ptr=ptr, cell_tri=who[order])


def cell_of(grid: TriangleGrid, cell: float, points: NDArray[np.float64]):
    """Linear cell index of each point (M,) int64, -1 outside the grid."""
    idx = np.floor((np.asarray(points) - grid.lo) / cell).astype(np.int64)
    inside = np.all((idx >= 0) & (idx < grid.shape), axis=1)
    lin = (idx[:, 0] * grid.shape[1] + idx[:, 1]) * grid.shape[2] + idx[:, 2]
    return np.where(inside, lin, -1)


def candidate_pairs(grid: TriangleGrid, cell: float, points: NDArray[np.float64]):
    """(point index, triangle index) of every triangle listed in each point's cell."""
    c = cell_of(grid, cell, points)
    ok = np.flatnonzero(c >= 0)
    start = grid.cell_ptr[c[ok]]
    count = grid.cell_ptr[c[ok] + 1] - start
    pi = np.repeat(ok, count)
    offset = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return pi, grid.cell_tri[np.repeat(start, count) + offset].astype(np.int64)


def blocked_from_above(vertices, triangles, tri_facet, points, point_facet, cell):
    """Whether a triangle of another facet lies straight above each point.

    points (M, 3) [m] with the facet (M,) each belongs to (its own triangles
    never count). An xy index: the grid of the mesh squashed onto one level,
    so each point meets only the triangles over its own column of cells.
    """
    v = np.asarray(vertices, dtype=np.float64)
    flat = v.copy()
    level = float(v[:, 2].min())
    flat[:, 2] = level
    grid = build_grid(flat, triangles, cell, reach=0.0)
    probe = np.array(points, dtype=np.float64)
    probe[:, 2] = level
    pi, ti = candidate_pairs(grid, cell, probe)
    other = tri_facet[ti] != point_facet[pi]
    pi, ti = pi[other], ti[other]
    c = v[triangles[ti]]
    eps = 1e-9 * max(1.0, float(np.abs(v).max()))
    hit = covers_from_above(points[pi], c[:, 0], c[:, 1], c[:, 2], eps)
    blocked = np.zeros(len(points), dtype=np.bool_)
    blocked[pi[hit]] = True
    return blocked
