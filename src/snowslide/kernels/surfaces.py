"""Per-particle contacts with the roof faces, the snow guards and the ground
(DESIGN §4, §5, §11): pick the face or plate, call the law (physics.roof,
physics.guards, physics.ground), keep the springs. Called by pass 2 for its
own particle only, by keyword: the small named views (:data:`Plates`,
:data:`Mesh`, :data:`Surfaces`, :data:`Guards`) of the Model's arrays they
read, and one by one the arrays they write.

A mesh roof (``tri`` not empty) is its flat surfaces (faces), each made of
triangles: a particle's first surface is the one with the nearest point of a
triangle listed in its cell of the triangle grid (physics.triangle), and it
keeps its stick spring while it moves over that surface's triangles. A second
surface pushes too where its nearest point rises above the first's plane (a
valley's other side, a wall), along its normal and without friction; where it
does not (a ridge's shared edge, a seam of two surfaces in one plane) it would
push a second time for the same contact, so it does not.
"""

from __future__ import annotations

import math
from collections import namedtuple

from numba import njit

from snowslide._jitcache import JIT_INLINE
from snowslide.physics.ground import ground_force
from snowslide.physics.guards import guard_force
from snowslide.physics.roof import (
    ADHERED,
    FROZEN,
    FacePoint,
    Surface,
    broken_interface,
    facet_point,
    nearest_on_face,
    roof_force,
    second_surface_force,
)
from snowslide.physics.triangle import FACE, closest_on_triangle
from snowslide.physics.vector import add, dot, row, set_row, sub

# [r^2] a face point wins a tie with an edge point of the same surface closer
# by less than this: over an internal edge both are the same point, and the
# face's own normal is exact (no rounding of (p - q) / |p - q|)
FACE_TIE = 1.0e-9
# [r] a second surface acts only if its nearest point rises this far above
# the first's plane: far above rounding (1e-16 of the coordinates), far below
# any real valley (a 1-degree valley rises 0.017 of the distance)
RISE = 1.0e-6
# [-] a face is skipped when its plane is this much farther than the nearest
# face so far (or r): the plate's distance is never below the plane's, and
# the two are rounded alike to ~1e-16, so a skipped face could never be
# nearer (nearer_face)
PLANE_MARGIN = 1.0e-12

# the face a particle touches (-1: none) and its FacePoint
Touch = namedtuple("Touch", ["face", "point"])

# Small named views of the Model's arrays, built once per pass before its
# parallel loop (kernels.step.finish_pass) and handed to the helpers below.
# They hold only arrays the pass reads: numba's parallel loops drop writes
# into arrays reached through a (named) tuple (kernels.containers), so the
# arrays a contact writes (its springs, stuck flag, face, interface; the
# guards' scratch) are passed one by one.
# thin plates (roof faces, guard plates): (F, 3) corner, unit up-slope,
# across and normal vectors [m], [-]; (F,) up-slope length and width [m]
Plates = namedtuple("Plates", ["origin", "up", "across", "normal", "length",
                               "width"])  # fmt: skip
# a mesh roof's triangles (T, 3, 3) [m], their surface (T,) and unit normals
# (T, 3), and the triangle grid: its corner lo (3,) [m], shape (3,), 1 / cell
# edge inv_cell [1/m] and the triangles of each cell (CSR ptr / tri); no
# triangles: a built-in roof
Mesh = namedtuple("Mesh", ["tri", "tri_face", "tri_normal", "lo", "shape",
                           "inv_cell", "ptr", "cell_tri"])  # fmt: skip
# each surface's interface (model.RoofSurfaces, the KModel's surf_*): (F,)
Surfaces = namedtuple("Surfaces", ["mu_s", "mu_k", "mu_wet", "freeze",
                                   "wet_strength", "adhesion"])  # fmt: skip
