"""Simulation state as structures of arrays (DESIGN §2, STYLE §2)."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray


@dataclass(slots=True)
class ParticleState:
    """Snow particles, SoA, SI units (DESIGN §2).

    x, v, omega       : (N, 3) float64  [m], [m/s], [rad/s]
    radius, mass      : (N,)   float64  [m], [kg]
    density, moisture : (N,)   float64  [kg/m^3], [-] in [0, 1]
    adhesion          : (N,)   float64  [N] roof adhesion force F_a, Eq. (10)
    roof_spring       : (N, 3) float64  [m] stick-slip spring of the roof contact
    roof_stuck        : (N,)   int8     1 while static friction + adhesion hold
    roof_face         : (N,)   int32    face of the current roof contact, -1: none
    ground_spring     : (N, 3) float64  [m] tangential spring of the ground contact
    """

    x: NDArray[np.float64]
    v: NDArray[np.float64]
    omega: NDArray[np.float64]
    radius: NDArray[np.float64]
    mass: NDArray[np.float64]
    density: NDArray[np.float64]
    moisture: NDArray[np.float64]
    adhesion: NDArray[np.float64]
    roof_spring: NDArray[np.float64]
    roof_stuck: NDArray[np.int8]
    roof_face: NDArray[np.int32]
    ground_spring: NDArray[np.float64]

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @property
    def inertia(self) -> NDArray[np.float64]:
        """Moment of inertia of a solid sphere, 2/5 m r^2 [kg m^2]."""
        return 0.4 * self.mass * self.radius**2

    def arrays(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(slots=True)
class BondState:
    """EDEM bonds, SoA, one row per bond (DESIGN §3).

    i, j          : (B,)   int32    particle indices, i < j
    rest_length   : (B,)   float64  [m] L0 = d_ij at creation
    k_n           : (B,)   float64  [N/m] normal stiffness, Eq. (6); the shear
                                    stiffness is ``bonds.shear_ratio`` k_n
    eta_n         : (B,)   float64  [N s/m] normal dashpot from the damping
                                    ratio; the shear one is sqrt(shear_ratio) eta_n
    limit         : (B,)   float64  [-] tensile strain (d - L0)/L0 at scission
    cohesion      : (B,)   float64  [N] F_a of Eq. (5)
    shear         : (B, 3) float64  [m] accumulated shear displacement u_s
    intact        : (B,)   bool     False once broken, for good
    """

    i: NDArray[np.int32]
    j: NDArray[np.int32]
    rest_length: NDArray[np.float64]
    k_n: NDArray[np.float64]
    eta_n: NDArray[np.float64]
    limit: NDArray[np.float64]
    cohesion: NDArray[np.float64]
    shear: NDArray[np.float64]
    intact: NDArray[np.bool_]

    @property
    def n(self) -> int:
        return int(self.i.shape[0])

    def arrays(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}
