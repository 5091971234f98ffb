"""The eaves of a mesh roof in plan: which face owns each, which way is out.

A mesh roof's :class:`~snowslide.roof.faces.RoofGeometry` lists its eave lines
(``eave_segments``, the open lower edges of roof faces) but not the face each
belongs to. The readers downstream of a run (hazard, camera, plots) need it:
the snow leaving an eave flies away from the face that owns it, so throw
distance is measured in plan from the nearest eave, along the horizontal
normal of that eave that points away from its face (DESIGN §12; on the
built-in roofs that is ``y`` beyond ``y = 0``, DESIGN §1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from snowslide.roof.faces import RoofGeometry

TIE = 1e-6  # eaves within this fraction of the longest count as equally long
# a wall under an eave (wall_setbacks): its normal's level part at least this
# (within 25 deg of level), facing within 25 deg of the eave's outward normal,
# and no more than FLUSH [m] out past the eave line
UPRIGHT = math.cos(math.radians(25.0))
FACING = math.cos(math.radians(25.0))
FLUSH = 0.01


@dataclass(frozen=True)
class Eaves:
    """The eave lines of a roof in plan, one row per eave segment.

    a, b     : (E, 2) float64 [m]  ends of the segment in plan (x, y)
    height   : (E,)   float64 [m]  mean z of its ends
    face     : (E,)   int64        the roof face that owns it
    outward  : (E, 2) float64 [-]  horizontal unit normal, away from that face
    along    : (E, 2) float64 [-]  horizontal unit tangent, ``outward`` turned
               by -90 deg (the built-in roof's +x for its +y eave)
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    height: NDArray[np.float64]
    face: NDArray[np.int64]
    outward: NDArray[np.float64]
    along: NDArray[np.float64]

    @property
    def length(self) -> NDArray[np.float64]:
        return np.linalg.norm(self.b - self.a, axis=1)

    def __len__(self) -> int:
        return int(self.a.shape[0])

    def nearest(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """(M,) index of the eave nearest to each plan point (M, 2) [m]."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        d = self.b - self.a  # (E, 2)
        rel = xy[:, None, :] - self.a[None]  # (M, E, 2)
        s = np.clip(
            np.einsum("mek,ek->me", rel, d) / np.maximum((d * d).sum(axis=1), 1e-300),
            0.0,
            1.0,
        )
        gap = rel - s[..., None] * d[None]
        return np.argmin((gap * gap).sum(axis=2), axis=1)

    def throw(
        self, xy: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Distance beyond the nearest eave, outward [m], and that eave (M,)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        k = self.nearest(xy)
        return np.einsum("mk,mk->m", xy - self.a[k], self.outward[k]), k

    def along_eave(self, xy: NDArray[np.float64], k: NDArray[np.int64]):
        """(M,) position along eave ``k`` from its middle, in ``along`` [m]."""
        mid = 0.5 * (self.a[k] + self.b[k])
        return np.einsum("mk,mk->m", np.asarray(xy).reshape(-1, 2) - mid, self.along[k])

    def main(self) -> int:
        """The main eave: the longest; among equally long ones the one whose
        outward normal is nearest +y (the built-in roofs' first eave, DESIGN §1)."""
        length = self.length
        tied = np.flatnonzero(length >= (1.0 - TIE) * length.max())
        return int(tied[np.argmax(self.outward[tied, 1])])


def eaves(roof: RoofGeometry) -> Eaves:
    """The eaves of ``roof`` (a mesh or a built-in roof) with owners and normals.

    Each eave segment lies on an edge of a triangle of its own face, so its
    owner is the roof face with a triangle edge nearest the segment's middle.
    Raises ValueError naming the problem if the roof has no eave.
    """
    seg = np.asarray(roof.eave_segments, dtype=np.float64).reshape(-1, 2, 3)
    if len(seg) == 0:
        raise ValueError("the roof has no eave (no open lower edge of a roof face)")
    if roof.is_mesh:
        face = _owners(roof, seg)
    else:  # built-in: eave_segments are the faces' eave edges, one per face
        face = np.arange(len(seg), dtype=np.int64)
    a, b = seg[:, 0, :2], seg[:, 1, :2]
    d = b - a
    n = np.stack([d[:, 1], -d[:, 0]], axis=1)
    down = -roof.up[face, :2]  # the face's downslope, in plan
    short = np.linalg.norm(n, axis=1) < 1e-12
    n[short] = down[short]
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    n *= np.where(np.einsum("ek,ek->e", n, down) < 0.0, -1.0, 1.0)[:, None]
    along = np.stack([n[:, 1], -n[:, 0]], axis=1)
    return Eaves(a, b, seg[:, :, 2].mean(axis=1), face, n, along)


def wall_setbacks(roof: RoofGeometry, lines: Eaves) -> NDArray[np.float64]:
    """(E,) horizontal distance [m] from each eave in to the wall under it,
    NaN where none stands there: the nearest of the faces that hold no snow,
    stand upright (normal within :data:`UPRIGHT` of level) and face the way
    the eave does, that reach below the eave, lie behind it or flush and
    overlap it along its length."""
    out = np.full(len(lines), np.nan)
    for w in roof.wall_faces:
        n = roof.normal[w]
        level = math.hypot(n[0], n[1])
        if level < UPRIGHT:
            continue
        nxy = n[:2] / level
        pts = roof.face_points(int(w))
        for e in range(len(lines)):
            if nxy @ lines.outward[e] < FACING or pts[:, 2].min() >= lines.height[e]:
                continue
            mid = 0.5 * (lines.a[e] + lines.b[e])
            back = float((mid - pts[0, :2]) @ nxy)  # the eave's distance out
            if back < -FLUSH:
                continue
            s = (pts[:, :2] - mid) @ lines.along[e]  # overlap along the eave
            half = 0.5 * float(lines.length[e])
            if s.max() <= -half or s.min() >= half:
                continue
            if not back >= out[e]:  # NaN: none yet
                out[e] = max(back, 0.0)
    return out


def _owners(roof: RoofGeometry, seg: NDArray[np.float64]) -> NDArray[np.int64]:
    keep = roof.face_is_roof[roof.tri_face]
    tri, face = roof.tri[keep], roof.tri_face[keep]
    p = np.concatenate([tri, tri], axis=1)[:, :4]  # corners 0 1 2 0
    a = p[:, :3].reshape(-1, 3)  # (3T, 3) edge starts
    d = (p[:, 1:] - p[:, :3]).reshape(-1, 3)  # edge vectors
    edge_face = np.repeat(face, 3)
    mid = seg.mean(axis=1)  # (E, 3)
    rel = mid[:, None, :] - a[None]
    s = np.clip(
        np.einsum("mek,ek->me", rel, d) / np.maximum((d * d).sum(axis=1), 1e-300),
        0.0,
        1.0,
    )
    gap = rel - s[..., None] * d[None]
    return edge_face[np.argmin((gap * gap).sum(axis=2), axis=1)].astype(np.int64)


def pitch_deg(roof: RoofGeometry, face: int) -> float:
    """Tilt of a face from level [deg]."""
    return math.degrees(math.asin(min(1.0, abs(float(roof.up[face, 2])))))
