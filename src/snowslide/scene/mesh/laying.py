"""S1 on a mesh roof: snow laid on every roof facet to a depth (DESIGN §6, §11).

Each roof facet is filled in its own frame (across, up-slope, normal) with the
lattice of :func:`snowslide.scene.snowpack.lattice_local`, the same formulas
and the same order of random draws, so a one-facet shed gives the built-in
pack's positions. A site is kept when its footprint lies in the facet's
region (``region``: the facet, overhang strips past its eaves, seam strips past
its joined edges) clear of its edges, and r inside the bisector plane of every
seam (ridge, valley, kink) it lies along, so two facets' packs meet without
overlap or gap. Layers stack to ``depth`` along the normal: the top of the
highest layer (centre + r) is at most ``depth``. Then, across facets:

1. a centre that a vertical ray up from it shows to be under another triangle
   goes (snow falls from the sky; nothing lies under the roof or an overhang);
2. a centre closer than r to a triangle of another facet goes (no particle
   starts inside a wall, a dormer cheek or a chimney pushed through the roof);
3. of two centres of different facets still closer than 2 r (1 - sqrt(3)
   jitter) (where three facets meet, say), the one on the smaller facet goes:
   that is the closest two neighbours of one jittered lattice can be (each
   moves up to jitter r per axis), so no seam starts tighter than the lattice.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from snowslide.config import ScenarioError
from snowslide.scene.mesh.geometry import point_triangle_d2
from snowslide.scene.mesh.grid import blocked_from_above, build_grid, candidate_pairs
from snowslide.scene.mesh.region import (
    facet_region,
    footprint_fields,
    footprint_ok,
    seam_ok,
)

MAX_PARTICLES = 20_000_000  # as config.Snowpack's nx * ny * nz limit


@dataclass(slots=True, frozen=True)
class LaidSnow:
    """Particle centres laid on a TriangleRoof and their Fig. 1-3 coordinates.

    x             : (N, 3) float64 [m]  centres, world frame
    facet         : (N,)   int32        the roof facet each was laid on
    group         : (N,)   int32        that facet's surface (roof.groups)
    local         : (N, 3) float64 [m]  (across, up-slope, height) in the facet
                    frame, origin facet_point; lattice sites before jitter
    u_across      : (N,)   float64 [-]  0 and 1 at the facet's side edges
    u_slope       : (N,)   float64 [-]  0 at its eave (lower edge), 1 at its top
    u_depth       : (N,)   float64 [-]  0 at the bottom layer, 1 at the top one
    free_distance : (N,)   float64 [m]  to the nearest free surface: the top
                    (highest centre + r) or an open edge (eave, rake, overhang);
                    not the roof, a wall, or a seam with another facet's snow
    radius        : float [m];  volume : float [m^3] packing volume per particle
                    (hcp 4 sqrt(2) r^3, cubic 8 r^3): mass = density x volume
    layers        : int  layers stacked on each facet
    """

    x: NDArray[np.float64]
    facet: NDArray[np.int32]
    group: NDArray[np.int32]
    local: NDArray[np.float64]
    u_across: NDArray[np.float64]
    u_slope: NDArray[np.float64]
    u_depth: NDArray[np.float64]
    free_distance: NDArray[np.float64]
    radius: float
    volume: float
    layers: int

    @property
    def n(self) -> int:
        return int(self.x.shape[0])


def lattice_steps(lattice: str, r: float) -> tuple[float, float, float]:
    """(row spacing up the slope, layer spacing, volume per particle) [m, m, m^3]."""
    if lattice == "hcp":
        return (
            math.sqrt(3.0) * r,
            2.0 * math.sqrt(2.0 / 3.0) * r,
            4.0 * math.sqrt(2.0) * r**3,
        )
    return 2.0 * r, 2.0 * r, 8.0 * r**3


def _check(depth, radius, lattice, jitter) -> None:
    if not (math.isfinite(radius) and 0.0 < radius <= 1.0):
        raise ScenarioError(f"snowpack.radius = {radius!r}: allowed 0 < r <= 1 m")
    if lattice not in ("hcp", "cubic"):
        raise ScenarioError(f"snowpack.lattice = {lattice!r}: allowed 'hcp' or 'cubic'")
    if not (math.isfinite(jitter) and 0.0 <= jitter <= 0.2):
        raise ScenarioError(f"snowpack.jitter = {jitter!r}: allowed 0 <= jitter <= 0.2")
    if not (math.isfinite(depth) and 2.0 * radius <= depth <= 100.0):
        raise ScenarioError(
            f"snowpack.depth = {depth!r}: allowed 2 r = {2.0 * radius:g} m "
            "(one layer) <= depth <= 100 m"
        )


def _overhangs(roof, overhang) -> NDArray[np.float64]:
    """Overhang [m] of each facet from a number or {surface name: metres}."""
    if isinstance(overhang, Mapping):
        unknown = sorted(set(overhang) - set(roof.groups))
        if unknown:
            raise ScenarioError(
                f"{roof.source}: overhang for surface {unknown[0]!r}: the mesh's "
                f"surfaces are {', '.join(map(repr, roof.groups))}"
            )
        by_group = np.array([float(overhang.get(g, 0.0)) for g in roof.groups])
    else:
        by_group = np.full(len(roof.groups), float(overhang))
    if not np.all(np.isfinite(by_group) & (np.abs(by_group) < 100.0)):
        raise ScenarioError(f"overhang = {overhang!r}: allowed -100 < metres < 100")
    return by_group[roof.facet_group]


def _block(lattice, r, dy, dz, nx, ny, nz):
    """(N, 3) lattice sites (across, up-slope, height) from the pack corner, and k."""
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    if lattice == "hcp":
        a = r + 2.0 * r * i + r * ((j + k) % 2)
        s = r + dy * j + (r / math.sqrt(3.0)) * (k % 2)
    else:
        a, s = r + 2.0 * r * i, r + dy * j
    return np.stack([a, s, r + dz * k], axis=1).astype(np.float64), k


def _fill_facet(roof, f, r, lattice, nz, depth, overhang, jitter, rng):
    """Kept lattice sites (M, 3), their jittered offsets and fields on facet f."""
    dy, dz, _ = lattice_steps(lattice, r)
    region = facet_region(roof, f, r, overhang, depth)
    lo, hi = region.bounds()
    width, span = hi - lo
    hcp = lattice == "hcp"
    ny = (
        math.floor(
            (span - 2.0 * r - (r / math.sqrt(3.0) if hcp and nz > 1 else 0.0)) / dy
            + 1e-9
        )
        + 1
    )
    shift = r if hcp and (ny > 1 or nz > 1) else 0.0
    nx = math.floor((width - shift) / (2.0 * r) + 1e-9)
    if nx < 1 or ny < 1:
        return None
    sites, k = _block(lattice, r, dy, dz, nx, ny, nz)
    sites[:, 0] += lo[0] + 0.5 * (width - (2.0 * r * nx + shift))
    sites[:, 1] += lo[1]
    # drawn for the whole block, as lattice_local does, then filtered
    jit = rng.uniform(-1.0, 1.0, size=sites.shape) * jitter * r
    # a site's footprint depends on its column and its layer's parity only
    nxy = nx * ny
    patterns = 2 if hcp and nz > 1 else 1
    ok_of = np.zeros((patterns, nxy), dtype=np.bool_)
    fields_of = np.zeros((patterns, nxy, 3))
    for pat in range(patterns):
        foot = sites[pat * nxy : (pat + 1) * nxy, :2]
        ok_of[pat] = footprint_ok(region, foot)
        fields_of[pat, ok_of[pat]] = np.stack(
            footprint_fields(region, foot[ok_of[pat]]), axis=1
        )
    pat, col = (k % patterns), np.arange(len(sites)) % nxy
    keep = ok_of[pat, col]
    keep[keep] = seam_ok(region, sites[keep], r)
    fields = fields_of[pat, col]
    sel = np.flatnonzero(keep)
    top = r + dz * (nz - 1) + r
    h = sites[sel, 2]
    u_depth = (h - r) / (dz * (nz - 1)) if nz > 1 else np.zeros(len(sel))
    free = np.minimum(top - h, fields[sel, 2])
    return sites[sel], jit[sel], fields[sel, 0], fields[sel, 1], u_depth, free


def _cell(roof, base: float, dims: int, max_cells: float = 4.0e6) -> float:
    """A grid cell [m] of at least ``base``, coarse enough for <= max_cells cells."""
    extent = np.maximum(np.ptp(roof.vertices, axis=0)[:dims], base)
    return max(base, float(np.prod(extent) / max_cells) ** (1.0 / dims))


def _too_close(x, facet, roof, r) -> NDArray[np.bool_]:
    """Whether a triangle of another facet is within r of each centre."""
    cell = _cell(roof, 2.0 * r, 3)
    grid = build_grid(roof.vertices, roof.triangles, cell, reach=r)
    pi, ti = candidate_pairs(grid, cell, x)
    other = roof.tri_facet[ti] != facet[pi]
    pi, ti = pi[other], ti[other]
    c = roof.vertices[roof.triangles[ti]]
    d2, _ = point_triangle_d2(x[pi], c[:, 0], c[:, 1], c[:, 2])
    close = np.zeros(len(x), dtype=np.bool_)
    close[pi[d2 < (r * (1.0 - 1e-9)) ** 2]] = True
    return close


def _seam_losers(x, facet, rank, d_min) -> NDArray[np.bool_]:
    """Centres that yield to a kept centre of a higher-ranked facet within d_min."""
    pairs = cKDTree(x).query_pairs(d_min, output_type="ndarray")
    pairs = pairs[facet[pairs[:, 0]] != facet[pairs[:, 1]]]
    lose = np.zeros(len(x), dtype=np.bool_)
    if len(pairs) == 0:
        return lose
    hi_first = rank[facet[pairs[:, 0]]] < rank[facet[pairs[:, 1]]]
    winner = np.where(hi_first, pairs[:, 0], pairs[:, 1])
    loser = np.where(hi_first, pairs[:, 1], pairs[:, 0])
    for f in np.argsort(rank):  # facets in rank order: winners are settled first
        mine = facet[loser] == f
        lose[loser[mine & ~lose[winner]]] = True
    return lose


def lay_snow(
    roof,
    depth: float,
    radius: float,
    lattice: str = "hcp",
    jitter: float = 0.02,
    rng: np.random.Generator | None = None,
    overhang: float | Mapping[str, float] = 0.0,
) -> LaidSnow:
    """S1 on a mesh roof: lattice snow on every roof facet (module docstring).

    roof     : TriangleRoof
    depth    : float  snowpack.depth, along each facet's normal [m] (>= 2 r)
    radius   : float  particle radius r [m]
    lattice  : "hcp" or "cubic";  jitter : fraction of r per axis, as S1's
    rng      : numpy Generator (default: seeded 0); draws as lattice_local does
    overhang : [m] past every eave, or {surface name: metres} (others 0);
               negative: the snow stops that far short of the eave
    """
    _check(depth, radius, lattice, jitter)
    rng = np.random.default_rng(0) if rng is None else rng
    per_facet = _overhangs(roof, overhang)
    dy, dz, volume = lattice_steps(lattice, radius)
    nz = math.floor((depth - 2.0 * radius) / dz + 1e-9) + 1
    area = float(roof.facet_area[roof.facet_is_roof].sum())
    estimate = area * depth / volume
    if estimate > MAX_PARTICLES:
        raise ScenarioError(
            f"{roof.source}: snow {depth:g} m deep on {area:.4g} m^2 of roof "
            f"would be about {estimate:.3g} particles of radius {radius:g} m; "
            f"at most {MAX_PARTICLES:,}: check roof.mesh_scale (metres per mesh "
            "unit), snowpack.depth and snowpack.radius"
        )
    order = roof.roof_facets[
        np.argsort(-roof.facet_area[roof.roof_facets], kind="stable")
    ]
    rank = np.full(roof.n_facets, roof.n_facets, dtype=np.int64)
    rank[order] = np.arange(len(order))
    parts = []
    for f in order:
        got = _fill_facet(
            roof, f, radius, lattice, nz, depth, per_facet[f], jitter, rng
        )
        if got is not None:
            parts.append((f, *got))
    if not parts:
        raise ScenarioError(
            f"{roof.source}: no roof surface is wide enough for one particle of "
            f"radius {radius:g} m"
        )
    facet = np.concatenate([np.full(len(p[1]), p[0], np.int32) for p in parts])
    local = np.concatenate([p[1] for p in parts])
    jit = np.concatenate([p[2] for p in parts])
    ua, us, ud, free = (np.concatenate([p[i] for p in parts]) for i in (3, 4, 5, 6))
    moved = local + jit
    moved[:, 2] = np.maximum(moved[:, 2], radius)  # never below r off the plane
    x = (
        roof.facet_point[facet]
        + moved[:, :1] * roof.facet_across[facet]
        - moved[:, 1:2] * roof.facet_downslope[facet]
        + moved[:, 2:3] * roof.facet_normal[facet]
    )
    drop = blocked_from_above(
        roof.vertices,
        roof.triangles,
        roof.tri_facet,
        x,
        facet,
        _cell(roof, 2 * radius, 2),
    )
    drop |= _too_close(x, facet, roof, radius)
    keep = np.flatnonzero(~drop)
    d_min = 2.0 * radius * (1.0 - math.sqrt(3.0) * jitter)
    lose = _seam_losers(x[keep], facet[keep], rank, d_min)
    keep = keep[~lose]
    return LaidSnow(
        x=np.ascontiguousarray(x[keep]),
        facet=facet[keep],
        group=roof.facet_group[facet[keep]].astype(np.int32),
        local=local[keep],
        u_across=ua[keep],
        u_slope=us[keep],
        u_depth=np.clip(ud[keep], 0.0, 1.0),
        free_distance=free[keep],
        radius=float(radius),
        volume=float(volume),
        layers=int(nz),
    )
