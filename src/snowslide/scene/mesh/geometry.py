"""Vectorised geometry of triangles for building mesh roofs (numpy, no numba).

These run once at scene build, on arrays of point-triangle pairs. The contact
kernels use the scalar law :func:`snowslide.physics.triangle.closest_on_triangle`
instead; the two are written differently on purpose (this one projects onto
the plane, then onto the three edges) and tested against each other.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


def triangle_normals(vertices: F64, triangles: NDArray[np.int64]) -> tuple[F64, F64]:
    """Unit normals (T, 3) by the winding (a, b, c) and areas (T,) [m^2]."""
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    cross = np.cross(b - a, c - a)
    twice = np.linalg.norm(cross, axis=1)
    normal = cross / np.where(twice > 0.0, twice, 1.0)[:, None]
    return normal, 0.5 * twice


def _segment_d2(p: F64, a: F64, b: F64) -> tuple[F64, F64]:
    """Squared distance from p to segments ab and the nearest points (rows)."""
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    t = np.einsum("ij,ij->i", p - a, ab) / np.where(den > 0.0, den, 1.0)
    q = a + np.clip(t, 0.0, 1.0)[:, None] * ab
    return np.einsum("ij,ij->i", p - q, p - q), q


def point_triangle_d2(p: F64, a: F64, b: F64, c: F64) -> tuple[F64, F64]:
    """Squared distance [m^2] and nearest point (M, 3) of rows p to triangles abc.

    The projection onto the plane when it falls inside (barycentric
    coordinates all >= 0), else the nearest of the three edges.
    """
    n = np.cross(b - a, c - a)
    nn = np.einsum("ij,ij->i", n, n)
    nn_safe = np.where(nn > 0.0, nn, 1.0)
    h = np.einsum("ij,ij->i", p - a, n) / nn_safe
    proj = p - h[:, None] * n
    # barycentric coordinates of the projection, from sub-triangle areas
    wa = np.einsum("ij,ij->i", np.cross(c - b, proj - b), n) / nn_safe
    wb = np.einsum("ij,ij->i", np.cross(a - c, proj - c), n) / nn_safe
    wc = 1.0 - wa - wb
    inside = (wa >= 0.0) & (wb >= 0.0) & (wc >= 0.0) & (nn > 0.0)
    best, q = _segment_d2(p, a, b)
    for u, v in ((b, c), (c, a)):
        d2, qq = _segment_d2(p, u, v)
        closer = d2 < best
        best = np.where(closer, d2, best)
        q = np.where(closer[:, None], qq, q)
    d2_face = np.einsum("ij,ij->i", p - proj, p - proj)
    best = np.where(inside, d2_face, best)
    q = np.where(inside[:, None], proj, q)
    return best, q


def covers_from_above(p: F64, a: F64, b: F64, c: F64, eps: float) -> NDArray[np.bool_]:
    """Whether triangle abc (rows) crosses the vertical ray up from p (rows).

    The ray is blocked where p's (x, y) lies in the triangle's horizontal
    projection (edges included) and the triangle there is higher than p by
    more than ``eps`` [m]. Vertical triangles (no projected area) block nothing.
    """
    ex1, ey1 = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    ex2, ey2 = c[:, 0] - a[:, 0], c[:, 1] - a[:, 1]
    det = ex1 * ey2 - ex2 * ey1
    ok = np.abs(det) > 1e-14 * (ex1 * ex1 + ey1 * ey1 + ex2 * ex2 + ey2 * ey2)
    det = np.where(ok, det, 1.0)
    px, py = p[:, 0] - a[:, 0], p[:, 1] - a[:, 1]
    v = (px * ey2 - ex2 * py) / det
    w = (ex1 * py - px * ey1) / det
    tol = 1e-12
    inside = ok & (v >= -tol) & (w >= -tol) & (v + w <= 1.0 + tol)
    z = a[:, 2] + v * (b[:, 2] - a[:, 2]) + w * (c[:, 2] - a[:, 2])
    return inside & (z > p[:, 2] + eps)


def segment_distance_2d(p: F64, s0: F64, s1: F64) -> F64:
    """(P, S) distances [m] from 2-D points p (P, 2) to segments s0-s1 (S, 2)."""
    d = s1 - s0
    den = np.einsum("ij,ij->i", d, d)
    rel = p[:, None, :] - s0[None, :, :]
    t = np.einsum("psk,sk->ps", rel, d) / np.where(den > 0.0, den, 1.0)[None, :]
    t = np.clip(t, 0.0, 1.0)
    q = s0[None, :, :] + t[..., None] * d[None, :, :]
    return np.linalg.norm(p[:, None, :] - q, axis=2)


def points_in_triangles_2d(p: F64, tri: F64) -> NDArray[np.bool_]:
    """Whether each 2-D point (P, 2) lies in any triangle of tri (T, 3, 2).

    Points are sorted by x once; each triangle tests only the points in its
    x-range, so a facet of many small triangles costs little.
    """
    order = np.argsort(p[:, 0], kind="stable")
    xs = p[order, 0]
    hit = np.zeros(len(p), dtype=np.bool_)
    tol = 1e-12
    for t in tri:
        lo = np.searchsorted(xs, t[:, 0].min(), side="left")
        hi = np.searchsorted(xs, t[:, 0].max(), side="right")
        if hi <= lo:
            continue
        idx = order[lo:hi]
        q = p[idx]
        e1, e2 = t[1] - t[0], t[2] - t[0]
        det = e1[0] * e2[1] - e2[0] * e1[1]
        if det == 0.0:
            continue
        rx, ry = q[:, 0] - t[0, 0], q[:, 1] - t[0, 1]
        v = (rx * e2[1] - e2[0] * ry) / det
        w = (e1[0] * ry - rx * e1[1]) / det
        hit[idx] |= (v >= -tol) & (w >= -tol) & (v + w <= 1.0 + tol)
    return hit
