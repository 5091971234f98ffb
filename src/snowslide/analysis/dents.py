"""The dents the snow left in the ground's snow cover, as a height field on a
plan grid, for the render and the USD export (DESIGN §5).

A snow cover (``ground.kind = "snow"``) compacts plastically under a
particle pressed into it and stays compacted when the particle leaves or its
block breaks up (``physics.ground``: the State's ground_dent). Frames do not
carry that dent; they carry each particle's centre and radius, from which it
is read here: wherever a particle's sphere bottom ``z - r`` has been below
``z = 0`` by more than :data:`DENT_THRESHOLD`, the cover under it is pushed
down to the sphere's lower surface, over the disc of radius ``sqrt(r^2 -
(r - d)^2)`` of a sphere sunk ``d <= r`` into it (of radius ``r`` where it
is sunk deeper). The field is the deepest over every frame up to the one
drawn, less the cover's spikes between particles (:func:`_level`). What it
cannot tell from the frames: the elastic part of a particle's sinking, which
springs back when it leaves (at most the cover's yield force over its
stiffness, 9 mm for a default particle), is drawn as dent too, and a particle
that pressed deeper between two frames than at either leaves the shallower
of the two.

A rigid ground (paved, frozen) has no dents: :func:`run_dents` gives none.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from snowslide.io.frames import frame_paths, load_arrays
from snowslide.io.geometry import load_ground_kind
from snowslide.surface import Mesh

# [m] a sphere bottom this far below z = 0 dents the cover: ten times the
# elastic give of a default particle resting on the cover alone (m g / k =
# 0.4 mm), and under a pixel of the default view at the house (about 1.2 cm),
# so the drawn dents are the ones the deposit pressed, not its weight's give
DENT_THRESHOLD = 0.005
# [m] the grid's spacing at most, and at most 2/3 of the sunk particles'
# median radius: a default particle's footprint (r = 7.5 cm) spans three
# cells, each about four pixels of the default view at the house
DENT_CELL = 0.05
CELLS_PER_RADIUS = 1.5
# [m] a field deeper than the last one published by less than this
# everywhere is that one: a deposit creeping a fraction of a millimetre a
# frame would make each frame a new field (a new USD sample) to no eye
DENT_RESOLUTION = 0.001
MAX_NODES = 1 << 22  # a larger deposit takes coarser cells (32 MB a field)
BORDER = 2  # flat nodes kept round the dents, so the field's rim is level
BATCH = 1 << 15  # spheres stamped at once (their (P, k, k) temporaries)


@dataclass(frozen=True)
class DentField:
    """The cover's surface over a plan rectangle, at the nodes of a grid.

    origin : (2,) float64     [m] plan position of node [0, 0], a multiple
                              of ``cell`` (the fields of one run share nodes)
    cell   : float            [m] node spacing
    height : (ny, nx) float64 [m] <= 0, the cover's surface at node [i, j],
                              plan position ``origin + (j, i) * cell``; the
                              outer BORDER rings of nodes are 0
    """

    origin: NDArray[np.float64]
    cell: float
    height: NDArray[np.float64]

    @property
    def depth(self) -> float:
        """[m] the deepest dent."""
        return float(-self.height.min())

    @property
    def corners(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """[m] the plan rectangle's lower-left and upper-right corners."""
        ny, nx = self.height.shape
        return self.origin, self.origin + self.cell * np.array([nx - 1, ny - 1])

    def on(self, other: DentField) -> NDArray[np.float64]:
        """This field's heights at ``other``'s nodes (0 beyond this field);
        both of one run (:func:`dent_fields`), the same ``cell``."""
        out = np.zeros_like(other.height)
        j0, i0 = np.rint((self.origin - other.origin) / other.cell).astype(int)
        ny, nx = self.height.shape
        a, b = max(i0, 0), max(j0, 0)
        c = min(i0 + ny, out.shape[0])
        d = min(j0 + nx, out.shape[1])
        if a < c and b < d:
            out[a:c, b:d] = self.height[a - i0 : c - i0, b - j0 : d - j0]
        return out


def sunk(x: NDArray[np.float64], radius: NDArray[np.float64]) -> NDArray[np.bool_]:
    """(N,) bool: particles at ``x`` (N, 3) [m] of ``radius`` (N,) [m] whose
    sphere bottom is more than DENT_THRESHOLD below z = 0."""
    return x[:, 2] - radius < -DENT_THRESHOLD


