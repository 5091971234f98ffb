"""Roof geometry of a run: finite plane faces, or a triangle mesh (DESIGN §1, §4, §11).

World frame: z up. Built-in roofs: the eave line runs along x; the first face
descends toward +y with its eave at y = 0, z = eave_height; a gable adds a
second face that shares the ridge and descends toward -y. A mesh roof's faces
are the mesh's flat surfaces (facets): each keeps its frame (origin at the
lower corner of its bounding rectangle in the facet plane, ``up`` the slope,
``across`` level, ``normal`` out of the snow side) and its triangles, which
the contact uses. This module knows nothing of the scenario schema: ``scene``
builds a :class:`RoofGeometry` from it, the run writes it into its folder
(``io.geometry``), and everything downstream reads it from there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np
from numpy.typing import NDArray

# point-triangle pairs per pass of RoofGeometry.over_triangles (~100 MB of
# work arrays at most)
PAIRS = 1 << 20
# [m] a built-in house's walls stop this far under the roof's plane (the roof
# deck on them): far enough that no particle on the roof reaches a wall's top
# edge, where it would tie with the roof for its contact
WALL_GAP = 0.04
# [m] a wall's corners this close to its lowest are its foot (wall_lines)
WALL_FOOT = 0.05
# [m] a built-in house's walls reach this far under the ground (their
# footing): snow pressed into a soft ground at a wall's foot meets the wall's
# face, not its bottom edge, which would push it down through the ground
WALL_FOOTING = 0.5


@dataclass(slots=True, frozen=True)
class RoofGeometry:
    """Finite plane faces, one row per face.

    origin : (F, 3) float64 [m]  corner of the face at the eave, smallest x
    up     : (F, 3) float64 [-]  unit vector up the slope (eave -> ridge)
    across : (F, 3) float64 [-]  unit vector along the eave (+x)
    normal : (F, 3) float64 [-]  unit outward normal (snow side)
    length : (F,)   float64 [m]  eave to ridge along the slope
    width  : (F,)   float64 [m]  along the eave

    A mesh roof adds (empty on the built-in roofs; ``is_mesh`` tells):

    tri           : (T, 3, 3) float64 [m]  triangle corners
    tri_face      : (T,)      int64        the face (facet) of each triangle
    tri_normal    : (T, 3)    float64 [-]  unit normal of each triangle's own
                    plane, on its face's snow side
    face_is_roof  : (F,)      bool         holds snow (walls, gables: False)
    face_group    : (F,)      int64        surface of each face, into ``groups``
    groups        : (G,)      str          surface names (OBJ g/o, STL solid)
    group_material: (G,)      str          material of each surface
    eave_segments : (E, 2, 3) float64 [m]  the eave lines (open lower edges
                    of roof faces)
    """

    origin: NDArray[np.float64]
    up: NDArray[np.float64]
    across: NDArray[np.float64]
    normal: NDArray[np.float64]
    length: NDArray[np.float64]
    width: NDArray[np.float64]
    tri: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3, 3)))
    tri_face: NDArray[np.int64] = field(
        default_factory=lambda: np.zeros(0, dtype=np.int64)
    )
    tri_normal: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    face_is_roof: NDArray[np.bool_] | None = None
    face_group: NDArray[np.int64] | None = None
    groups: NDArray[np.str_] | None = None
    group_material: NDArray[np.str_] | None = None
    eave_segments: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        nf = self.n_faces
        defaults = {
            "face_is_roof": lambda: np.ones(nf, dtype=np.bool_),
            "face_group": lambda: np.arange(nf, dtype=np.int64),
            "groups": lambda: np.array([f"face{f}" for f in range(nf)], dtype=np.str_),
            "group_material": lambda: np.array(["roof"] * nf, dtype=np.str_),
            # a built-in roof's eaves: the lower edges of its roof faces
            "eave_segments": lambda: np.stack(
                [self.origin, self.origin + self.width[:, None] * self.across], axis=1
            )[self.face_is_roof],
        }
        for name, value in defaults.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value())

    @property
    def n_faces(self) -> int:
        return int(self.origin.shape[0])

    @property
    def is_mesh(self) -> bool:
        """A triangle-mesh roof (contact with its triangles), not built-in faces."""
        return int(self.tri.shape[0]) > 0

    @property
    def roof_faces(self) -> NDArray[np.int64]:
        """Indices of the faces that hold snow."""
        return np.flatnonzero(self.face_is_roof)

    @property
    def wall_faces(self) -> NDArray[np.int64]:
        """Indices of the faces that hold no snow (a house's walls)."""
        return np.flatnonzero(~self.face_is_roof)

    @property
    def is_gable(self) -> bool:
        """A built-in roof of two faces meeting at a ridge."""
        return not self.is_mesh and len(self.roof_faces) == 2

    def touches_roof(self, face: NDArray[np.integer]) -> NDArray[np.bool_]:
        """(N,) bool of contact faces (State.roof_face, -1: none): on a face
        that holds snow (a mesh's walls and gables do not)."""
        face = np.asarray(face)
        return (face >= 0) & self.face_is_roof[np.where(face >= 0, face, 0)]

    @property
    def eave_height(self) -> float:
        """z of the first face's eave [m]; a mesh: of its longest eave line."""
        if self.is_mesh:
            seg = self.eave_segments
            longest = np.argmax(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1))
            return float(seg[longest, :, 2].mean())
        return float(self.origin[0, 2])

    @property
    def eave_length(self) -> float:
        """Length of the first face's eave line [m]; a mesh: of all its eaves."""
        if self.is_mesh:
            seg = self.eave_segments
            return float(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).sum())
        return float(self.width[0])

    def local(self, face: int, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """(M, 3) world points -> (M, 3) face coordinates (across, up-slope, height)."""
        rel = points - self.origin[face]
        return np.stack(
            [rel @ self.across[face], rel @ self.up[face], rel @ self.normal[face]],
            axis=1,
        )

    def world(self, face: int, local: NDArray[np.float64]) -> NDArray[np.float64]:
        """(M, 3) face coordinates -> (M, 3) world points."""
        return (
            self.origin[face]
            + local[:, :1] * self.across[face]
            + local[:, 1:2] * self.up[face]
            + local[:, 2:3] * self.normal[face]
        )

    def ridge_height(self) -> float:
        if self.is_mesh:
            return float(self.tri[self.face_is_roof[self.tri_face]][..., 2].max())
        return float(self.origin[0, 2] + self.length[0] * self.up[0, 2])

    def corners(self, face: int) -> NDArray[np.float64]:
        """(4, 3) corners of a face [m]: eave left, eave right, ridge right, left."""
        o, a, u = self.origin[face], self.across[face], self.up[face]
        w, length = self.width[face], self.length[face]
        return np.array([o, o + w * a, o + w * a + length * u, o + length * u])

    def face_points(self, face: int) -> NDArray[np.float64]:
        """(M, 3) corners of a face [m]: a built-in face's four, a mesh
        face's triangles' corners."""
        if self.is_mesh:
            return self.tri[self.tri_face == face].reshape(-1, 3)
        return self.corners(face)

    def outlines(self) -> list[NDArray[np.float64]]:
        """(5, 2) closed x-y outline of each face (plan view); a mesh: (4, 2)
        of each roof triangle."""
        if self.is_mesh:
            tri = self.tri[self.face_is_roof[self.tri_face]]
            return [np.vstack([t, t[:1]])[:, :2] for t in tri]
        return [
            np.vstack([self.corners(f), self.corners(f)[:1]])[:, :2]
            for f in self.roof_faces
        ]

    def wall_lines(self) -> NDArray[np.float64]:
        """(W, 2, 2) the foot of each upright wall in plan [m] (x, y): the
        extent along the wall of its corners near its lowest (a mesh wall:
        of its triangles' corners); the house's outline on the ground."""
        out = []
        for f in self.wall_faces:
            n = self.normal[f]
            if math.hypot(n[0], n[1]) < 0.9:  # not upright (within 25 deg)
                continue
            pts = self.face_points(int(f))
            low = pts[pts[:, 2] <= pts[:, 2].min() + WALL_FOOT, :2]
            along = np.array([-n[1], n[0]]) / math.hypot(n[0], n[1])
            s = low @ along
            out.append(low[[int(np.argmin(s)), int(np.argmax(s))]])
        return np.array(out, dtype=np.float64).reshape(-1, 2, 2)

    def below_ridge(self, x: NDArray[np.float64], f: int) -> NDArray[np.bool_]:
        """(N,) True where a centre lies on face ``f``'s side of the vertical
        plane through its top edge (a gable's ridge, where two faces' snow
        meets)."""
        up = self.up[f]
        level = np.array([up[0], up[1], 0.0]) / math.hypot(up[0], up[1])
        ridge = self.origin[f] + self.length[f] * up
        return (np.asarray(x, dtype=np.float64) - ridge) @ level <= 0.0

    def covers(self, x: NDArray[np.float64]) -> NDArray[np.bool_]:
        """(N,) True where a centre projects inside a face and lies above its
        plane: the frames' ``on_roof`` (DESIGN §8); on a gable also where it
        lies over the ridge on the face's side of the ridge's vertical plane
        (the snow the two faces' packs hold there). A mesh: inside a roof
        triangle seen along its face's normal, above its plane."""
        if self.is_mesh:
            return self._covers_mesh(np.asarray(x, dtype=np.float64))
        inside = np.zeros(len(x), dtype=np.bool_)
        for f in self.roof_faces:
            loc = self.local(f, x)
            below_top = loc[:, 1] <= self.length[f]
            if self.is_gable:  # the wedge over the ridge is roof too
                below_top |= self.below_ridge(x, f)
            inside |= (
                (loc[:, 0] >= 0.0)
                & (loc[:, 0] <= self.width[f])
                & (loc[:, 1] >= 0.0)
                & below_top
                & (loc[:, 2] > 0.0)
            )
        return inside

    def inside_house(self, x: NDArray[np.float64]) -> NDArray[np.bool_]:
        """(N,) True where a centre lies inside a built-in house's solid: above
        the ground, behind every wall (inside its outward normal) and under
        every roof face's plane. All False where the roof has no walls."""
        if self.is_mesh:
            raise ValueError("inside_house: a mesh roof's house is its own mesh")
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        walls = self.wall_faces
        if len(walls) == 0:
            return np.zeros(len(x), dtype=np.bool_)
        inside = x[:, 2] > 0.0
        for f in walls:
            inside &= (x - self.origin[f]) @ self.normal[f] < 0.0
        for f in self.roof_faces:
            inside &= (x - self.origin[f]) @ self.normal[f] < 0.0
        return inside

    def _covers_mesh(self, x: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self.over_triangles(x, self.face_is_roof[self.tri_face])

    def over_triangles(
        self, x: NDArray[np.float64], keep: NDArray[np.bool_]
    ) -> NDArray[np.bool_]:
        """(M,) True where a centre of ``x`` (M, 3) lies inside one of the
        triangles ``keep`` (T,) seen along the triangle's normal, and above
        its plane (on its face's snow side); either winding."""
        x = np.asarray(x, dtype=np.float64).reshape(-1, 3)
        tri = self.tri[keep]
        n = self._tri_normals()[keep]  # (T, 3), each on its face's snow side
        a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
        # inward edge normals in each triangle's plane, whatever its winding
        wind = np.sign(np.einsum("tk,tk->t", np.cross(b - a, c - a), n))[:, None]
        e = [wind * np.cross(n, b - a), wind * np.cross(n, c - b),
             wind * np.cross(n, a - c)]  # fmt: skip
        corners = (a, b, c)
        inside = np.zeros(len(x), dtype=np.bool_)
        step = max(1, PAIRS // max(len(tri), 1))  # points per pass
        for lo in range(0, len(x), step):
            p = x[lo : lo + step, None, :]  # (M, 1, 3)
            ok = np.einsum("mtk,tk->mt", p - a, n) > 0.0
            for k in range(3):
                ok &= np.einsum("mtk,tk->mt", p - corners[k], e[k]) >= 0.0
            inside[lo : lo + step] = ok.any(axis=1)
        return inside

    def _tri_normals(self) -> NDArray[np.float64]:
        """(T, 3) unit normals of the triangles (their own planes), turned to
        their faces' snow side; computed when a file lacks them."""
        if len(self.tri_normal) == len(self.tri):
            return self.tri_normal
        t = self.tri
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        n /= np.linalg.norm(n, axis=1)[:, None]
        turn = np.sign(np.einsum("tk,tk->t", n, self.normal[self.tri_face]))
        return n * np.where(turn == 0.0, 1.0, turn)[:, None]

    def arrays(self) -> dict[str, NDArray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_arrays(cls, arrays: dict[str, NDArray]) -> RoofGeometry:
        """From :meth:`arrays` (a geometry.npz); fields a file lacks get
        their defaults (a run of the built-in roofs before mesh roofs)."""
        dtypes = {"tri_face": np.int64, "face_is_roof": np.bool_,
                  "face_group": np.int64, "groups": np.str_,
                  "group_material": np.str_}  # fmt: skip
        return cls(
            **{
                f.name: np.ascontiguousarray(
                    arrays[f.name], dtype=dtypes.get(f.name, np.float64)
                )
                for f in fields(cls)
                if f.name in arrays
            }
        )


def planar_roof(
    shape: str,
    pitch_deg: float,
    length: float,
    width: float,
    eave_height: float,
    overhang: float | None = None,
    material: str = "roof",
) -> RoofGeometry:
    """The faces of a ``"shed"`` (one face) or ``"gable"`` (two) roof, of
    ``material`` (``group_material``: how readers draw it), and with
    ``overhang`` [m] the walls of the house under it (:func:`house_walls`)."""
    th = math.radians(pitch_deg)
    c, s = math.cos(th), math.sin(th)
    length, width, h = float(length), float(width), float(eave_height)
    origins = [(-width / 2, 0.0, h)]
    ups = [(0.0, -c, s)]
    normals = [(0.0, s, c)]
    if shape == "gable":
        origins.append((-width / 2, -2.0 * length * c, h))
        ups.append((0.0, c, s))
        normals.append((0.0, -s, c))
    nf = len(origins)
    faces = {
        "origin": np.array(origins, dtype=np.float64),
        "up": np.array(ups, dtype=np.float64),
        "across": np.tile(np.array([1.0, 0.0, 0.0]), (nf, 1)),
        "normal": np.array(normals, dtype=np.float64),
        "length": np.full(nf, length),
        "width": np.full(nf, width),
    }
    if overhang is None:
        return RoofGeometry(**faces, group_material=np.array([material] * nf))
    walls = house_walls(shape, th, length, width, h, float(overhang))
    nw = len(walls["origin"])
    groups = [f"face{f}" for f in range(nf)] + [f"wall{w}" for w in range(nw)]
    return RoofGeometry(
        **{k: np.concatenate([v, walls[k]]) for k, v in faces.items()},
        face_is_roof=np.array([True] * nf + [False] * nw),
        groups=np.array(groups, dtype=np.str_),
        group_material=np.array([material] * nf + ["wall"] * nw, dtype=np.str_),
    )


def house_walls(
    shape: str, th: float, length: float, width: float, h: float, overhang: float
) -> dict[str, NDArray[np.float64]]:
    """The walls of a built-in roof's house as faces (arrays as
    :class:`RoofGeometry`'s), ``overhang`` [m] in plan in from every edge of
    the roof: under each eave (a shed's high side too) and at the two ends.
    Each rises from :data:`WALL_FOOTING` under the ground and stops
    :data:`WALL_GAP` under the roof's plane; the end walls rise to the eave
    walls' height (above that, the gable's triangle lies under the roof, out
    of the snow's way).

    Raises ValueError when the overhang leaves no house under the roof."""
    c, t = math.cos(th), math.tan(th)
    run = length * c  # [m] eave to ridge in plan
    back = -2.0 * run if shape == "gable" else -run  # the far edge's y
    y0, y1 = back + overhang, -overhang  # the house's depth in plan
    x0, x1 = -width / 2 + overhang, width / 2 - overhang
    if not (y1 - y0 > 0.0 and x1 - x0 > 0.0):
        raise ValueError(
            f"roof.overhang = {overhang!r} m leaves no house under a roof "
            f"{width:g} m wide and {-back:g} m deep in plan: allowed 0 <= "
            f"overhang < {min(width, -back) / 2:g} m, or roof.walls = false"
        )
    front = h + overhang * t - WALL_GAP  # under the eave: the roof's height there
    rear = front if shape == "gable" else h + (run - overhang) * t - WALL_GAP
    x, y, z = np.eye(3)
    foot = -WALL_FOOTING
    rows = [  # origin, up, across, normal, length (height), width
        ((x0, y1, foot), z, x, y, front - foot, x1 - x0),  # under the main eave
        ((x0, y0, foot), z, x, -y, rear - foot, x1 - x0),  # under the far edge
        ((x0, y0, foot), z, y, -x, front - foot, y1 - y0),  # the two ends
        ((x1, y0, foot), z, y, x, front - foot, y1 - y0),
    ]
    keys = ("origin", "up", "across", "normal", "length", "width")
    return {k: np.array([r[i] for r in rows], dtype=np.float64)
            for i, k in enumerate(keys)}  # fmt: skip
