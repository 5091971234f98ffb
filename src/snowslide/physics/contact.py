"""Unbonded particle-particle contact and restitution damping (DESIGN §3, §5)."""

from __future__ import annotations

import math

from numba import njit

from snowslide._jitcache import JIT_INLINE


@njit(**JIT_INLINE)
def restitution_damping_ratio(e):
    """Damping ratio of a linear spring-dashpot whose restitution is ``e``.

    zeta = -ln e / sqrt(pi^2 + ln^2 e): the exact relation for an unclamped
    linear contact, which ends when the overlap returns to zero.
    """
    le = math.log(e)
    return -le / math.sqrt(math.pi * math.pi + le * le)


@njit(**JIT_INLINE)
def contact_normal_force(overlap, overlap_rate, k, eta):
    """Repulsive normal force [N] of a spring-dashpot contact, never attractive.

    overlap      : float  r_i + r_j - d > 0 [m]
    overlap_rate : float  d(overlap)/dt [m/s]; > 0 while approaching
    """
    f = k * overlap + eta * overlap_rate
    return f if f > 0.0 else 0.0
