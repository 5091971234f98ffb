"""Nearest point of a triangle to a point: the contact law of mesh roofs (DESIGN §11).

The Voronoi-region method of Ericson, *Real-Time Collision Detection* (Morgan
Kaufmann, 2005), §5.1.5 "Closest Point on Triangle to Point": the point is
tested against the regions of the three vertices, then of the three edges,
and what is left is the face. Only dot products, no square root, no
allocation; written for this project from the book's derivation.
"""

from __future__ import annotations

from typing import NamedTuple

from numba import njit

from snowslide._jitcache import JIT_INLINE

# which feature of the triangle (a, b, c) holds the nearest point
FACE = 0
EDGE_AB = 1
EDGE_BC = 2
EDGE_CA = 3
VERTEX_A = 4
VERTEX_B = 5
VERTEX_C = 6


class TrianglePoint(NamedTuple):
    """Nearest point q of a triangle to p, its squared distance and feature.

    qx, qy, qz : float  the nearest point [m]
    d2         : float  |p - q|^2 [m^2]
    feature    : int    FACE, EDGE_AB, EDGE_BC, EDGE_CA, VERTEX_A/B/C
    """

    qx: float
    qy: float
    qz: float
    d2: float
    feature: int


@njit(**JIT_INLINE)
def _result(px, py, pz, qx, qy, qz, feature):
    ex, ey, ez = px - qx, py - qy, pz - qz
    return TrianglePoint(qx, qy, qz, ex * ex + ey * ey + ez * ez, feature)


@njit(**JIT_INLINE)
def closest_on_triangle(px, py, pz, ax, ay, az, bx, by, bz, cx, cy, cz):
    """Nearest point to p of the triangle (a, b, c), Ericson §5.1.5.

    p, a, b, c : float  coordinates [m]; the triangle must have nonzero area
                 (the mesh loader drops degenerate ones)
    Returns    : TrianglePoint (q, |p - q|^2, feature). On a shared edge or
                 vertex the region tests are inclusive in Ericson's order
                 (vertices, then edges AB, CA, BC), so ties are deterministic.
    """
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    d1 = abx * (px - ax) + aby * (py - ay) + abz * (pz - az)
    d2 = acx * (px - ax) + acy * (py - ay) + acz * (pz - az)
    if d1 <= 0.0 and d2 <= 0.0:
        return _result(px, py, pz, ax, ay, az, VERTEX_A)
    d3 = abx * (px - bx) + aby * (py - by) + abz * (pz - bz)
    d4 = acx * (px - bx) + acy * (py - by) + acz * (pz - bz)
    if d3 >= 0.0 and d4 <= d3:
        return _result(px, py, pz, bx, by, bz, VERTEX_B)
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return _result(px, py, pz, ax + v * abx, ay + v * aby, az + v * abz, EDGE_AB)
    d5 = abx * (px - cx) + aby * (py - cy) + abz * (pz - cz)
    d6 = acx * (px - cx) + acy * (py - cy) + acz * (pz - cz)
    if d6 >= 0.0 and d5 <= d6:
        return _result(px, py, pz, cx, cy, cz, VERTEX_C)
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return _result(px, py, pz, ax + w * acx, ay + w * acy, az + w * acz, EDGE_CA)
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 >= d3 and d5 >= d6:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return _result(
            px, py, pz, bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz),
            EDGE_BC,
        )  # fmt: skip
    s = 1.0 / (va + vb + vc)  # > 0 inside the face of a non-degenerate triangle
    v, w = vb * s, vc * s
    return _result(
        px, py, pz,
        ax + v * abx + w * acx, ay + v * aby + w * acy, az + v * abz + w * acz,
        FACE,
    )  # fmt: skip
