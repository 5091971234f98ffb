"""The pinhole camera shared by the POV-Ray renderer and the preview.

World frame of DESIGN §1 (right-handed, z up). The camera is given by explicit
vectors, so POV-Ray's pixel for a point is exactly :meth:`Camera.project`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from snowslide.roof.faces import RoofGeometry

LANDING = 0.45  # ground kept in view in front of the eave, / eave height [-]
G = 9.81  # [m/s^2] gravity (DESIGN §1)


@dataclass(frozen=True)
class Camera:
    """Perspective camera.

    location : (3,) [m]   eye point
    look_at  : (3,) [m]   point at the image centre
    hfov_deg : horizontal field of view [deg]
    """

    location: tuple[float, float, float]
    look_at: tuple[float, float, float]
    hfov_deg: float = 55.0

    def basis(self) -> tuple[NDArray, NDArray, NDArray]:
        """Unit (forward, right, up) vectors; right-handed, z is the sky."""
        forward = np.subtract(self.look_at, self.location).astype(np.float64)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        return forward, right, np.cross(right, forward)

    def screen(self, aspect: float) -> tuple[NDArray, NDArray, NDArray]:
        """POV-Ray's (direction, right, up): pixel ray = direction + u right + v up,
        u in [-1/2, 1/2] left to right, v in [-1/2, 1/2] bottom to top."""
        forward, right, up = self.basis()
        span = 2.0 * math.tan(math.radians(self.hfov_deg) / 2.0)
        return forward, right * span, up * span / aspect

    def project(
        self, points: NDArray[np.float64], width: int, height: int
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Pixel coordinates (column, row from the top) and depth of world points.

        points  : (M, 3) [m]
        Returns : (M, 2) float64 pixel coordinates, (M,) float64 depth [m] along
                  the view direction (<= 0 behind the camera)
        """
        forward, right, up = self.basis()
        span = 2.0 * math.tan(math.radians(self.hfov_deg) / 2.0)
        d = np.asarray(points, dtype=np.float64).reshape(-1, 3) - self.location
        depth = d @ forward
        safe = np.where(depth > 1e-9, depth, 1e-9)
        u = (d @ right) / (safe * span)
        v = (d @ up) / (safe * span * height / width)
        return np.stack([(u + 0.5) * width, (0.5 - v) * height], axis=1), depth