# the snow guards: their plates, the guard of each plate (plate_guard),
# guard k's plates plate_ptr[k]:plate_ptr[k + 1], and which still hold
# (state.guard_intact, which pass 2 only reads)
Guards = namedtuple("Guards", ["plates", "plate_guard", "plate_ptr", "intact"])
# f plus the roof's force [N]; the glide drag [N s/m] and the face normal
# (3-tuple) the integrator applies it along (drag 0: none)
Contact = namedtuple("Contact", ["force", "drag", "normal"])


@njit(**JIT_INLINE)
def nearest_face(p, r, faces):
    """:data:`Touch` of the nearest of the :data:`Plates` ``faces`` within r
    of the centre p, or face -1. (A named result: numba's parallel array
    analysis misreads a plain tuple unpacked into an int and a tuple as an
    array shape.)"""
    none = Touch(-1, FacePoint(r, (0.0, 0.0, 0.0), False))
    return nearer_face(p, 0, faces.origin.shape[0], none, faces)


@njit(**JIT_INLINE)
def nearer_face(p, first, last, touch, plates):
    """``touch``, or the :data:`Touch` of the nearest of the thin plates
    ``first`` to ``last`` - 1 of :data:`Plates` (roof faces, guard plates) if
    one is nearer."""
    origin = plates.origin
    up = plates.up
    across = plates.across
    normal = plates.normal
    length = plates.length
    width = plates.width
    best = touch.face
    best_pt = touch.point
    for fc in range(first, last):
        # the plane's distance bounds the plate's from below, so a face
        # whose plane is no nearer is skipped (the margin: far above the
        # rounding of the two)
        h = dot(sub(p, row(origin, fc)), row(normal, fc))
        if abs(h) >= best_pt.distance * (1.0 + PLANE_MARGIN):
            continue
        pt = nearest_on_face(
            p, row(origin, fc), row(up, fc), row(across, fc), row(normal, fc),
            length[fc], width[fc],
        )  # fmt: skip
        if pt.distance < best_pt.distance:
            best, best_pt = fc, pt
    return Touch(best, best_pt)


# a mesh particle's first surface and its FacePoint, and a second surface
# that pushes too (-1: none) and its FacePoint
MeshTouch = namedtuple("MeshTouch", ["face", "point", "face2", "point2"])


@njit(**JIT_INLINE)
def grid_cell(p, lo, shape, inv_cell):
    """Linear index of the triangle-grid cell holding p, -1 outside the grid
    (a non-finite p fails the range test before any float becomes an int).
    ``inv_cell`` = 1 / the cell edge: a product, not three divisions, for
    every particle of every step."""
    c = 0
    for a in range(3):
        u = (p[a] - lo[a]) * inv_cell
        if not (0.0 <= u < shape[a]):
            return -1
        c = c * shape[a] + int(u)
    return c


@njit(**JIT_INLINE)
def _closest(p, tri, t):
    return closest_on_triangle(
        p[0], p[1], p[2], tri[t, 0, 0], tri[t, 0, 1], tri[t, 0, 2],
        tri[t, 1, 0], tri[t, 1, 1], tri[t, 1, 2], tri[t, 2, 0], tri[t, 2, 1],
        tri[t, 2, 2],
    )  # fmt: skip


@njit(**JIT_INLINE)
def _off_plane(p, tri, t, tri_normal):
    """|distance| [m] of p from the plane of triangle t: a lower bound on
    its distance to the triangle."""
    return abs((p[0] - tri[t, 0, 0]) * tri_normal[t, 0]
               + (p[1] - tri[t, 0, 1]) * tri_normal[t, 1]
               + (p[2] - tri[t, 0, 2]) * tri_normal[t, 2])  # fmt: skip


