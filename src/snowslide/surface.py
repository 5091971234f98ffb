"""Particles -> closed triangle meshes by marching cubes (DESIGN §9).

The snow surface is an iso-surface of a smooth scalar field, the sum of one
compact kernel per particle,

    phi(p) = sum_i K(|p - x_i| / R_i),   K(s) = (1 - s^2)^3 for s < 1, else 0,

with support ``R_i = KERNEL_SUPPORT * r_i``. The iso level ``ISO = K(1 /
KERNEL_SUPPORT)`` makes a lone particle's surface exactly its sphere of radius
``r_i``; neighbours closer than ``2 R`` blend into one smooth body (the valleys
between touching particles fill in), so a pack reads as snow, not as balls.
A block's surface is then moved along its normals to hold the volume of its
snow (``sum mass / density``; about a third of a radius in on an hcp pack),
the level of the field that keeps the pack's volume (:func:`keep_volume`).

Each fragment (bond-graph component, the ``fragment`` array of a frame) is
meshed on its own grid, so the cracks between split blocks stay visible and
memory is bounded by the largest fragment; a fragment larger than
``MAX_TILE_SAMPLES`` samples is cut into tiles that share their boundary
samples, and the tiles' vertices are welded, so every fragment's mesh is
closed (each edge shared by exactly two triangles) with outward normals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from skimage.measure import marching_cubes

KERNEL_SUPPORT = 2.5  # kernel support radius / particle radius [-]
ISO = (1.0 - 1.0 / KERNEL_SUPPORT**2) ** 3  # iso level: lone particle -> radius r
VOXEL_PER_RADIUS = 0.5  # default grid spacing / particle radius [-]
MAX_TILE_SAMPLES = 96**3  # samples per marching-cubes grid (about 7 MB of float64)
_STENCIL_BUDGET = 2_000_000  # kernel evaluations held at once while sampling
_TAUBIN = (0.5, -0.53)  # Taubin's lambda, mu: smooths without shrinking
MIN_BLOCK = 10  # fragments smaller than this are debris (as analysis.block_figures)
MAX_SHRINK = 0.5  # most a block's surface moves to keep its volume / radius [-]
KEEP_VOLUME_PASSES, KEEP_VOLUME_TOL = 4, 0.005  # keep_volume: passes, rel. volume [-]
CHUNK_FACES = 7  # planes of a debris chunk's polytope
CHUNK_DEPTH = (0.58, 0.92)  # [-] their distances from its centre / its radius
CHUNK_SEED = 34  # seed of the chunks' shapes, with each particle's index
CHUNK_BULGE = 1.25  # [-] farthest a chunk reaches out of its sphere / radius
CHUNK_FLAT = 0.6  # [-] share of its facet's normal in a chunk vertex's normal


@dataclass
class Mesh:
    """A triangle mesh in world coordinates.

    vertices : (V, 3) float64  [m]
    faces    : (F, 3) int64    vertex indices, counter-clockwise seen from outside
    normals  : (V, 3) float64  [-] unit outward vertex normals
    """

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    normals: NDArray[np.float64]

    @classmethod
    def empty(cls) -> Mesh:
        return cls(np.zeros((0, 3)), np.zeros((0, 3), np.int64), np.zeros((0, 3)))

    def _corners(self) -> tuple[NDArray, NDArray, NDArray]:
        v = self.vertices
        return v[self.faces[:, 0]], v[self.faces[:, 1]], v[self.faces[:, 2]]

    def area(self) -> float:
        """Surface area [m^2]."""
        a, b, c = self._corners()
        return float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())

    def volume(self) -> float:
        """Enclosed volume [m^3] (divergence theorem; > 0 for outward faces)."""
        a, b, c = self._corners()
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def kernel(s2: NDArray[np.float64]) -> NDArray[np.float64]:
    """K as a function of ``s^2 = (d / R)^2``: ``(1 - s^2)^3`` inside, 0 outside."""
    w = np.clip(1.0 - s2, 0.0, None)
    return w * w * w


def default_voxel_size(radius: NDArray[np.float64]) -> float:
    """Grid spacing [m] from the particle radii: half the median radius."""
    return VOXEL_PER_RADIUS * float(np.median(radius))


def sample_field(
    x: NDArray[np.float64],
    radius: NDArray[np.float64],
    lo: NDArray[np.int64],
    shape: tuple[int, int, int],
    h: float,
) -> NDArray[np.float64]:
    """The field ``phi`` on the lattice points ``(lo + ijk) * h``.

    x      : (N, 3) float64  particle centres [m]
    radius : (N,)   float64  particle radii [m]
    lo     : (3,)   int64    global lattice index of the grid's first sample
    shape  : grid samples per axis
    h      : lattice spacing [m]
    Returns: ``shape`` float64 field values [-]
    """
    support = KERNEL_SUPPORT * radius
    k = int(math.ceil(2.0 * float(support.max(initial=0.0)) / h)) + 2
    steps = np.arange(k)
    dims = np.asarray(shape)
    total = np.zeros(int(np.prod(dims)))
    chunk = max(1, _STENCIL_BUDGET // k**3)
    for s in range(0, len(x), chunk):
        xc, rc = x[s : s + chunk], support[s : s + chunk]
        first = np.floor((xc - rc[:, None]) / h).astype(np.int64)  # global index
        idx = first[:, :, None] + steps  # (n, 3, k) global index per axis
        d2 = ((idx * h - xc[:, :, None]) / rc[:, None, None]) ** 2
        local = idx - lo[None, :, None]
        ok = (local >= 0) & (local < dims[None, :, None])
        s2 = d2[:, 0, :, None, None] + d2[:, 1, None, :, None] + d2[:, 2, None, None, :]
        keep = (s2 < 1.0) & (
            ok[:, 0, :, None, None] & ok[:, 1, None, :, None] & ok[:, 2, None, None, :]
        )
        flat = (
            local[:, 0, :, None, None] * dims[1] + local[:, 1, None, :, None]
        ) * dims[2] + local[:, 2, None, None, :]
        total += np.bincount(flat[keep], weights=kernel(s2[keep]), minlength=total.size)
    return total.reshape(shape)


def _tile_ranges(first: int, last: int, max_samples: int) -> list[tuple[int, int]]:
    """Split samples first..last (inclusive) into runs sharing their end samples."""
    n = last - first  # cells
    pieces = max(1, math.ceil(n / max(1, max_samples - 1)))
    cuts = np.linspace(first, last, pieces + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]


def _mesh_fragment(
    x: NDArray[np.float64], radius: NDArray[np.float64], h: float, max_samples: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Vertices [m] and faces of one fragment's closed iso-surface."""
    support = KERNEL_SUPPORT * radius
    first = np.floor((x - support[:, None]).min(axis=0) / h).astype(np.int64) - 1
    last = np.ceil((x + support[:, None]).max(axis=0) / h).astype(np.int64) + 1
    per_axis = max(2, round(max_samples ** (1.0 / 3.0)))
    ranges = [
        _tile_ranges(int(a), int(b), per_axis) for a, b in zip(first, last, strict=True)
    ]
    verts, faces, count = [], [], 0
    for rx in ranges[0]:
        for ry in ranges[1]:
            for rz in ranges[2]:
                lo = np.array([rx[0], ry[0], rz[0]], dtype=np.int64)
                hi = np.array([rx[1], ry[1], rz[1]], dtype=np.int64)
                near = np.all(
                    (x + support[:, None] >= lo * h) & (x - support[:, None] <= hi * h),
                    axis=1,
                )
                if not near.any():
                    continue
                shape = tuple(int(n) for n in hi - lo + 1)
                phi = sample_field(x[near], radius[near], lo, shape, h)
                if phi.max() <= ISO or phi.min() >= ISO:
                    continue
                v, f, _, _ = marching_cubes(
                    phi, level=ISO, spacing=(h, h, h), allow_degenerate=True
                )
                verts.append(v + lo * h)
                faces.append(f.astype(np.int64) + count)
                count += len(v)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    v, f = np.concatenate(verts), np.concatenate(faces)
    # skimage winds faces clockwise seen from the high side: flip to outward
    return _weld(v, f[:, ::-1], tol=1e-6 * h)