def stamp(
    height: NDArray[np.float64],
    origin: NDArray[np.float64],
    cell: float,
    x: NDArray[np.float64],
    radius: NDArray[np.float64],
) -> None:
    """Lower ``height`` (a field's nodes, see :class:`DentField`) in place to
    the lower surface ``z - sqrt(r^2 - rho^2)`` of each sphere (``x`` (P, 3)
    [m], ``radius`` (P,) [m]) within its radius ``rho < r`` in plan."""
    if len(x) == 0:
        return
    k = int(np.ceil(2.0 * radius.max() / cell)) + 2  # nodes a footprint spans
    steps = np.arange(k)
    for lo in range(0, len(x), BATCH):  # (P, k, k) temporaries in batches
        c, r = x[lo : lo + BATCH], radius[lo : lo + BATCH]
        first = np.floor((c[:, :2] - r[:, None] - origin) / cell).astype(np.int64)
        j = first[:, 0, None, None] + steps[None, None, :]  # (P, 1, k)
        i = first[:, 1, None, None] + steps[None, :, None]  # (P, k, 1)
        dx = origin[0] + j * cell - c[:, 0, None, None]
        dy = origin[1] + i * cell - c[:, 1, None, None]
        rho2 = dx * dx + dy * dy  # (P, k, k)
        r2 = (r * r)[:, None, None]
        surface = c[:, 2, None, None] - np.sqrt(np.maximum(r2 - rho2, 0.0))
        hit = (rho2 < r2) & (surface < 0.0)
        ii, jj = np.broadcast_arrays(i, j)
        np.minimum.at(height, (ii[hit], jj[hit]), surface[hit])


def dent_fields(
    frames: Iterable[tuple[NDArray[np.float64], NDArray[np.float64]]],
    at: Sequence[int],
) -> list[DentField | None]:
    """The cover's dent field after each frame position in ``at``.

    frames : the run's frames in order, ``(x (N, 3) [m], radius (N,) [m])``
             each, from frame 0 on; read up to ``max(at)`` only
    at     : frame positions (any order)
    Returns: per entry of ``at``, the field over the dents made in frames 0
             to it (cropped to them and BORDER flat nodes), None where there
             are none yet; fields of one call share their nodes, and a field
             no more than DENT_RESOLUTION deeper than the one before it in
             frame order is that same object
    """
    if not len(at):
        return []
    last = max(at)
    # pass 1: the sunk particles of each frame, those that moved since they
    # were last stamped (a deposit at rest stamps once)
    stamps: list[tuple[NDArray, NDArray]] = []
    stamped: NDArray | None = None
    for k, (x, radius) in enumerate(frames):
        if k > last:
            break
        x = np.asarray(x, dtype=np.float64)
        radius = np.broadcast_to(np.asarray(radius, np.float64), (len(x),))
        if stamped is None or len(stamped) != len(x):
            stamped = np.full((len(x), 3), np.nan)
        new = sunk(x, radius) & (stamped != x).any(axis=1)
        stamped[new] = x[new]
        stamps.append((x[new], radius[new]))
    grid = _grid([s for s in stamps if len(s[0])])
    if grid is None:
        return [None] * len(at)
    origin, cell, shape, r_median = grid
    fields: dict[int, DentField | None] = {}
    wanted = set(at)
    height = np.zeros(shape)
    shown = height.copy()  # the heights of the field last published
    field: DentField | None = None
    for k, (x, radius) in enumerate(stamps):
        if len(x):
            stamp(height, origin, cell, x, radius)
        if k in wanted:
            if (height < shown - DENT_RESOLUTION).any() or (
                field is None and (height < 0).any()
            ):
                field = _cropped(height, origin, cell, r_median)
                shown[...] = height
            fields[k] = field
    return [fields.get(k) for k in at]


def _grid(
    stamps: list[tuple[NDArray, NDArray]],
) -> tuple[NDArray[np.float64], float, tuple[int, int], float] | None:
    """(origin [m], cell [m], (ny, nx), the stamps' median radius [m]) of the
    nodes under every stamp, with BORDER flat nodes round them; None
    without stamps."""
    if not stamps:
        return None
    x = np.concatenate([s[0] for s in stamps])
    r = np.concatenate([s[1] for s in stamps])
    r_median = float(np.median(r))
    cell = min(DENT_CELL, r_median / CELLS_PER_RADIUS)
    lo = (x[:, :2] - r[:, None]).min(axis=0)
    hi = (x[:, :2] + r[:, None]).max(axis=0)
    while True:
        origin = (np.floor(lo / cell) - BORDER) * cell
        n = np.ceil((hi - origin) / cell).astype(int) + BORDER + 1
        if n[0] * n[1] <= MAX_NODES:
            return origin, cell, (int(n[1]), int(n[0])), r_median
        cell *= 1.25


def _cropped(height: NDArray, origin: NDArray, cell: float, radius: float) -> DentField:
    """The part of ``height`` over its dents, with BORDER flat nodes round,
    levelled (:func:`_level`) for particles of ``radius`` [m]."""
    rows = np.flatnonzero((height < 0).any(axis=1))
    cols = np.flatnonzero((height < 0).any(axis=0))
    i0 = max(rows[0] - BORDER, 0)
    j0 = max(cols[0] - BORDER, 0)
    i1, j1 = rows[-1] + BORDER + 1, cols[-1] + BORDER + 1
    part = _level(height[i0:i1, j0:j1], radius / cell)
    return DentField(origin + cell * np.array([j0, i0]), cell, part)


