"""The snow's footprint on one facet, in the facet's 2-D frame (across, up-slope).

The region is the facet's triangles plus, past each eave, an overhang strip
(the eave piece pushed ``overhang`` metres down-slope); its boundary is the
facet's boundary with the covered eave pieces swapped for the strips' outer
and side edges (edges two strips share cancel). Each boundary segment carries
the clearance a particle centre keeps from it and whether the snow is free
(exposed to air) there:

- open edges (eave, rake, strip edges): clearance r, free;
- walled edges: clearance r (the centre stands r off the wall's foot), not free;
- joined edges (ridge, valley, kink): clearance 0, not free; the packs of the
  two facets meet there and S1's overlap check sorts out who keeps the seam;
- an eave with a negative overhang (a gap): clearance r + gap, free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from snowslide.scene.mesh import edges as E
from snowslide.scene.mesh.geometry import points_in_triangles_2d, segment_distance_2d

F64 = NDArray[np.float64]
CHUNK = 2048  # footprints per vectorised block


@dataclass(slots=True)
class Region:
    """Footprint region of one facet; 2-D coordinates [m] relative to its point."""

    tris: F64  # (T, 3, 2)
    s0: F64  # (S, 2) boundary segments
    s1: F64
    clearance: F64  # (S,) [m]
    free: NDArray[np.bool_]  # (S,)

    def bounds(self) -> tuple[F64, F64]:
        pts = self.tris.reshape(-1, 2)
        return pts.min(axis=0), pts.max(axis=0)


def facet_region(roof, f: int, r: float, overhang: float) -> Region:
    """The snow region of roof facet ``f`` for particles of radius ``r`` [m]."""
    origin = roof.facet_point[f]
    axes = np.stack([roof.facet_across[f], -roof.facet_downslope[f]], axis=1)
    tris = (roof.vertices[roof.triangles[roof.facet_triangles(f)]] - origin) @ axes
    on = roof.edge_facet == f
    seg = (roof.edge_segment[on] - origin) @ axes  # (B, 2, 2)
    kind, side = roof.edge_kind[on], roof.edge_side[on]
    eave = (side == E.LOWER) & (kind == E.OPEN)
    clear = np.where(kind == E.JOINED, 0.0, r)
    clear = np.where(eave & (overhang < 0.0), r - overhang, clear)
    keep = ~(eave & (overhang > 0.0))
    s0, s1 = [seg[keep, 0]], [seg[keep, 1]]
    cl, fr = [clear[keep]], [kind[keep] == E.OPEN]
    if overhang > 0.0 and eave.any():
        p0, p1 = seg[eave, 0], seg[eave, 1]
        shift = np.array([0.0, -overhang])  # down-slope is -up-slope
        q0, q1 = p0 + shift, p1 + shift
        tris = np.concatenate(
            [tris, np.stack([p0, p1, q1], 1), np.stack([p0, q1, q0], 1)], axis=0
        )
        # strip edges: outer, and the two sides; sides shared by two strips cancel
        sides_a = np.concatenate([p1, q0])
        sides_b = np.concatenate([q1, p0])
        _, inv, cnt = np.unique(
            _undirected(sides_a, sides_b),
            axis=0,
            return_inverse=True,
            return_counts=True,
        )
        lone = cnt[inv.ravel()] == 1
        s0 += [q1, sides_a[lone]]
        s1 += [q0, sides_b[lone]]
        n_new = len(q1) + int(lone.sum())
        cl.append(np.full(n_new, r))
        fr.append(np.ones(n_new, dtype=np.bool_))
    return Region(
        tris=tris,
        s0=np.concatenate(s0),
        s1=np.concatenate(s1),
        clearance=np.concatenate(cl),
        free=np.concatenate(fr),
    )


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
    lo, hi = region.bounds()
    ua, us, dfree = (np.empty(len(p)) for _ in range(3))
    a0, s0 = region.s0[:, 0], region.s0[:, 1]
    a1, s1 = region.s1[:, 0], region.s1[:, 1]
    for c in range(0, len(p), CHUNK):
        q = p[c : c + CHUNK]
        left, right = _chord(q[:, 0], q[:, 1], a0, a1, s0, s1, lo[0], hi[0])
        ua[c : c + CHUNK] = (q[:, 0] - left) / np.maximum(right - left, 1e-12)
        down, up = _chord(q[:, 1], q[:, 0], s0, s1, a0, a1, lo[1], hi[1])
        us[c : c + CHUNK] = (q[:, 1] - down) / np.maximum(up - down, 1e-12)
        if region.free.any():
            d = segment_distance_2d(q, region.s0[region.free], region.s1[region.free])
            dfree[c : c + CHUNK] = d.min(axis=1)
        else:
            dfree[c : c + CHUNK] = np.inf
    return np.clip(ua, 0.0, 1.0), np.clip(us, 0.0, 1.0), dfree