def _weld(
    v: NDArray[np.float64], f: NDArray[np.int64], tol: float
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Merge vertices closer than ``tol`` (tile seams, iso through a sample) and
    drop the triangles that collapse."""
    keys = np.round(v / tol).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    f = inverse.reshape(-1)[f]
    ok = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])
    return v[first], f[ok]


def taubin_smooth(
    v: NDArray[np.float64], f: NDArray[np.int64], iterations: int
) -> NDArray[np.float64]:
    """Taubin lambda|mu smoothing (uniform weights): removes the marching-cubes
    terracing while keeping the volume nearly unchanged."""
    if iterations <= 0 or len(f) == 0:
        return v
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    n = len(v)
    adj = sparse.coo_matrix(
        (np.ones(2 * len(edges)), (edges.ravel(), edges[:, ::-1].ravel())),
        shape=(n, n),
    ).tocsr()
    adj.data[:] = 1.0  # each undirected edge counted once
    degree = np.asarray(adj.sum(axis=1)).ravel()
    mean = sparse.diags(1.0 / np.maximum(degree, 1.0)) @ adj
    v = v.copy()
    for _ in range(iterations):
        for factor in _TAUBIN:
            v += factor * (mean @ v - v)
    return v


def vertex_normals(v: NDArray[np.float64], f: NDArray[np.int64]) -> NDArray[np.float64]:
    """(V, 3) unit area-weighted vertex normals (outward for outward faces)."""
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    fn = np.cross(b - a, c - a)
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, f[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0.0, length, 1.0)


def extract(
    frame: dict[str, Any],
    voxel_size: float | None = None,
    smooth: int = 0,
    *,
    by_fragment: bool = True,
    min_block: int = MIN_BLOCK,
    max_tile_samples: int = MAX_TILE_SAMPLES,
    chunks: bool = False,
) -> Mesh:
    """The closed snow surface of one frame.

    frame        : dict with ``x`` (N, 3) [m], ``radius`` (N,) [m] and optionally
                   ``fragment`` (N,) int labels (each fragment meshed on its own)
    voxel_size   : grid spacing [m]; default half the median radius
    smooth       : Taubin smoothing iterations (0: raw marching cubes)
    by_fragment  : False blends all particles into one field
    min_block    : fragments with fewer particles are debris: they blend with
                   each other (a heap of broken snow reads as one heap)
    chunks       : debris drawn as rough chunks of broken snow, not balls
                   (:func:`rough_chunks`)
    Returns      : one Mesh, the union of every fragment's closed surface

    A block (a labelled fragment of ``min_block`` or more particles), when the
    frame has ``mass`` and ``density``, holds the volume of its snow
    (``sum mass / density``, :func:`keep_volume`).
    """
    x = np.asarray(frame["x"], dtype=np.float64).reshape(-1, 3)
    radius = np.asarray(frame["radius"], dtype=np.float64).reshape(-1)
    if len(x) == 0:
        return Mesh.empty()
    h = float(voxel_size) if voxel_size else default_voxel_size(radius)
    if not (h > 0.0 and math.isfinite(h)):
        raise ValueError(f"voxel_size = {voxel_size!r}: must be a positive length")
    labels = frame.get("fragment") if by_fragment else None
    groups = mesh_groups(x, radius, labels, min_block)
    big = np.zeros(len(x), dtype=bool)  # a particle of a block, not debris
    if labels is not None:
        _, inverse, counts = np.unique(
            np.asarray(labels).reshape(-1), return_inverse=True, return_counts=True
        )
        big = counts[inverse] >= min_block
    snow = snow_volumes(frame)
    verts, faces, normals, count = [], [], [], 0
    for members in groups:
        v, f = _mesh_fragment(x[members], radius[members], h, max_tile_samples)
        v = taubin_smooth(v, f, smooth)
        block = bool(big[members[0]])  # groups are blocks or debris, not both
        if block and snow is not None:
            limit = MAX_SHRINK * float(np.median(radius[members]))
            v = keep_volume(v, f, float(snow[members].sum()), limit)
        flat = None
        if not block and chunks:
            v, flat = rough_chunks(v, x[members], radius[members], members)
        n = vertex_normals(v, f)
        if flat is not None:  # a chunk's facets shade nearly flat: worn edges
            cut = ~np.isnan(flat[:, 0])
            n[cut] = CHUNK_FLAT * flat[cut] + (1.0 - CHUNK_FLAT) * n[cut]
            n /= np.linalg.norm(n, axis=1, keepdims=True)
        normals.append(n)
        verts.append(v)
        faces.append(f + count)
        count += len(v)
    if not count:
        return Mesh.empty()
    return Mesh(np.concatenate(verts), np.concatenate(faces), np.concatenate(normals))


def snow_volumes(frame: dict[str, Any]) -> NDArray[np.float64] | None:
    """(N,) snow volume each particle stands for, ``mass / density`` [m^3]
    (DESIGN §2: the packing volume of its snow), None without both fields."""
    if "mass" not in frame or "density" not in frame:
        return None
    mass = np.asarray(frame["mass"], dtype=np.float64).reshape(-1)
    density = np.asarray(frame["density"], dtype=np.float64).reshape(-1)
    if mass.shape != density.shape or not np.all(density > 0.0):
        return None
    return mass / density


def keep_volume(
    v: NDArray[np.float64], f: NDArray[np.int64], target: float, limit: float
) -> NDArray[np.float64]:
    """The closed mesh moved along its vertex normals until it holds the
    ``target`` volume [m^3]: the level of the field that keeps the snow's
    volume. The blended kernels' iso-surface lies about a third of a radius
    outside an hcp pack's snow (a flat pack meshes 10-20 % too big) and
    inside a cubic one's (its cell is 8 r^3, the hcp's 5.66 r^3); each pass
    moves it by the excess volume over the area (later passes correct the
    curvature's share) until within KEEP_VOLUME_TOL, at most ``limit`` [m]
    either way in all. Blocks only: a lone particle stays its sphere."""
    moved = 0.0
    for _ in range(KEEP_VOLUME_PASSES):
        mesh = Mesh(v, f, vertex_normals(v, f))
        area, excess = mesh.area(), mesh.volume() - target
        if area <= 0.0 or abs(excess) <= KEEP_VOLUME_TOL * target:
            break
        step = float(np.clip(excess / area, -limit - moved, limit - moved))
        v = v - step * mesh.normals
        moved += step
    return v


def rough_chunks(
    v: NDArray[np.float64],
    x: NDArray[np.float64],
    radius: NDArray[np.float64],
    ids: NDArray[np.int64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Debris carved into chunks of broken snow: each vertex is pulled toward
    its nearest particle onto that particle's own convex polytope (CHUNK_FACES
    planes, normals and distances drawn from the particle's index, so a chunk
    keeps its shape from frame to frame; the planes ``CHUNK_DEPTH`` of the
    radius in), wherever it lies outside it; the necks between blended
    particles stay. Only vertices move: a closed mesh stays closed.

    v      : (V, 3) vertices [m] of the debris' mesh
    x      : (M, 3) its particles' centres [m]; radius (M,) [m]
    ids    : (M,) the particles' indices in the frame (the shapes' seeds)
    Returns: the moved vertices, and (V, 3) the normal of the plane each lies
             on (flat facets; NaN where it kept its place)
    """
    flat = np.full_like(v, np.nan)
    if len(v) == 0:
        return v, flat
    _, near = cKDTree(x).query(v)
    out = v.copy()
    for k in np.unique(near):
        rng = np.random.default_rng([CHUNK_SEED, int(ids[k])])
        normal = rng.normal(size=(CHUNK_FACES, 3))
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        depth = radius[k] * rng.uniform(*CHUNK_DEPTH, CHUNK_FACES)  # [m]
        mine = np.flatnonzero(near == k)
        d = v[mine] - x[k]
        dist = np.linalg.norm(d, axis=1)
        unit = d / np.where(dist > 0.0, dist, 1.0)[:, None]
        cos = unit @ normal.T  # (m, faces)
        reach = np.where(cos > 1e-9, depth / np.maximum(cos, 1e-9), np.inf)
        plane, reach = reach.argmin(axis=1), reach.min(axis=1)
        # onto the polytope: in from the blob, or out to it up to CHUNK_BULGE
        # of the radius (a lone sphere becomes its polytope; necks only in)
        to = np.minimum(reach, np.maximum(dist, CHUNK_BULGE * radius[k]))
        cut = to != dist
        out[mine[cut]] = x[k] + unit[cut] * to[cut, None]
        flat[mine[cut]] = normal[plane[cut]]
    return out, flat


def mesh_groups(
    x: NDArray[np.float64],
    radius: NDArray[np.float64],
    labels: NDArray | None,
    min_block: int = MIN_BLOCK,
) -> list[NDArray[np.int64]]:
    """Particle index sets meshed together: each fragment of ``min_block`` or
    more particles on its own, the rest (or all, without labels) in clusters of
    overlapping kernels, so no grid spans empty space between far-apart snow."""
    groups: list[NDArray[np.int64]] = []
    rest = np.arange(len(x))
    if labels is not None:
        labels = np.asarray(labels).reshape(-1)
        _, inverse, counts = np.unique(labels, return_inverse=True, return_counts=True)
        big = counts[inverse] >= min_block
        groups += _split_by(np.flatnonzero(big), inverse[big])
        rest = np.flatnonzero(~big)
    if len(rest):
        reach = 2.0 * KERNEL_SUPPORT * float(radius[rest].max())
        pairs = cKDTree(x[rest]).query_pairs(reach, output_type="ndarray")
        graph = sparse.coo_matrix(
            (np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(rest),) * 2
        )
        _, cluster = connected_components(graph, directed=False)
        groups += _split_by(rest, cluster)
    return groups


def _split_by(index: NDArray[np.int64], key: NDArray) -> list[NDArray[np.int64]]:
    """``index`` split into runs of equal ``key``, in key order."""
    if len(index) == 0:
        return []
    order = np.argsort(key, kind="stable")
    cuts = np.flatnonzero(np.diff(key[order])) + 1
    return np.split(index[order], cuts)