@njit(**JIT_INLINE)
def nearest_mesh_faces(p, r, mesh, normal):
    """:data:`MeshTouch` of the surfaces within r of the centre p (module
    docstring): the triangles of :data:`Mesh` ``mesh`` listed in p's grid
    cell, the nearest point of each (Ericson's Voronoi regions); ``normal``
    (F, 3): each surface's normal."""
    tri = mesh.tri
    tri_face = mesh.tri_face
    tri_normal = mesh.tri_normal
    gptr = mesh.ptr
    gtri = mesh.cell_tri
    none = FacePoint(r, (0.0, 0.0, 0.0), False)
    c = grid_cell(p, mesh.lo, mesh.shape, mesh.inv_cell)
    if c < 0:
        return MeshTouch(-1, none, -1, none)
    # scalars, not tuples, in the loops: numba's parallel array analysis
    # misreads a tuple assigned in a loop as an array shape
    r2 = r * r
    best = -1
    key1 = math.inf
    q1x = q1y = q1z = 0.0
    on_face = False
    t1 = -1
    first_face = -1
    several = False  # surfaces within r: more than one
    for k in range(gptr[c], gptr[c + 1]):
        t = gtri[k]
        if _off_plane(p, tri, t, tri_normal) >= r:
            continue  # a cheap bound, before the nearest point
        tp = _closest(p, tri, t)
        if tp.d2 < r2:
            if first_face < 0:
                first_face = tri_face[t]
            elif tri_face[t] != first_face:
                several = True
        key = tp.d2 - (FACE_TIE * r2 if tp.feature == FACE else 0.0)
        if tp.d2 < r2 and key < key1:
            best = t
            key1 = key
            q1x = tp.qx
            q1y = tp.qy
            q1z = tp.qz
            on_face = tp.feature == FACE
            t1 = t
    if best < 0:
        return MeshTouch(-1, none, -1, none)
    f1 = tri_face[best]
    n1 = row(normal, f1)
    q1 = (q1x, q1y, q1z)
    point = facet_point(p, q1, on_face, row(tri_normal, t1))
    if not several:  # one surface within r (most contacts): no second
        return MeshTouch(f1, point, -1, none)
    side = 1.0 if dot(sub(p, q1), n1) >= 0.0 else -1.0
    second = -1
    d2_2 = r2
    q2x = q2y = q2z = 0.0
    on_face2 = False
    t2 = -1
    for k in range(gptr[c], gptr[c + 1]):
        t = gtri[k]
        if tri_face[t] == f1:
            continue
        tp = _closest(p, tri, t)
        rise = side * ((tp.qx - q1x) * n1[0] + (tp.qy - q1y) * n1[1]
                       + (tp.qz - q1z) * n1[2])  # fmt: skip
        if tp.d2 < d2_2 and rise > RISE * r:
            second = t
            d2_2 = tp.d2
            q2x = tp.qx
            q2y = tp.qy
            q2z = tp.qz
            on_face2 = tp.feature == FACE
            t2 = t
    if second < 0:
        return MeshTouch(f1, point, -1, none)
    f2 = tri_face[second]
    point2 = facet_point(p, (q2x, q2y, q2z), on_face2, row(tri_normal, t2))
    return MeshTouch(f1, point, f2, point2)


