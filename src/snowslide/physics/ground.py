"""The ground plane z = 0 (DESIGN §5)."""

from __future__ import annotations

from numba import njit

from snowslide._jitcache import JIT_INLINE


@njit(**JIT_INLINE)
def ground_normal_force(z, vz, r, k, eta):
    """Normal force [N] of the ground on a particle at height ``z`` [m].

    Linear spring-dashpot on the overlap r - z, not clamped at zero, so that the
    rebound speed is exactly ``e`` times the impact speed for the damping of
    :func:`restitution_damping_ratio` (the brief pull at the end of contact is
    the price of that exactness; it is smaller than the weight for e >= 0.1).
    Returns 0 when the particle does not touch the ground.
    """
    overlap = r - z
    if overlap <= 0.0:
        return 0.0
    return k * overlap - eta * vz
