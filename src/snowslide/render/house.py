"""The house in POV-Ray: the built-in roofs' faces and walls, or a mesh
roof's triangles as one ``mesh2``.

A mesh is the whole house (no built-in box walls): each triangle takes the
look of its surface's material (``RoofGeometry.group_material``) when its face
holds snow, and the wall look when it does not (walls, gable ends, dormer
cheeks) or when its material is ``"wall"`` (:mod:`snowslide.roof.looks`). Each
look is a POV-Ray texture declared here, or the built-in house's.
"""

from __future__ import annotations

import io

import numpy as np

from snowslide.io.roof_mesh import welded
from snowslide.render.camera import house_box
from snowslide.roof.faces import RoofGeometry
from snowslide.roof.looks import LOOKS, triangle_looks

ROOF_THICKNESS = 0.04  # [m] roof deck drawn under each face
WALL_INSET = 0.18  # fraction of the face length the walls stand back from the eave

# Roofing: metal is dark and a little glossy (as the built-in RoofMetal);
# shingles and bitumen are matt, granular and near black; single-ply
# membranes (EPDM, TPO, PVC) smooth, matt, dark grey.
# RoofMetal and Wall are the built-in house's (render.povray, declared in
# every scene); the others are declared where a mesh uses them.
LOOK_TEXTURES = {
    "RoofShingle": "pigment { granite color_map { [0 rgb <0.07, 0.07, 0.075>] "
    "[1 rgb <0.17, 0.16, 0.15>] } scale 0.05 }\n"
    "  normal { bumps 0.4 scale 0.02 } finish { ambient 0 diffuse 0.75 }",
    "RoofBitumen": "pigment { granite color_map { [0 rgb <0.09, 0.085, 0.08>] "
    "[1 rgb <0.2, 0.18, 0.16>] } scale 0.03 }\n"
    "  normal { granite 0.2 scale 0.01 } finish { ambient 0 diffuse 0.75 }",
    "RoofMembrane": "pigment { rgb <0.11, 0.115, 0.12> }\n"
    "  finish { ambient 0 diffuse 0.7 specular 0.05 roughness 0.1 }",
    "RoofNeutral": "pigment { rgb <0.42, 0.42, 0.42> }\n"
    "  finish { ambient 0 diffuse 0.7 }",
}


def pov_vector(p) -> str:
    """A POV-Ray vector ``<x, y, z>`` of a 3-sequence."""
    return f"<{p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}>"


def mesh_house_text(roof: RoofGeometry) -> str:
    """The looks' ``#declare``s and the house as one ``mesh2``: vertex_vectors,
    a texture_list of the looks used and face_indices with one texture index
    per triangle."""
    looks = triangle_looks(roof)
    used = sorted(set(looks.tolist()))
    index = np.searchsorted(np.array(used), looks)
    vertices, faces = welded(roof)
    decl = "".join(
        f"#declare {name} = texture {{\n  {LOOK_TEXTURES[name]}\n}}\n"
        for name in used
        if name in LOOK_TEXTURES
    )
    buf = io.StringIO()
    np.savetxt(buf, vertices, fmt="<%.6f,%.6f,%.6f>", newline=",\n")
    verts = buf.getvalue()[:-2]
    buf = io.StringIO()
    np.savetxt(buf, np.hstack([faces, index[:, None]]), fmt="<%d,%d,%d>,%d",
               newline=",\n")  # fmt: skip
    tex = ",\n".join(f"  texture {{ {name} }}" for name in used)
    return (
        f"{decl}// the house: the user's mesh, {len(faces)} triangles\n"
        f"mesh2 {{\n vertex_vectors {{ {len(vertices)},\n{verts}\n }}\n"
        f" texture_list {{ {len(used)},\n{tex}\n }}\n"
        f" face_indices {{ {len(faces)},\n{buf.getvalue()[:-2]}\n }}\n"
        "}\n"
    )


def _face_matrix(roof: RoofGeometry, f: int) -> str:
    a, b, c, o = roof.across[f], roof.up[f], roof.normal[f], roof.origin[f]
    return "matrix <" + ", ".join(f"{v:.6g}" for v in (*a, *b, *c, *o)) + ">"


def house_text(roof: RoofGeometry) -> str:
    """Roof faces as thin boxes under each face, fascia, and the house body
    below: the box its walls enclose (RoofGeometry.wall_faces, the faces the
    snow meets), clipped by the roof's planes, so the drawing is the solid
    the snow cannot enter; a run without walls: a body inset under the roof.
    A mesh roof: the mesh itself, the whole house."""
    if roof.is_mesh:
        return mesh_house_text(roof)
    out = []
    look = builtin_look(roof, int(roof.roof_faces[0]))  # one material a roof
    if look in LOOK_TEXTURES:  # the scene declares RoofMetal
        out.append(f"#declare {look} = texture {{\n  {LOOK_TEXTURES[look]}\n}}\n")
    for f in roof.roof_faces:
        w, length, t = roof.width[f], roof.length[f], ROOF_THICKNESS
        out.append(
            f"box {{ <0, 0, {-t:.6g}>, <{w:.6g}, {length:.6g}, -0.001> "
            f"texture {{ {look} }} {_face_matrix(roof, f)} }}\n"
            f"box {{ <-0.005, -0.004, {-2.5 * t:.6g}>, <{w + 0.005:.6g}, 0.02, "
            f"{-t:.6g}> texture {{ Fascia }} {_face_matrix(roof, f)} }}\n"
        )
    lo_w, hi_w = body_box(roof)
    clips = "".join(
        f"  plane {{ {pov_vector(roof.normal[f])}, "
        f"{float(roof.normal[f] @ roof.origin[f]) - ROOF_THICKNESS:.6g} }}\n"
        for f in roof.roof_faces
    )
    out.append(
        "intersection {\n"
        f"  box {{ {pov_vector(lo_w)}, {pov_vector(hi_w)} }}\n{clips}"
        "  texture { Wall }\n}\n"
    )
    return "".join(out)


def builtin_look(roof: RoofGeometry, face: int) -> str:
    """The look of a built-in roof face: its material's (roof.looks), metal
    for a name the looks do not know (a run from before the built-in roofs
    named their material)."""
    material = str(roof.group_material[roof.face_group[face]]).lower()
    return LOOKS.get(material, "RoofMetal")


def body_box(roof: RoofGeometry) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of the house body's box [m], ground to ridge."""
    lo, hi = house_box(roof)
    walls = roof.wall_faces
    if len(walls):
        pts = np.concatenate([roof.corners(int(f)) for f in walls])
        lo_w, hi_w = pts.min(axis=0), pts.max(axis=0)
        lo_w[2], hi_w[2] = 0.0, hi[2]  # from the ground (the footing is under it)
        return lo_w, hi_w
    eave = min(0.3, WALL_INSET * float(roof.length[0]))  # [m] eave overhang
    lo_w = lo + np.array([0.5 * eave, eave, 0.0])
    hi_w = hi - np.array([0.5 * eave, eave, 0.0])
    if len(roof.roof_faces) == 1:  # a shed's back wall stands under the ridge
        lo_w[1] = lo[1] + 0.02
    return lo_w, hi_w