def house_box(roof: RoofGeometry) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(lo, hi) corners [m] of the roofed footprint, ground to ridge; a mesh
    roof: the bounds of its triangles (the whole house), ground up."""
    if roof.is_mesh:
        pts = roof.tri.reshape(-1, 3)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        lo[2] = 0.0
        return lo, hi
    corners = []
    for f in range(roof.n_faces):
        for a in (0.0, roof.width[f]):
            for b in (0.0, roof.length[f]):
                corners.append(roof.origin[f] + a * roof.across[f] + b * roof.up[f])
    pts = np.array(corners)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    lo[2] = 0.0
    return lo, hi


def landing_reach(roof: RoofGeometry) -> float:
    """How far [m] in front of a built-in roof's main eave (the first face's,
    y = 0) sliding snow can land: a point sliding the whole face from the
    ridge without friction, then thrown from the eave to the ground. Any
    friction, adhesion or a pack that starts below the ridge lands nearer
    (the default shed: 3.8 m against a run's farthest 3.7 m); at least
    ``LANDING`` times the eave's height."""
    f = int(roof.roof_faces[0])
    down = -roof.up[f]  # (0, cos t, -sin t) on a face descending toward +y
    v = math.sqrt(2.0 * G * float(roof.length[f]) * max(-float(down[2]), 0.0))
    h = float(roof.origin[f, 2])
    vz = -v * float(down[2])  # [m/s] downward speed at the eave
    t = (-vz + math.sqrt(vz * vz + 2.0 * G * h)) / G  # fall from the eave
    return max(v * float(down[1]) * t, LANDING * h)


def key_points(roof: RoofGeometry) -> NDArray[np.float64]:
    """(M, 3) points [m] a view must hold: the house to a snow depth above the
    ridge, and the ground in front of the eave where sliding snow lands
    (:func:`landing_reach`; a mesh roof: in front of its main eave,
    :meth:`snowslide.roof.eaves.Eaves.main`, out to ``LANDING`` times its
    height)."""
    lo, hi = house_box(roof)
    hi = hi + np.array([0.0, 0.0, 0.3])
    if roof.is_mesh:
        return np.vstack([_box_corners(lo, hi), _landing_points(roof)])
    land = np.array([lo[0], 0.0, 0.0]), np.array([hi[0], landing_reach(roof), 0.0])
    return np.vstack([_box_corners(lo, hi), _box_corners(*land)])


def _box_corners(lo: NDArray, hi: NDArray) -> NDArray[np.float64]:
    return np.array(
        [
            (a, b, c)
            for a in (lo[0], hi[0])
            for b in (lo[1], hi[1])
            for c in (lo[2], hi[2])
        ]
    )


def _landing_points(roof: RoofGeometry) -> NDArray[np.float64]:
    """(4, 3) ground [m] in front of a mesh roof's main eave, out to
    ``LANDING`` times its height."""
    from snowslide.roof.eaves import eaves

    if len(roof.eave_segments) == 0:  # nothing slides off: the house only
        return np.zeros((0, 3))
    e = eaves(roof)
    k = e.main()
    out = LANDING * float(e.height[k]) * e.outward[k]
    plan = np.array([e.a[k], e.b[k], e.a[k] + out, e.b[k] + out])
    return np.column_stack([plan, np.zeros(4)])


def _view_frame(roof: RoofGeometry) -> tuple[NDArray, NDArray, float]:
    """(outward, along) horizontal unit vectors of the main eave and its z:
    the built-in roofs' (+y, +x, eave height); a mesh: its main eave's."""
    if not roof.is_mesh:
        f = int(roof.roof_faces[0])
        return np.array([0.0, 1.0]), np.array([1.0, 0.0]), float(roof.origin[f, 2])
    from snowslide.roof.eaves import eaves

    if len(roof.eave_segments) == 0:  # no open lower edge: as a built-in roof,
        # from the lowest roof corner
        low = float(roof.tri[roof.face_is_roof[roof.tri_face]][..., 2].min())
        return np.array([0.0, 1.0]), np.array([1.0, 0.0]), low
    e = eaves(roof)
    k = e.main()
    return e.outward[k], e.along[k], float(e.height[k])


def default_camera(
    roof: RoofGeometry,
    hfov_deg: float = 50.0,
    azimuth_deg: float = 40.0,
    eye_height: float = 1.15,
    margin: float = 0.05,
    aspect: float = 16.0 / 9.0,
) -> Camera:
    """A three-quarter view of the house that shows the eave where the snow
    leaves: from in front of the main eave (+y, where the snow lands) and to
    one side (+x), a little above the eave, looking at the middle of the
    house and the ground it throws snow onto, as close as frames them both.

    A mesh roof is seen the same way from its main eave: bearings and heights
    are then from that eave's outward normal toward its ``along`` direction,
    and its height.

    azimuth_deg : camera bearing from +y toward +x [deg] (0: square on to the
                  eave, 90: along it); 40 shows the eave's face and the gable
                  end's wall
    eye_height  : camera height / eave height [-]; above 1 the roof's snow
                  shows, not only its edge
    margin      : free border, fraction of the image size [-]
    """
    pts = key_points(roof)
    target = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    az = math.radians(azimuth_deg)
    outward, along, eave_z = _view_frame(roof)
    bearing = math.sin(az) * along + math.cos(az) * outward
    eye_z = eye_height * eave_z
    width, height = 1000, round(1000 / aspect)

    def camera_at(distance: float) -> Camera:
        loc = target + distance * np.array([bearing[0], bearing[1], 0.0])
        loc[2] = eye_z
        return Camera(tuple(map(float, loc)), tuple(map(float, target)), hfov_deg)

    def fits(distance: float) -> bool:
        pix, depth = camera_at(distance).project(pts, width, height)
        lo = np.array([width, height]) * margin
        hi = np.array([width, height]) * (1.0 - margin)
        return bool(np.all(depth > 0.1) and np.all((pix >= lo) & (pix <= hi)))

    near, far = 0.5, 1.0
    while not fits(far) and far < 1e4:
        near, far = far, 2.0 * far
    for _ in range(40):  # bisect to the closest distance that frames everything
        mid = 0.5 * (near + far)
        near, far = (near, mid) if fits(mid) else (mid, far)
    return camera_at(far)
