"""Roof friction and adhesion, Eqs. (7)-(10) (DESIGN §4)."""

from __future__ import annotations

import numpy as np
from numba import njit

from snowslide._jitcache import JIT_INLINE


def paper_adhesion_stress(w):
    """Eq. (10) read as an adhesive shear stress [Pa] (DESIGN §4).

    As printed, F_a = 90 - {79 - (1 + 0.3 (1 - w))} = 12 + 0.3 (1 - w).
    w : float or array  moisture (liquid water fraction) [-]
    """
    return 90.0 - (79.0 - (1.0 + 0.3 * (1.0 - np.asarray(w, dtype=np.float64))))


def adhesion_force(stress, radius):
    """Adhesion force [N] of a stress [Pa] over the contact patch pi r^2."""
    return np.asarray(stress, dtype=np.float64) * np.pi * np.asarray(radius) ** 2


@njit(**JIT_INLINE)
def friction_cap(normal, mu_s, mu_k, adhesion, stuck):
    """Largest roof shear force [N], the resistance of Eqs. (7)-(9).

    While the particle sticks: mu_s N + F_a; once it has slipped: mu_k N
    (adhesion once broken stays broken, DESIGN §4).
    """
    if stuck:
        return mu_s * normal + adhesion
    return mu_k * normal


def sliding_force(m, theta, mu, adhesion, g=9.81):
    """Eq. (7)-(9): F_s = m g sin(theta) - (mu m g cos(theta) + F_a) [N]."""
    return m * g * np.sin(theta) - (mu * m * g * np.cos(theta) + adhesion)
