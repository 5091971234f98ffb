"""Roof faces as finite rectangles (DESIGN §1, §4).

World frame: z up; the eave line runs along x; the first face descends toward
+y with its eave at y = 0, z = eave_height. A gable adds a second face that
shares the ridge and descends toward -y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from snowslide.config import Roof


@dataclass(slots=True, frozen=True)
class RoofGeometry:
    """Finite plane faces, one row per face.

    origin : (F, 3) float64 [m]  corner of the face at the eave, smallest x
    up     : (F, 3) float64 [-]  unit vector up the slope (eave -> ridge)
    across : (F, 3) float64 [-]  unit vector along the eave (+x)
    normal : (F, 3) float64 [-]  unit outward normal (snow side)
    length : (F,)   float64 [m]  eave to ridge along the slope
    width  : (F,)   float64 [m]  along the eave
    """

    origin: NDArray[np.float64]
    up: NDArray[np.float64]
    across: NDArray[np.float64]
    normal: NDArray[np.float64]
    length: NDArray[np.float64]
    width: NDArray[np.float64]

    @property
    def n_faces(self) -> int:
        return int(self.origin.shape[0])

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
        return float(self.origin[0, 2] + self.length[0] * self.up[0, 2])


def build_roof(roof: Roof) -> RoofGeometry:
    """Faces of a resolved ``[roof]`` section (``length``/``width`` not ``"auto"``)."""
    assert roof.length != "auto" and roof.width != "auto", "resolve the scenario first"
    th = math.radians(roof.pitch_deg)
    c, s = math.cos(th), math.sin(th)
    length, width, h = float(roof.length), float(roof.width), roof.eave_height
    origins = [(-width / 2, 0.0, h)]
    ups = [(0.0, -c, s)]
    normals = [(0.0, s, c)]
    if roof.shape == "gable":
        origins.append((-width / 2, -2.0 * length * c, h))
        ups.append((0.0, c, s))
        normals.append((0.0, -s, c))
    nf = len(origins)
    return RoofGeometry(
        origin=np.array(origins, dtype=np.float64),
        up=np.array(ups, dtype=np.float64),
        across=np.tile(np.array([1.0, 0.0, 0.0]), (nf, 1)),
        normal=np.array(normals, dtype=np.float64),
        length=np.full(nf, length),
        width=np.full(nf, width),
    )
