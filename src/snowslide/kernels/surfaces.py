"""Per-particle contacts with the roof faces, the snow guards and the ground
(DESIGN §4, §5, §11): pick the face or plate, call the law (physics.roof,
physics.guards, physics.ground), keep the springs. Called by pass 2 for its
own particle only, with arrays by keyword."""

from __future__ import annotations

from collections import namedtuple

from numba import njit

from snowslide._jitcache import JIT_INLINE
from snowslide.physics.ground import ground_force
from snowslide.physics.guards import guard_force
from snowslide.physics.roof import (
    ADHERED,
    DRY,
    FROZEN,
    WET,
    FacePoint,
    Surface,
    nearest_on_face,
    roof_force,
)
from snowslide.physics.vector import add, row, set_row

# the face a particle touches (-1: none) and its FacePoint
Touch = namedtuple("Touch", ["face", "point"])
# f plus the roof's force [N]; the glide drag [N s/m] and the face normal
# (3-tuple) the integrator applies it along (drag 0: none)
Contact = namedtuple("Contact", ["force", "drag", "normal"])


@njit(**JIT_INLINE)
def nearest_face(p, r, origin, up, across, normal, length, width):
    """:data:`Touch` of the nearest face within r of the centre p, or face -1.
    (A named result: numba's parallel array analysis misreads a plain tuple
    unpacked into an int and a tuple as an array shape.)"""
    best = -1
    best_pt = FacePoint(r, (0.0, 0.0, 0.0), False)
    for fc in range(origin.shape[0]):
        pt = nearest_on_face(
            p, row(origin, fc), row(up, fc), row(across, fc), row(normal, fc),
            length[fc], width[fc],
        )  # fmt: skip
        if pt.distance < best_pt.distance:
            best, best_pt = fc, pt
    return Touch(best, best_pt)


@njit(**JIT_INLINE)
def roof_contact(i, f, x, v, radius, mass, adhesion, origin, up, across, normal,
                 length, width, law, surf_mu_s, surf_mu_k, surf_mu_wet,
                 surf_freeze, surf_glide, dt, roof_spring, roof_stuck, roof_face,
                 roof_state):  # fmt: skip
    """:data:`Contact`: f plus the roof's force (RoofLaw ``law``, the face's
    surface arrays ``surf_*``) on particle i; keeps its stick spring, face and
    interface. The spring is reset when the particle leaves a face or moves
    to another one. A slip ends the stick and breaks an adhesion or freeze
    bond; a dry contact at rest relative to the roof sticks again."""
    r = radius[i]
    touch = nearest_face(row(x, i), r, origin, up, across, normal, length, width)
    fc = touch.face
    if fc < 0 or fc != roof_face[i]:
        roof_spring[i, 0] = roof_spring[i, 1] = roof_spring[i, 2] = 0.0
    roof_face[i] = fc
    if fc < 0:
        return Contact(f, 0.0, (0.0, 0.0, 0.0))
    surface = Surface(
        surf_mu_s[fc], surf_mu_k[fc], surf_mu_wet[fc], surf_freeze[fc], surf_glide[fc]
    )
    state = roof_state[i]
    res = roof_force(
        touch.point, row(v, i), r, mass[i], adhesion[i], roof_stuck[i] != 0, state,
        law, surface, dt, row(roof_spring, i),
    )  # fmt: skip
    set_row(roof_spring, i, res.spring)
    if res.slipped:
        roof_stuck[i] = 0
        if state == ADHERED or state == FROZEN:
            roof_state[i] = DRY
    elif state != WET and res.resting:
        roof_stuck[i] = 1
    return Contact(add(f, res.force), res.drag, touch.point.normal)


@njit(**JIT_INLINE)
def nearest_plate(p, r, origin, up, across, normal, length, width, plate_ptr,
                  guard_intact):  # fmt: skip
    """:data:`Touch` of the nearest plate of a holding guard within r of the
    centre p, or plate -1 (a failed guard's plates no longer act). A guard's
    plates share one plane: a centre further than r from it skips them all."""
    best = -1
    best_pt = FacePoint(r, (0.0, 0.0, 0.0), False)
    for k in range(guard_intact.shape[0]):
        first = plate_ptr[k]
        if not guard_intact[k] or first == plate_ptr[k + 1]:
            continue
        h = ((p[0] - origin[first, 0]) * normal[first, 0]
             + (p[1] - origin[first, 1]) * normal[first, 1]
             + (p[2] - origin[first, 2]) * normal[first, 2])  # fmt: skip
        if abs(h) >= r:
            continue
        for q in range(first, plate_ptr[k + 1]):
            pt = nearest_on_face(
                p, row(origin, q), row(up, q), row(across, q), row(normal, q),
                length[q], width[q],
            )  # fmt: skip
            if pt.distance < best_pt.distance:
                best, best_pt = q, pt
    return Touch(best, best_pt)


@njit(**JIT_INLINE)
def guard_contact(i, f, x, v, radius, mass, origin, up, across, normal, length,
                  width, plate_guard, plate_ptr, guard_intact, k, zeta,
                  guard_force_out, guard_hit):  # fmt: skip
    """f plus the push (physics.guards) of the nearest plate of a holding
    guard on particle i. A particle meets one plate at a time, as it meets
    one roof face (two guards closer than a particle is wide: the nearer
    one pushes it). The push goes to ``guard_force_out[i]`` and its guard
    to ``guard_hit[i]`` (-1: none), which the step sums per guard."""
    touch = nearest_plate(row(x, i), radius[i], origin, up, across, normal, length,
                          width, plate_ptr, guard_intact)  # fmt: skip
    if touch.face < 0:
        guard_hit[i] = -1
        set_row(guard_force_out, i, (0.0, 0.0, 0.0))
        return f
    push = guard_force(touch.point, row(v, i), radius[i], mass[i], k, zeta)
    guard_hit[i] = plate_guard[touch.face]
    set_row(guard_force_out, i, push)
    return add(f, push)


@njit(**JIT_INLINE)
def ground_contact(i, f, x, v, radius, mass, law, dt, ground_spring, ground_dent):
    """f plus the ground's force (GroundLaw ``law``) on particle i; keeps its
    tangential spring and the cover's dent under it."""
    res = ground_force(
        row(x, i), row(v, i), radius[i], mass[i], law, dt, row(ground_spring, i),
        ground_dent[i],
    )  # fmt: skip
    ground_dent[i] = res.dent
    if not res.touching:
        ground_spring[i, 0] = ground_spring[i, 1] = ground_spring[i, 2] = 0.0
        return f
    ground_spring[i, 0] = res.spring[0]
    ground_spring[i, 1] = res.spring[1]
    return add(f, res.force)
