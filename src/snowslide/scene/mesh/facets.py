"""Flat surfaces (facets) of a roof mesh, which of them hold snow (DESIGN §11).

A facet is a set of edge-connected triangles of one surface group lying in one
plane: grown from its largest triangle, a neighbour joins when its normal is
within ``FACET_ANGLE_DEG`` of the seed's (either winding) and its corners lie
within ``FACET_PLANE_TOL`` of the seed's plane. Testing against the seed, not
the neighbour, keeps a gently curved surface from chaining into one "flat" facet.

A facet holds snow (``facet_is_roof``) when

- its pitch is at most ``ROOF_MAX_PITCH_DEG`` = 60: EN 1991-1-3 (Table 5.2)
  sets the roof shape coefficient mu_1 to 0 at 60 degrees and steeper, i.e. no
  snow is expected to stay there;
- it is open to the sky: a vertical ray up from at least one sample point on
  it meets no other triangle (snow falls from above; an attic floor, a soffit
  or a roof under another roof gets none);
- it is above the ground: its highest point is above ``GROUND_TOL`` (z = 0 is
  the world's ground plane, DESIGN §1).

Its normal follows the file's winding, except that a facet wound downward but
open to the sky is turned up (a single-sided sheet exported upside down). A
closed solid's downward faces are never open to the sky above them.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from numpy.typing import NDArray

from snowslide.scene.mesh.geometry import triangle_normals
from snowslide.scene.mesh.grid import blocked_from_above

FACET_ANGLE_DEG = 1.0  # [deg] normals of one facet agree to within this
# [m] corners of one facet lie this close to its plane: snow is laid on the
# facet's plane, so this is the most a particle can start overlapping a
# triangle of it (the quiet start relaxes it); far below any particle radius
FACET_PLANE_TOL = 0.002
ROOF_MAX_PITCH_DEG = 60.0  # [deg] EN 1991-1-3 Table 5.2: mu_1 = 0 from 60 deg
FLAT_PITCH_DEG = 0.5  # [deg] flatter than this: down-slope is taken as +y
GROUND_TOL = 0.01  # [m] a facet no higher than this lies on the ground
SKY_SAMPLES = 64  # triangles of a facet sampled for the sky test (largest)


def edge_table(triangles: NDArray[np.int64]):
    """Undirected edges: (edge id per triangle side (T, 3), edges (E, 2))."""
    sides = np.stack(
        [triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]], axis=1
    )
    key = np.sort(sides.reshape(-1, 2), axis=1)
    edges, inverse = np.unique(key, axis=0, return_inverse=True)
    return inverse.reshape(-1, 3), edges


def _edge_neighbours(side_edge: NDArray[np.int64], n_edges: int):
    """CSR of triangles per edge: (ptr (E+1,), tris (3T,))."""
    flat = side_edge.ravel()
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=n_edges)
    ptr = np.concatenate([[0], np.cumsum(counts)])
    return ptr, order // 3


def segment_facets(vertices, triangles, tri_group):
    """Facet index (T,) int32 and winding sign (T,) of each triangle in its facet."""
    normal, area = triangle_normals(vertices, triangles)
    side_edge, edges = edge_table(triangles)
    ptr, owner = _edge_neighbours(side_edge, len(edges))
    cos_tol = math.cos(math.radians(FACET_ANGLE_DEG))
    facet = np.full(len(triangles), -1, dtype=np.int32)
    sign = np.ones(len(triangles))
    n_facets = 0
    for seed in np.argsort(-area, kind="stable"):
        if facet[seed] >= 0:
            continue
        n0, p0 = normal[seed], vertices[triangles[seed, 0]]
        facet[seed] = n_facets
        queue = deque([seed])
        while queue:
            t = queue.popleft()
            for e in side_edge[t]:
                for u in owner[ptr[e] : ptr[e + 1]]:
                    if facet[u] >= 0 or tri_group[u] != tri_group[seed]:
                        continue
                    dot = float(normal[u] @ n0)
                    off = (vertices[triangles[u]] - p0) @ n0
                    if abs(dot) >= cos_tol and np.abs(off).max() <= FACET_PLANE_TOL:
                        facet[u] = n_facets
                        sign[u] = 1.0 if dot > 0.0 else -1.0
                        queue.append(u)
        n_facets += 1
    return facet, sign


def sky_open(vertices, triangles, tri_facet, facets, eps):
    """Whether a vertical ray up from some sample point of each facet meets nothing.

    Samples: the centroid and three inner points (barycentric 0.6/0.2/0.2) of
    each facet's ``SKY_SAMPLES`` largest triangles, lifted by ``eps`` [m].
    Returns (len(facets),) bool.
    """
    facets = np.asarray(facets, dtype=np.int64)
    _, area = triangle_normals(vertices, triangles)
    weights = np.array(
        [[1 / 3, 1 / 3, 1 / 3], [0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]]
    )
    pts, owner = [], []
    for k, f in enumerate(facets):
        own = np.flatnonzero(tri_facet == f)
        own = own[np.argsort(-area[own], kind="stable")[:SKY_SAMPLES]]
        p = np.einsum("wk,skd->swd", weights, vertices[triangles[own]]).reshape(-1, 3)
        pts.append(p)
        owner.append(np.full(len(p), k))
    if not pts:
        return np.zeros(0, dtype=np.bool_)
    pts, owner = np.concatenate(pts), np.concatenate(owner)
    pts[:, 2] += eps
    diag = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    blocked = blocked_from_above(
        vertices, triangles, tri_facet, pts, facets[owner], max(diag / 64.0, 0.05)
    )
    open_ = np.zeros(len(facets), dtype=np.bool_)
    open_[owner[~blocked]] = True
    return open_


def facet_frames(vertices, triangles, tri_facet, sign, n_facets):
    """Per facet: unit normal (winding), area, area-weighted centroid, highest z."""
    normal, area = triangle_normals(vertices, triangles)
    centroid = vertices[triangles].mean(axis=1)
    acc = np.zeros((n_facets, 3))
    np.add.at(acc, tri_facet, (sign * area)[:, None] * normal)
    f_area = np.bincount(tri_facet, weights=area, minlength=n_facets)
    cen = np.zeros((n_facets, 3))
    np.add.at(cen, tri_facet, area[:, None] * centroid)
    cen /= f_area[:, None]
    top = np.full(n_facets, -np.inf)
    np.maximum.at(top, tri_facet, vertices[triangles][:, :, 2].max(axis=1))
    f_normal = acc / np.linalg.norm(acc, axis=1)[:, None]
    return f_normal, f_area, cen, top


def slope_axes(normal: NDArray[np.float64]):
    """Down-slope (F, 3) and across (F, 3) unit vectors in each facet's plane.

    Down-slope is gravity's in-plane direction, -z + (z . n) n, normalised;
    on a facet flatter than ``FLAT_PITCH_DEG`` it is +y's in-plane direction
    (DESIGN §1: a face descends toward +y). Across is n x up-slope, so (across,
    up-slope, n) is the frame of :class:`~snowslide.scene.roof.RoofGeometry`'s
    first face (+x along a +y-descending eave).
    """
    z = np.array([0.0, 0.0, 1.0])
    down = -z + normal[:, 2:3] * normal
    flat = np.linalg.norm(down, axis=1) < math.sin(math.radians(FLAT_PITCH_DEG))
    y = np.array([0.0, 1.0, 0.0])
    down[flat] = y - normal[flat, 1:2] * normal[flat]
    down /= np.linalg.norm(down, axis=1)[:, None]
    across = np.cross(normal, -down)
    across /= np.linalg.norm(across, axis=1)[:, None]
    return down, across
