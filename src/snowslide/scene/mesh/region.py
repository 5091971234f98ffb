"""The snow's footprint on one facet, in the facet's 2-D frame (across, up-slope).

The **field region** is the facet's triangles plus, past each eave, an
overhang strip (the eave piece pushed ``overhang`` metres down-slope); its
boundary is the facet's with the covered eave pieces swapped for the strips'
outer and side edges (edges two strips share cancel). The fields of Figs. 1-3
are measured in it. Each boundary segment says whether the snow is free
(exposed to air) there: open edges (eave, rake, strip edges) are; walled edges
(the snow leans on a wall) and joined edges (a ridge, valley or kink: the snow
goes on over the other facet) are not.

The **footprint region**, where centres may stand, also reaches past every
joined edge by a strip as wide as the pack is deep, so the layers can fill the
wedge above a ridge; there the seam is set by the **bisector** of the two
facets (the plane through the edge along n_A + n_B): a centre keeps r from
it on its own side, so the packs of both facets meet with no overlap and no
gap. Clearances from the footprint boundary:

- open and walled edges: r (the centre stands r off a wall's foot);
- an eave with a negative overhang (a gap): r + gap;
- a joined strip's outer edge: 0 (the bisector decides).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from snowslide.scene.mesh import edges as E
from snowslide.scene.mesh.geometry import points_in_triangles_2d, segment_distance_2d

F64 = NDArray[np.float64]
CHUNK = 2048  # footprints per vectorised block
SEAM_REACH = 2.0  # joined strips reach this x the depth past their edge


@dataclass(slots=True)
class Region:
    """Regions of one facet; coordinates [m] relative to its facet_point.

    tris, s0, s1, clearance : footprint triangles (T, 3, 2), its boundary
        segments (S, 2) and the clearance [m] of each
    field_tris, f0, f1, free : field triangles, boundary (F, 2) and which free
    seam_p0, seam_p1, seam_b : joined pieces (J, 3) in (across, up-slope,
        height) and the unit bisector normal (J, 3) pointing into this facet
    reach : how far from a seam's line its bisector applies [m]
    """

    tris: F64
    s0: F64
    s1: F64
    clearance: F64
    field_tris: F64
    f0: F64
    f1: F64
    free: NDArray[np.bool_]
    seam_p0: F64
    seam_p1: F64
    seam_b: F64
    reach: float

    def bounds(self) -> tuple[F64, F64]:
        pts = self.tris.reshape(-1, 2)
        return pts.min(axis=0), pts.max(axis=0)


def _strips(p0: F64, p1: F64, shift: F64):
    """Quads p0 p1 p1+shift p0+shift (shift (2,) or (n, 2)): (tris (2n, 3, 2),
    outer edges (q1, q0), the side edges no two quads share (a, b))."""
    q0, q1 = p0 + shift, p1 + shift
    tris = np.concatenate([np.stack([p0, p1, q1], 1), np.stack([p0, q1, q0], 1)])
    sides_a, sides_b = np.concatenate([p1, q0]), np.concatenate([q1, p0])
    _, inv, cnt = np.unique(
        _undirected(sides_a, sides_b), axis=0, return_inverse=True, return_counts=True
    )
    lone = cnt[inv.ravel()] == 1
    return tris, (q1, q0), (sides_a[lone], sides_b[lone])


def facet_region(roof, f: int, r: float, overhang: float, depth: float) -> Region:
    """The regions of roof facet ``f`` for particles of radius ``r`` [m]."""
    origin = roof.facet_point[f]
    frame = np.stack(
        [roof.facet_across[f], -roof.facet_downslope[f], roof.facet_normal[f]], axis=1
    )
    tris = (roof.vertices[roof.triangles[roof.facet_triangles(f)]] - origin) @ frame
    tris = tris[:, :, :2]
    on = np.flatnonzero(roof.edge_facet == f)
    seg3 = (roof.edge_segment[on] - origin) @ frame  # (B, 2, 3) in the facet frame
    seg = seg3[:, :, :2]
    kind, side = roof.edge_kind[on], roof.edge_side[on]
    eave = (side == E.LOWER) & (kind == E.OPEN)
    joined = kind == E.JOINED
    clear = np.where(eave & (overhang < 0.0), r - overhang, r)
    strip_eaves = eave & (overhang > 0.0)
    field_tris, f0, f1 = [tris], [seg[~strip_eaves, 0]], [seg[~strip_eaves, 1]]
    free = [kind[~strip_eaves] == E.OPEN]
    if strip_eaves.any():  # overhang strips past the eaves
        t, outer, sides = _strips(
            seg[strip_eaves, 0], seg[strip_eaves, 1], np.array([0.0, -overhang])
        )
        field_tris.append(t)
        f0 += [outer[0], sides[0]]
        f1 += [outer[1], sides[1]]
        free.append(np.ones(len(outer[0]) + len(sides[0]), dtype=np.bool_))
    field_tris = np.concatenate(field_tris)
    f0, f1, free = np.concatenate(f0), np.concatenate(f1), np.concatenate(free)
    # footprint: the field region's edges but the joined ones, plus joined strips
    keep = ~strip_eaves & ~joined
    n_own = int((~strip_eaves).sum())  # f0[n_own:] are the overhang strips' edges
    s0, s1 = [seg[keep, 0], f0[n_own:]], [seg[keep, 1], f1[n_own:]]
    cl = [clear[keep], np.full(len(f0) - n_own, r)]
    foot_tris = [field_tris]
    if joined.any():
        outward = (roof.edge_outward[on[joined]] @ frame)[:, :2]
        outward /= np.linalg.norm(outward, axis=1)[:, None]
        t, outer, sides = _strips(
            seg[joined, 0], seg[joined, 1], SEAM_REACH * depth * outward
        )
        foot_tris.append(t)
        s0 += [outer[0], sides[0]]
        s1 += [outer[1], sides[1]]
        cl += [np.zeros(len(outer[0])), np.full(len(sides[0]), r)]
    seam_b = _bisectors(roof, f, on[joined], frame)
    return Region(
        tris=np.concatenate(foot_tris),
        s0=np.concatenate(s0),
        s1=np.concatenate(s1),
        clearance=np.concatenate(cl),
        field_tris=field_tris,
        f0=f0,
        f1=f1,
        free=free,
        seam_p0=seg3[joined, 0],
        seam_p1=seg3[joined, 1],
        seam_b=seam_b,
        reach=SEAM_REACH * depth + r,
    )


def _bisectors(roof, f: int, pieces, frame) -> F64:
    """Unit normals (J, 3), in the facet frame, of the planes bisecting facet f
    and the facet across each joined piece, pointing into facet f."""
    if len(pieces) == 0:
        return np.zeros((0, 3))
    seg = roof.edge_segment[pieces]
    e = seg[:, 1] - seg[:, 0]
    other = roof.edge_across[pieces]
    mean_n = roof.facet_normal[f] + roof.facet_normal[np.maximum(other, 0)]
    b = np.cross(e, mean_n)
    norm = np.linalg.norm(b, axis=1)
    b /= np.where(norm > 0.0, norm, 1.0)[:, None]
    b *= -np.sign(np.einsum("ij,ij->i", b, roof.edge_outward[pieces]))[:, None]
    b[(other < 0) | (norm < 1e-9)] = -roof.edge_outward[pieces][
        (other < 0) | (norm < 1e-9)
    ]  # no facet across (or folded flat back): the edge's own normal plane
    return b @ frame


def seam_ok(region: Region, x: F64, r: float) -> NDArray[np.bool_]:
    """Sites (P, 3) in the facet frame at least r inside every seam bisector
    whose edge they lie along (within ``reach`` of its line, between its ends)."""
    ok = np.ones(len(x), dtype=np.bool_)
    for p0, p1, b in zip(region.seam_p0, region.seam_p1, region.seam_b, strict=True):
        e = p1 - p0
        length2 = float(e @ e)
        t = (x - p0) @ e / length2
        along = (t >= -1e-9) & (t <= 1.0 + 1e-9)
        off = x - p0 - t[:, None] * e
        near = along & (np.einsum("ij,ij->i", off, off) <= region.reach**2)
        ok &= ~near | ((x - p0) @ b >= r * (1.0 - 1e-9))
    return ok


def _undirected(a: F64, b: F64) -> F64:
    """Rows (lo, hi) of segments a-b with endpoints in lexicographic order."""
    swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
    lo = np.where(swap[:, None], b, a)
    hi = np.where(swap[:, None], a, b)
    return np.round(np.concatenate([lo, hi], axis=1), 9)


def footprint_ok(region: Region, p: F64) -> NDArray[np.bool_]:
    """Centres (P, 2) inside the region and clear of every boundary segment."""
    ok = points_in_triangles_2d(p, region.tris)
    slack = 1e-9 * max(1.0, float(np.abs(region.tris).max()))
    for lo in range(0, len(p), CHUNK):
        idx = np.flatnonzero(ok[lo : lo + CHUNK]) + lo
        if len(idx):
            d = segment_distance_2d(p[idx], region.s0, region.s1)
            ok[idx] = (d >= region.clearance[None, :] - slack).all(axis=1)
    return ok


def _chord(u: F64, w: F64, a0, a1, b0, b1, lo: float, hi: float) -> tuple[F64, F64]:
    """Nearest boundary crossings below/above u on the line w = const (2-D)."""
    dw = b1 - b0
    cross = (np.minimum(b0, b1)[None, :] <= w[:, None]) & (
        w[:, None] <= np.maximum(b0, b1)[None, :]
    )
    cross &= dw[None, :] != 0.0
    t = (w[:, None] - b0[None, :]) / np.where(dw != 0.0, dw, 1.0)[None, :]
    at = a0[None, :] + t * (a1 - a0)[None, :]
    below = np.where(cross & (at <= u[:, None]), at, -np.inf).max(axis=1)
    above = np.where(cross & (at >= u[:, None]), at, np.inf).min(axis=1)
    return np.where(np.isfinite(below), below, lo), np.where(
        np.isfinite(above), above, hi
    )


def footprint_fields(region: Region, p: F64) -> tuple[F64, F64, F64]:
    """(u_across, u_slope, distance to the nearest free edge [m]) per centre.

    u_across: 0 and 1 where the level line through the centre leaves the
    region on either side; u_slope: 0 where the line down the slope through it
    leaves the region below (its eave, or a valley), 1 above (ridge, top).
    """
    pts = region.field_tris.reshape(-1, 2)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    ua, us, dfree = (np.empty(len(p)) for _ in range(3))
    a0, s0 = region.f0[:, 0], region.f0[:, 1]
    a1, s1 = region.f1[:, 0], region.f1[:, 1]
    for c in range(0, len(p), CHUNK):
        q = p[c : c + CHUNK]
        left, right = _chord(q[:, 0], q[:, 1], a0, a1, s0, s1, lo[0], hi[0])
        ua[c : c + CHUNK] = (q[:, 0] - left) / np.maximum(right - left, 1e-12)
        down, up = _chord(q[:, 1], q[:, 0], s0, s1, a0, a1, lo[1], hi[1])
        us[c : c + CHUNK] = (q[:, 1] - down) / np.maximum(up - down, 1e-12)
        if region.free.any():
            d = segment_distance_2d(q, region.f0[region.free], region.f1[region.free])
            dfree[c : c + CHUNK] = d.min(axis=1)
        else:
            dfree[c : c + CHUNK] = np.inf
    return np.clip(ua, 0.0, 1.0), np.clip(us, 0.0, 1.0), dfree