def _level(height: NDArray, nodes: float) -> NDArray:
    """``height`` without the spikes of cover narrower than a particle:
    between buried spheres the sampled surface rises to the bottoms of the
    spheres above them, a spike a node or two across, where the cover is
    pressed down as a whole. A grey opening with a disc of ``nodes`` radius
    (at least one) lowers every peak narrower than the disc to the dents
    round it and leaves a lone sphere's dent as it is (a bowl whose every
    node is the deepest of some disc that holds it), and what is level."""
    from scipy.ndimage import grey_opening

    n = max(int(nodes), 1)
    i, j = np.mgrid[-n : n + 1, -n : n + 1]
    disc = i * i + j * j <= max(nodes, 1.0) ** 2
    return grey_opening(height, footprint=disc, mode="nearest")


def run_dents(
    run_dir: str | Path, at: Sequence[int], ground: str | None = None
) -> list[DentField | None]:
    """:func:`dent_fields` of a run folder's frames (positions in
    ``frame_paths``); all None where the ground is not a snow cover.

    ground : the run's ground kind (default: read from the run folder)
    """
    ground = load_ground_kind(run_dir) if ground is None else ground
    if ground != "snow" or not len(at):
        return [None] * len(at)
    paths = frame_paths(run_dir)[: max(at) + 1]
    frames = (load_arrays(p, ("x", "radius")) for p in paths)
    return dent_fields(((f["x"], f["radius"]) for f in frames), at)


def dent_mesh(field: DentField, topology: DentField | None = None) -> Mesh:
    """The cover's surface over the field's rectangle as triangles, facing up.

    Cells with a dented corner are two triangles each, with vertex normals
    of the field's slope; each row's runs of flat cells are one level quad
    (two triangles) with normals straight up, on vertices of their own (the
    runs' edges are all at z = 0, so they meet the dented cells without a
    gap). ``topology``: a field of the same run covering this one (a later
    frame's): the mesh takes its rectangle and triangles, and this field's
    heights, so every frame's mesh has the same faces (an animation).
    """
    topo = field if topology is None else topology
    h = field.height if topology is None else field.on(topology)
    ny, nx = topo.height.shape
    dented = topo.height < 0
    cell_dented = (dented[:-1, :-1] | dented[:-1, 1:] | dented[1:, :-1]
                   | dented[1:, 1:])  # fmt: skip
    node = np.arange(ny * nx).reshape(ny, nx)
    ci, cj = np.nonzero(cell_dented)
    n00, n01 = node[ci, cj], node[ci, cj + 1]
    n10, n11 = node[ci + 1, cj], node[ci + 1, cj + 1]
    tris = np.concatenate([np.column_stack([n00, n01, n11]),
                           np.column_stack([n00, n11, n10])])  # fmt: skip
    used, faces = np.unique(tris, return_inverse=True)
    faces = faces.reshape(-1, 3)
    gy, gx = np.gradient(h, topo.cell)
    normals = np.column_stack([-gx.ravel()[used], -gy.ravel()[used],
                               np.ones(len(used))])  # fmt: skip
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    iu, ju = np.divmod(used, nx)
    vertices = np.column_stack([topo.origin[0] + ju * topo.cell,
                                topo.origin[1] + iu * topo.cell,
                                h.ravel()[used]])  # fmt: skip
    # runs of flat cells along each row: start and end (exclusive) columns
    flat = np.zeros((ny - 1, nx + 1), dtype=np.int8)
    flat[:, 1:-1] = ~cell_dented
    edges = np.diff(flat, axis=1)
    ri, rj0 = np.nonzero(edges == 1)
    _, rj1 = np.nonzero(edges == -1)
    x0, x1 = topo.origin[0] + rj0 * topo.cell, topo.origin[0] + rj1 * topo.cell
    y0, y1 = topo.origin[1] + ri * topo.cell, topo.origin[1] + (ri + 1) * topo.cell
    quads = np.stack([np.column_stack([x0, y0]), np.column_stack([x1, y0]),
                      np.column_stack([x1, y1]), np.column_stack([x0, y1])],
                     axis=1).reshape(-1, 2)  # fmt: skip
    base = len(vertices) + 4 * np.arange(len(ri))[:, None]
    quad_faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]])
    return Mesh(
        np.concatenate([vertices, np.column_stack([quads, np.zeros(len(quads))])]),
        np.concatenate([faces, quad_faces]).astype(np.int64),
        np.concatenate([normals, np.tile([0.0, 0.0, 1.0], (len(quads), 1))]),
    )


def ground_meshes(
    run_dir: str | Path, at: Sequence[int], ground: str | None = None
) -> list[Mesh | None]:
    """The dented cover's surface after each frame of ``at`` (positions in
    ``frame_paths``), all with the triangles of the last one's
    (:func:`dent_mesh`), so that only the points change from frame to
    frame; None before the first dent, and for a ground that is no snow
    cover (then every entry)."""
    fields = run_dents(run_dir, at, ground)
    present = [(k, f) for k, f in zip(at, fields, strict=True) if f is not None]
    if not present:
        return [None] * len(at)
    final = max(present, key=lambda kf: kf[0])[1]
    meshes: dict[int, Mesh] = {}
    out: list[Mesh | None] = []
    for f in fields:
        if f is not None and id(f) not in meshes:
            meshes[id(f)] = dent_mesh(f, final)
        out.append(None if f is None else meshes[id(f)])
    return out
