"""The ground plane z = 0, of two kinds (DESIGN §5).

``rigid`` (paved or frozen): a stiff linear spring-dashpot with the damping
of its restitution ``e``. ``snow`` (a snow cover): the same spring and
dashpot, but capped at the cover's yield force ``p_y pi r^2`` (its yield
stress over the particle's footprint); pressed past it, the cover compacts
plastically: the particle's dent deepens so that the spring carries only the
yield force, and when it unloads only the small elastic part springs back. A
landing block sinks into the snow and stays there, instead of being pushed
back by a soft elastic ground. The cover is pressed down at most
``max_dent`` (its compaction depth: a cover of depth D and density rho_c
pressed to rho_p compacts by D (1 - rho_c / rho_p)); below that the ground
under it carries the load: the spring holds whatever it must, uncapped. A
particle sunk into the cover that moves
along it ploughs: the cover ahead of it yields at the same stress, so it
meets a resistance p_y times the part of its section below the surface
(:func:`plough_force`), the compaction resistance of a body driven through
soft snow (Bekker's, in its simplest form: the yield pressure over the
frontal area, an estimate); without it a shard sunk into the snow would
slide on the cover's Coulomb friction alone, as if on its surface.
"""

from __future__ import annotations

import math
from collections import namedtuple

from numba import njit

from snowslide._jitcache import JIT_INLINE
from snowslide.physics.friction import capped_spring

# spring [N/m], damping ratio [-], Coulomb friction [-], yield stress of the
# cover [Pa] (inf: rigid, no plastic compaction), how far the cover can be
# pressed down [m] (its compaction depth; unused when rigid)
GroundLaw = namedtuple("GroundLaw", ["k", "zeta", "mu", "yield_stress", "max_dent"])
# touching the (dented) surface; force on the particle [N], its new tangential
# spring [m] (3-tuples); its dent [m] (compaction below z = 0 under it)
GroundForce = namedtuple("GroundForce", ["touching", "force", "spring", "dent"])


@njit(**JIT_INLINE)
def ground_normal_force(z, vz, r, k, eta):
    """Normal force [N] of an elastic ground on a particle at height ``z`` [m].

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


@njit(**JIT_INLINE)
def compaction(overlap, dent, k, yield_force, max_dent):
    """(elastic overlap [m], new dent [m]) of a cover with a dent ``dent``
    pressed to ``overlap`` [m] below its surface: past yield the dent follows,
    so that the spring holds exactly the yield force, down to ``max_dent``
    [m], where the cover is pressed flat on the ground under it."""
    elastic = overlap - dent
    if k * elastic > yield_force and dent < max_dent:
        dent = min(overlap - yield_force / k, max_dent)
        elastic = overlap - dent
    return elastic, dent


@njit(**JIT_INLINE)
def segment_area(r, h):
    """[m^2] the circular segment of height ``h`` [m] (0 <= h <= 2 r) of a
    circle of radius ``r`` [m]: the section of a sphere sunk ``h`` into the
    ground, seen along the ground."""
    h = min(max(h, 0.0), 2.0 * r)
    c = r - h
    return r * r * math.acos(c / r) - c * math.sqrt(max(2.0 * r * h - h * h, 0.0))


@njit(**JIT_INLINE)
def plough_force(vx, vy, r, m, depth, yield_stress, dt):
    """(fx, fy) [N] the cover's resistance to a particle sunk ``depth`` [m]
    moving along it at (vx, vy) [m/s]: yield_stress [Pa] times
    :func:`segment_area`, against the motion, and no more than stops it in
    the step ``dt`` [s] (none at rest: the Coulomb spring holds it there)."""
    speed = math.sqrt(vx * vx + vy * vy)
    if speed <= 0.0 or depth <= 0.0:
        return 0.0, 0.0
    f = min(yield_stress * segment_area(r, depth), m * speed / dt)
    return -f * vx / speed, -f * vy / speed


@njit(**JIT_INLINE)
def ground_force(x, v, r, m, law, dt, u, dent):
    """The ground's force on a particle.

    x, v : 3-tuples  position [m], velocity [m/s];  r, m : radius [m], mass [kg]
    law  : :data:`GroundLaw`;  u : 3-tuple tangential spring [m] (z unused)
    dent : float    the cover's compaction under the particle [m] (0: rigid)
    Returns :data:`GroundForce`. Above the ground (z >= r) the dent is
    forgotten: a particle that lands again lands on fresh cover.
    """
    eta = 2.0 * law.zeta * math.sqrt(m * law.k)
    if x[2] >= r:
        return GroundForce(False, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    overlap = r - x[2]
    if math.isinf(law.yield_stress):
        fn = ground_normal_force(x[2], v[2], r, law.k, eta)
    else:
        yield_force = law.yield_stress * math.pi * r * r
        elastic, dent = compaction(overlap, dent, law.k, yield_force, law.max_dent)
        if elastic <= 0.0:  # in its own dent, off the compacted floor
            return GroundForce(False, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), dent)
        fn = max(law.k * elastic - eta * v[2], 0.0)
        if dent < law.max_dent:  # on cover that still yields
            fn = min(fn, yield_force)
    kt = 0.5 * law.k
    ft = capped_spring(
        (u[0], u[1], 0.0),
        (-v[0], -v[1], 0.0),
        dt,
        kt,
        2.0 * math.sqrt(m * kt),
        law.mu * max(fn, 0.0),
    )
    px = py = 0.0
    if not math.isinf(law.yield_stress):  # a snow cover ploughs
        px, py = plough_force(v[0], v[1], r, m, overlap, law.yield_stress, dt)
    force = (ft.force[0] + px, ft.force[1] + py, fn)
    return GroundForce(True, force, ft.spring, dent)
