"""Tangential stick-slip spring shared by roof, ground and particle contacts.

The spring accumulates the tangential displacement of the other body relative
to this one. Its elastic force is capped (Coulomb): past the cap the contact
slides, the spring is cut back to the capped length and the force is exactly
the cap (Cundall & Strack 1979, docs/references.md). The dashpot acts only
while the contact sticks, so a sliding contact carries exactly mu N.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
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
    mag = k_t * (u0 * u0 + u1 * u1 + u2 * u2) ** 0.5
    if mag <= cap:
        return (
            k_t * u0 + eta_t * w0,
            k_t * u1 + eta_t * w1,
            k_t * u2 + eta_t * w2,
            u0,
            u1,
            u2,
            False,
        )
    s = cap / mag  # sliding: the spring is cut back to the cap, no dashpot
    u0 *= s
    u1 *= s
    u2 *= s
    return k_t * u0, k_t * u1, k_t * u2, u0, u1, u2, True
