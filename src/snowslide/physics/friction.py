"""Tangential stick-slip spring shared by roof, ground and particle contacts.

The spring accumulates the tangential displacement of the other body relative
to this one. The spring-dashpot force is capped (Coulomb): past the cap the
contact slides, the force is exactly the cap and the spring is cut back to carry
it alone (Cundall & Strack 1979, docs/references.md). So friction never exceeds
its cap, and a sliding contact carries exactly mu N.
"""

from __future__ import annotations

from numba import njit

from snowslide._jitcache import JIT_INLINE


@njit(**JIT_INLINE)
def capped_spring(u0, u1, u2, w0, w1, w2, dt, k_t, eta_t, cap):
    """One step of a Coulomb-capped tangential spring-dashpot.

    u0..u2 : float  spring before the step [m], already in the tangent plane
    w0..w2 : float  tangential velocity of the other body relative to this [m/s]
    k_t    : float  spring [N/m];  eta_t : float dashpot [N s/m]
    cap    : float  largest force magnitude the contact can carry [N]
    Returns: (f0, f1, f2, u0, u1, u2, slipped) force on this body [N], new spring
             [m], and whether the cap was reached.
    """
    u0 += w0 * dt
    u1 += w1 * dt
    u2 += w2 * dt
    f0 = k_t * u0 + eta_t * w0
    f1 = k_t * u1 + eta_t * w1
    f2 = k_t * u2 + eta_t * w2
    mag = (f0 * f0 + f1 * f1 + f2 * f2) ** 0.5
    if mag <= cap:
        return f0, f1, f2, u0, u1, u2, False
    s = cap / mag  # sliding: exactly the cap, the spring cut back to carry it
    f0 *= s
    f1 *= s
    f2 *= s
    return f0, f1, f2, f0 / k_t, f1 / k_t, f2 / k_t, True
