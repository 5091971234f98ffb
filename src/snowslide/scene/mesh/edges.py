"""Boundary edges of roof facets: eaves, ridges, sides; open, joined or walled.

Each boundary edge of a facet (an edge used by one of its triangles only) has
an outward in-plane normal m (perpendicular to the edge, in the facet's plane,
pointing away from the facet). With d the facet's down-slope direction:

- **lower** when m . d >= ``LOWER_COS`` = 0.5 (m within 60 degrees of down-slope),
  **upper** when m . d <= -0.5, a **side** otherwise;
- split into pieces of at most ``EDGE_PIECE`` and each piece, by the triangles
  of other facets within ``EDGE_TOL`` of its midpoint, is **joined** (one of
  them belongs to another roof facet: a ridge, a valley, a kink; the snow goes
  on), **walled** (none is roof, and one has a corner above this facet's plane:
  a wall, cheek or parapet the snow leans on) or **open** (nothing, or only
  things below the plane: a wall or fascia under the eave).

An **eave** is a lower open piece: snow sliding past it leaves the roof. A
valley, a roof running into a wall or onto another roof is no eave. Ridge
edges are the upper pieces, whatever their kind. Consecutive pieces of one
edge with one kind are merged back into one segment.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from snowslide.scene.mesh.facets import edge_table
from snowslide.scene.mesh.geometry import point_triangle_d2
from snowslide.scene.mesh.grid import build_grid, candidate_pairs

LOWER_COS = 0.5  # cos 60 deg: lower/upper when m is within 60 deg of down/up-slope
EDGE_TOL = 1.0e-3  # [m] another facet this close to an edge touches it
EDGE_PIECE = 0.25  # [m] edges are classified in pieces at most this long
MAX_PIECES = 64  # per edge

OPEN, JOINED, WALLED = 0, 1, 2
LOWER, SIDE, UPPER = -1, 0, 1


def _boundary_sides(triangles, tri_facet):
    """(triangle, side k) of every facet boundary edge, sorted by facet."""
    side_edge, edges = edge_table(triangles)
    key = tri_facet[:, None].astype(np.int64) * len(edges) + side_edge
    _, inv, counts = np.unique(key.ravel(), return_inverse=True, return_counts=True)
    t, k = np.divmod(np.flatnonzero(counts[inv] == 1), 3)
    order = np.lexsort((k, t, tri_facet[t]))
    return t[order], k[order]


def _kinds(mid, facet_of, vertices, triangles, tri_facet, f_normal, f_point, is_roof):
    """OPEN / JOINED / WALLED of each piece midpoint (P, 3) of facet facet_of,
    and the facet across it (the nearest touching roof facet if joined, else
    the nearest touching facet; -1 for none)."""
    diag = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    cell = max(diag / 64.0, 0.05)
    grid = build_grid(vertices, triangles, cell, reach=EDGE_TOL)
    pi, ti = candidate_pairs(grid, cell, mid)
    other = tri_facet[ti] != facet_of[pi]
    pi, ti = pi[other], ti[other]
    corners = vertices[triangles[ti]]
    d2, _ = point_triangle_d2(mid[pi], corners[:, 0], corners[:, 1], corners[:, 2])
    near = d2 <= EDGE_TOL * EDGE_TOL
    pi, ti, corners, d2 = pi[near], ti[near], corners[near], d2[near]
    kind = np.full(len(mid), OPEN, dtype=np.int8)
    f = facet_of[pi]
    height = np.einsum("mkd,md->mk", corners - f_point[f][:, None, :], f_normal[f])
    rises = height.max(axis=1) > EDGE_TOL
    walled = np.zeros(len(mid), dtype=np.bool_)
    walled[pi[rises]] = True
    joined = np.zeros(len(mid), dtype=np.bool_)
    joined[pi[is_roof[tri_facet[ti]]]] = True
    kind[walled] = WALLED
    kind[joined] = JOINED
    # nearest first, roof facets first where the piece is joined
    rank = d2 - (joined[pi] & is_roof[tri_facet[ti]]) * 1.0e9
    order = np.lexsort((rank, pi))
    first = order[np.r_[True, pi[order][1:] != pi[order][:-1]]] if len(pi) else order
    across = np.full(len(mid), -1, dtype=np.int32)
    across[pi[first]] = tri_facet[ti[first]]
    return kind, across


def facet_boundaries(
    vertices, triangles, tri_facet, f_normal, f_down, f_point, is_roof
):
    """Boundary segments of every facet.

    Returns (facet (B,) int32, segment (B, 2, 3) [m], kind (B,) int8 OPEN/
    JOINED/WALLED, side (B,) int8 LOWER/SIDE/UPPER, outward (B, 3) unit m,
    across (B,) int32 the facet on the other side or -1).
    Pieces are classified only on roof facets; other facets' edges are OPEN.
    """
    t, k = _boundary_sides(triangles, tri_facet)
    f = tri_facet[t]
    a = vertices[triangles[t, k]]
    b = vertices[triangles[t, (k + 1) % 3]]
    opp = vertices[triangles[t, (k + 2) % 3]]
    m = np.cross(b - a, f_normal[f])
    m /= np.linalg.norm(m, axis=1)[:, None]
    m *= np.sign(np.einsum("ij,ij->i", m, 0.5 * (a + b) - opp))[:, None]
    c = np.einsum("ij,ij->i", m, f_down[f])
    side = np.where(c >= LOWER_COS, LOWER, np.where(c <= -LOWER_COS, UPPER, SIDE))
    length = np.linalg.norm(b - a, axis=1)
    n_pieces = np.where(
        is_roof[f], np.clip(np.ceil(length / EDGE_PIECE), 1, MAX_PIECES), 1
    ).astype(np.int64)
    edge = np.repeat(np.arange(len(t)), n_pieces)
    j = np.arange(len(edge)) - np.repeat(np.cumsum(n_pieces) - n_pieces, n_pieces)
    s0 = (j / n_pieces[edge])[:, None]
    s1 = ((j + 1) / n_pieces[edge])[:, None]
    p0 = a[edge] + s0 * (b - a)[edge]
    p1 = a[edge] + s1 * (b - a)[edge]
    p1[j + 1 == n_pieces[edge]] = b[edge[j + 1 == n_pieces[edge]]]  # exact ends
    kind = np.full(len(edge), OPEN, dtype=np.int8)
    across = np.full(len(edge), -1, dtype=np.int32)
    roof = is_roof[f[edge]]
    if roof.any():
        kind[roof], across[roof] = _kinds(
            0.5 * (p0[roof] + p1[roof]),
            f[edge][roof],
            vertices,
            triangles,
            tri_facet,
            f_normal,
            f_point,
            is_roof,
        )
    # merge runs of one kind within one edge
    start = np.ones(len(edge), dtype=np.bool_)
    start[1:] = (edge[1:] != edge[:-1]) | (kind[1:] != kind[:-1])
    start[1:] |= across[1:] != across[:-1]
    first = np.flatnonzero(start)
    last = np.concatenate([first[1:], [len(edge)]]) - 1
    seg = np.stack([p0[first], p1[last]], axis=1)
    e = edge[first]
    return (
        f[e].astype(np.int32),
        seg,
        kind[first],
        side[e].astype(np.int8),
        m[e],
        across[first],
    )


def merge_lines(seg: NDArray, tol: float = 1e-9) -> NDArray:
    """(E, 2, 3) segments with collinear ones that share an end joined into one."""
    lines = [np.array(s) for s in seg]
    merged = True
    while merged:
        merged = False
        for i in range(len(lines)):
            for j in range(i + 1, len(lines)):
                a, b = lines[i], lines[j]
                ends = [(p, q) for p in (0, 1) for q in (0, 1)]
                touch = [(p, q) for p, q in ends if np.linalg.norm(a[p] - b[q]) <= tol]
                da, db = a[1] - a[0], b[1] - b[0]
                scale = np.linalg.norm(da) * np.linalg.norm(db)
                if not touch or np.linalg.norm(np.cross(da, db)) > tol * scale:
                    continue
                p, q = touch[0]
                lines[i] = np.stack([a[1 - p], b[1 - q]])
                del lines[j]
                merged = True
                break
            if merged:
                break
    return np.array(lines).reshape(-1, 2, 3)


def per_facet(segments: NDArray, facet: NDArray, mask: NDArray, n_facets: int):
    """Tuple of (E_f, 2, 3) arrays: each facet's masked segments, joined into
    lines where collinear pieces meet (an eave split over many triangles is one
    line)."""
    sel = np.flatnonzero(mask)
    order = sel[np.argsort(facet[sel], kind="stable")]
    bounds = np.searchsorted(facet[order], np.arange(n_facets + 1))
    return tuple(
        np.ascontiguousarray(merge_lines(segments[order[bounds[i] : bounds[i + 1]]]))
        for i in range(n_facets)
    )