@njit(**JIT_INLINE)
def roof_contact(i, f, x, v, radius, mass, adhesion, freeze_scale, faces, mesh,
                 surfaces, law, dt, roof_spring, roof_stuck, roof_face,
                 roof_state):  # fmt: skip
    """:data:`Contact`: f plus the roof's force (RoofLaw ``law``, the face's
    :data:`Surfaces` ``surfaces``) on particle i; keeps its stick spring,
    face and interface. The spring is reset when the particle leaves a face
    or moves to another one. A slip ends the stick and breaks an adhesion or
    freeze bond; a contact at rest relative to the roof sticks again (a wet
    one holds its wet strength again; the freeze bond's strength is the
    surface's times the particle's ``freeze_scale``). The faces are the
    :data:`Plates` ``faces``, or, on a mesh roof (:data:`Mesh` ``mesh`` with
    triangles), its surfaces, found through the triangle grid, and a second
    surface adds its normal force (module docstring)."""
    r = radius[i]
    p = row(x, i)
    if mesh.tri.shape[0] > 0:
        hit = nearest_mesh_faces(p, r, mesh, faces.normal)
        touch = Touch(hit.face, hit.point)
        if hit.face2 >= 0:
            f = add(f, second_surface_force(hit.point2, row(v, i), r, mass[i], law))
    else:
        touch = nearest_face(p, r, faces)
    fc = touch.face
    if fc < 0 and roof_face[i] < 0:  # off the roof, as it was: its spring is
        return Contact(f, 0.0, (0.0, 0.0, 0.0))  # zero already (below)
    if fc < 0 or fc != roof_face[i]:
        roof_spring[i, 0] = roof_spring[i, 1] = roof_spring[i, 2] = 0.0
    roof_face[i] = fc
    if fc < 0:
        return Contact(f, 0.0, (0.0, 0.0, 0.0))
    freeze = surfaces.freeze[fc] * freeze_scale[i]
    surface = Surface(surfaces.mu_s[fc], surfaces.mu_k[fc], surfaces.mu_wet[fc],
                      freeze, surfaces.wet_strength[fc])  # fmt: skip
    state = roof_state[i]
    stress = surfaces.adhesion[fc]  # NaN: the particle's own adhesion
    f_a = adhesion[i] if math.isnan(stress) else stress * math.pi * r * r
    res = roof_force(
        touch.point, row(v, i), r, mass[i], f_a, roof_stuck[i] != 0, state,
        law, surface, dt, row(roof_spring, i),
    )  # fmt: skip
    set_row(roof_spring, i, res.spring)
    if res.slipped:
        roof_stuck[i] = 0
        if state == ADHERED or state == FROZEN:
            roof_state[i] = broken_interface(freeze_scale[i])
    elif res.resting:
        roof_stuck[i] = 1
    return Contact(add(f, res.force), res.drag, touch.point.normal)


@njit(**JIT_INLINE)
def nearest_plate(p, r, guards):
    """:data:`Touch` of the nearest plate of a holding guard (:data:`Guards`)
    within r of the centre p, or plate -1 (a failed guard's plates no longer
    act). A guard's plates share one plane: a centre further than r from it
    skips them all."""
    plates = guards.plates
    origin = plates.origin
    normal = plates.normal
    plate_ptr = guards.plate_ptr
    guard_intact = guards.intact
    touch = Touch(-1, FacePoint(r, (0.0, 0.0, 0.0), False))
    for k in range(guard_intact.shape[0]):
        first = plate_ptr[k]
        if not guard_intact[k] or first == plate_ptr[k + 1]:
            continue
        h = ((p[0] - origin[first, 0]) * normal[first, 0]
             + (p[1] - origin[first, 1]) * normal[first, 1]
             + (p[2] - origin[first, 2]) * normal[first, 2])  # fmt: skip
        if abs(h) >= r:
            continue
        touch = nearer_face(p, first, plate_ptr[k + 1], touch, plates)
    return touch


@njit(**JIT_INLINE)
def guard_contact(i, f, x, v, radius, mass, guards, k, zeta, guard_force_out,
                  guard_hit):  # fmt: skip
    """f plus the push (physics.guards) of the nearest plate of a holding
    guard (:data:`Guards`) on particle i. A particle meets one plate at a
    time, as it meets one roof face (two guards closer than a particle is
    wide: the nearer one pushes it). The push goes to ``guard_force_out[i]``
    and its guard to ``guard_hit[i]`` (-1: none), which the step sums per
    guard."""
    touch = nearest_plate(row(x, i), radius[i], guards)
    if touch.face < 0:
        guard_hit[i] = -1
        set_row(guard_force_out, i, (0.0, 0.0, 0.0))
        return f
    push = guard_force(touch.point, row(v, i), radius[i], mass[i], k, zeta)
    guard_hit[i] = guards.plate_guard[touch.face]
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
