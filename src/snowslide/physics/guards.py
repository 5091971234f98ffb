"""Snow guards: a plate standing on the roof pushes the snow (DESIGN §11).

A guard plate is a thin finite rectangle like a roof face, so the distance
and direction from a particle's centre to it come from
physics.roof.nearest_on_face (faces, edges and corners). Its normal force is
the roof's penalty spring-dashpot (the same stiffness and damping ratio: a
guard is as stiff as the roof it is screwed to). The plate is frictionless:
snow sliding along a guard's face (along its height or its length) meets no
resistance, so the guard takes only the push normal to its face. Friction
would add forces in the plate's plane (mostly normal to the roof), which
change neither the downslope load it carries at rest nor its failure.
"""

from __future__ import annotations

import math

from numba import njit

from snowslide._jitcache import JIT_INLINE
from snowslide.physics.contact import contact_normal_force
from snowslide.physics.vector import dot, scale


@njit(**JIT_INLINE)
def guard_force(contact, v, r, m, k, zeta):
    """Force [N] (3-tuple) of a guard plate on a particle.

    contact : physics.roof.FacePoint of the plate (distance < r to push)
    v       : 3-tuple  velocity [m/s];  r, m : radius [m], mass [kg]
    k, zeta : the penalty spring [N/m] and its damping ratio [-] (the roof's)
    Returns : the spring-dashpot push along the plate's normal on the
              particle's side, never a pull; zero when apart.
    """
    if contact.distance >= r:
        return (0.0, 0.0, 0.0)
    n = contact.normal
    eta = 2.0 * zeta * math.sqrt(m * k)
    fn = contact_normal_force(r - contact.distance, -dot(v, n), k, eta)
    return scale(fn, n)
