"""The nearest point of a triangle (Ericson §5.1.5), against brute force.

The law is tested compiled and through ``.py_func``; the scene builder's
vectorised distance (plane, then edges: another method) must agree with it.
"""

from __future__ import annotations

import numpy as np
import pytest

from snowslide.physics.triangle import (
    EDGE_AB,
    EDGE_BC,
    EDGE_CA,
    FACE,
    VERTEX_A,
    VERTEX_B,
    VERTEX_C,
    closest_on_triangle,
)
from snowslide.scene.mesh.geometry import point_triangle_d2

N_SIDE = 150  # barycentric samples per side of the brute-force triangle grid


def _samples(a, b, c, n=N_SIDE):
    """Points of the triangle on a barycentric grid of step 1/n."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    u, v = i[keep] / n, j[keep] / n
    return a + u[:, None] * (b - a) + v[:, None] * (c - a)


def _triangles(rng, count):
    out = []
    while len(out) < count:
        a, b, c = rng.normal(size=(3, 3))
        if np.linalg.norm(np.cross(b - a, c - a)) > 0.2:  # not a sliver
            out.append((a, b, c))
    return out


@pytest.mark.parametrize("compiled", [True, False])
def test_matches_dense_sampling(compiled):
    # the Python body (NUMBA_DISABLE_JIT=1 leaves the plain function, no py_func)
    law = (
        closest_on_triangle
        if compiled
        else getattr(closest_on_triangle, "py_func", closest_on_triangle)
    )
    rng = np.random.default_rng(3)
    for a, b, c in _triangles(rng, 12):
        dense = _samples(a, b, c)
        # any point of the triangle is within the grid's longest sub-edge of a sample
        step = max(np.linalg.norm(b - a), np.linalg.norm(c - a)) / N_SIDE
        step = max(step, np.linalg.norm(c - b) / N_SIDE)
        for p in rng.normal(scale=1.5, size=(40, 3)):
            res = law(*p, *a, *b, *c)
            q = np.array([res.qx, res.qy, res.qz])
            d_brute = np.sqrt(((dense - p) ** 2).sum(axis=1)).min()
            d = np.sqrt(res.d2)
            assert res.d2 == pytest.approx(((p - q) ** 2).sum(), rel=1e-12, abs=1e-15)
            assert d <= d_brute + 1e-12  # the law's point is the nearest
            assert d >= d_brute - step  # within the sampling's resolution
            # q lies on the triangle: barycentric coordinates in [0, 1]
            lam = np.linalg.lstsq(np.stack([b - a, c - a], 1), q - a, rcond=None)[0]
            assert lam.min() >= -1e-9 and lam.sum() <= 1.0 + 1e-9  # round-off


def test_agrees_with_the_vectorised_builder_distance():
    rng = np.random.default_rng(5)
    tri = _triangles(rng, 50)
    a, b, c = (np.array([t[k] for t in tri for _ in range(60)]) for k in range(3))
    p = rng.normal(scale=1.5, size=(len(a), 3))
    d2, q = point_triangle_d2(p, a, b, c)
    for k in range(len(p)):
        res = closest_on_triangle(*p[k], *a[k], *b[k], *c[k])
        assert res.d2 == pytest.approx(d2[k], rel=1e-9, abs=1e-14)  # round-off
        assert np.allclose([res.qx, res.qy, res.qz], q[k], atol=1e-9)


@pytest.mark.parametrize("compiled", [True, False])
def test_features(compiled):
    """Points in each Voronoi region report that region's feature."""
    # the Python body (NUMBA_DISABLE_JIT=1 leaves the plain function, no py_func)
    law = (
        closest_on_triangle
        if compiled
        else getattr(closest_on_triangle, "py_func", closest_on_triangle)
    )
    a, b, c = np.array([0.0, 0, 0]), np.array([2.0, 0, 0]), np.array([0.0, 2, 0])
    cases = {
        FACE: (0.5, 0.5, 0.7),
        VERTEX_A: (-1.0, -1.0, 0.3),
        VERTEX_B: (3.0, -0.5, -0.2),
        VERTEX_C: (-0.5, 3.0, 0.1),
        EDGE_AB: (1.0, -1.0, 0.5),
        EDGE_CA: (-1.0, 1.0, -0.5),
        EDGE_BC: (1.5, 1.5, 0.2),
    }
    expect_q = {
        FACE: (0.5, 0.5, 0.0),
        VERTEX_A: tuple(a),
        VERTEX_B: tuple(b),
        VERTEX_C: tuple(c),
        EDGE_AB: (1.0, 0.0, 0.0),
        EDGE_CA: (0.0, 1.0, 0.0),
        EDGE_BC: (1.0, 1.0, 0.0),
    }
    for feature, p in cases.items():
        res = law(*p, *a, *b, *c)
        assert res.feature == feature
        assert np.allclose([res.qx, res.qy, res.qz], expect_q[feature], atol=1e-12)
