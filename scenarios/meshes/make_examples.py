"""Write the example house meshes of ``scenarios/`` (numpy + trimesh, no downloads).

    python scenarios/meshes/make_examples.py        # rewrites the three .obj files

World frame of DESIGN §1: metres, z up, ground at z = 0, main eaves along x,
the south face descending toward +y. Each OBJ names its surfaces with ``g``
and their materials with ``usemtl`` (no .mtl file: the names are what
snowslide reads; ``[materials.NAME]`` in a scenario sets their values).

- ``gable_dormer.obj``: a one-storey gable house (9 x 8 m, walls 3 m, 40 deg,
  eaves 0.4 m out) with a gable dormer on the south face; the dormer's roof
  meets the main face in two valleys.
- ``standing_seam.obj``: a 10 x 8.6 m gable house at 30 deg whose roof is
  standing-seam metal, each face made of 0.5 m panels (one flat surface).
- ``porch.obj``: a two-storey house (eave 5.3 m, 35 deg) with a lean-to porch
  roof (eave 2.5 m, 15.6 deg) under its south eave.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).parent


class Mesh:
    """Vertices and faces grouped by (surface, material), written as OBJ."""

    def __init__(self) -> None:
        self.vertices: list[tuple[float, float, float]] = []
        self.index: dict[tuple[float, float, float], int] = {}
        self.faces: dict[tuple[str, str], list[tuple[int, int, int]]] = {}

    def vertex(self, p) -> int:
        key = tuple(round(float(c), 9) for c in p)
        if key not in self.index:
            self.index[key] = len(self.vertices)
            self.vertices.append(key)
        return self.index[key]

    def polygon(self, points, group: str, material: str, out) -> None:
        """A convex polygon, fanned from its first corner, wound to face ``out``."""
        pts = np.asarray(points, dtype=np.float64)
        n = np.cross(pts[1] - pts[0], pts[2] - pts[0])
        if n @ np.asarray(out, dtype=np.float64) < 0.0:
            pts = pts[::-1]
        ids = [self.vertex(p) for p in pts]
        tris = self.faces.setdefault((group, material), [])
        for j in range(1, len(ids) - 1):
            tris.append((ids[0], ids[j], ids[j + 1]))

    def box(self, lo, hi, group: str, material: str, top=True, bottom=False):
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        sides = [
            ([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, -1, 0)),
            ([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (1, 0, 0)),
            ([(x1, y1, z0), (x0, y1, z0), (x0, y1, z1), (x1, y1, z1)], (0, 1, 0)),
            ([(x0, y1, z0), (x0, y0, z0), (x0, y0, z1), (x0, y1, z1)], (-1, 0, 0)),
        ]
        if top:
            sides.append(
                ([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, 1))
            )
        if bottom:
            sides.append(
                ([(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)], (0, 0, -1))
            )
        for pts, out in sides:
            self.polygon(pts, group, material, out)

    def obj_text(self, title: str) -> str:
        lines = [
            f"# {title}",
            "# made by scenarios/meshes/make_examples.py; metres, z up",
        ]
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in self.vertices]
        for (group, material), tris in self.faces.items():
            lines += [f"g {group}", f"usemtl {material}"]
            lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in tris]
        return "\n".join(lines) + "\n"

    def n_triangles(self) -> int:
        return sum(len(t) for t in self.faces.values())


def gable_walls(m: Mesh, half_w, half_d, wall_h, ridge_z, material="wall"):
    """Four walls from the ground to ``wall_h`` and the two gable triangles."""
    m.box(
        (-half_w, -half_d, 0.0), (half_w, half_d, wall_h), "walls", material, top=False
    )
    for x, out in ((-half_w, (-1, 0, 0)), (half_w, (1, 0, 0))):
        m.polygon(
            [(x, -half_d, wall_h), (x, half_d, wall_h), (x, 0.0, ridge_z)],
            "walls",
            material,
            out,
        )


def gable_dormer() -> Mesh:
    m = Mesh()
    t = math.tan(math.radians(40.0))
    half_w, half_d, wall_h, eave_out, gable_out = 4.5, 4.0, 3.0, 0.4, 0.3
    ridge = wall_h + half_d * t
    ye, xl, xr = half_d + eave_out, -half_w - gable_out, half_w + gable_out

    def z(y):  # main roof height at plan distance |y| from the ridge
        return ridge - abs(y) * t

    # dormer on the south face: cheeks at x0 +- b, front wall at y_f
    x0, b, y_f, front_out = 1.5, 1.0, 2.6, 0.2
    z_de = z(y_f) + 1.2  # dormer eave (top of the cheeks)
    z_dr = z_de + b * t  # dormer ridge, 40 deg too
    y_c = (ridge - z_de) / t  # where the main roof reaches the dormer eave
    y_r = y_c - b  # where it reaches the dormer ridge: the valleys meet
    roof, mtl = "roof", "metal"
    P = lambda x, y: (x, y, z(y))  # noqa: E731  a point of the main roof
    out_s, out_n = (0.0, 0.5, 1.0), (0.0, -0.5, 1.0)
    # south face, around the dormer's pentagon hole, in conforming pieces
    xa, xb = x0 - b, x0 + b
    m.polygon(
        [P(xl, 0), P(xa, 0), P(xa, y_c), P(xa, y_f), P(xa, ye), P(xl, ye)],
        roof,
        mtl,
        out_s,
    )
    m.polygon(
        [P(xr, 0), P(xr, ye), P(xb, ye), P(xb, y_f), P(xb, y_c), P(xb, 0)],
        roof,
        mtl,
        out_s,
    )
    m.polygon([P(xa, y_f), P(xb, y_f), P(xb, ye), P(xa, ye)], roof, mtl, out_s)
    m.polygon([P(xa, 0), P(x0, 0), P(x0, y_r), P(xa, y_c)], roof, mtl, out_s)
    m.polygon([P(x0, 0), P(xb, 0), P(xb, y_c), P(x0, y_r)], roof, mtl, out_s)
    # north face, split at the south face's ridge vertices
    m.polygon(
        [P(xl, -ye), P(xl, 0), P(xa, 0), P(x0, 0), P(xb, 0), P(xr, 0), P(xr, -ye)],
        roof, mtl, out_n,
    )  # fmt: skip
    # dormer roof: two faces from its ridge to its eaves, back to the valleys
    yf_o = y_f + front_out
    for xe, out in ((xa, (-1.0, 0.0, 1.0)), (xb, (1.0, 0.0, 1.0))):
        ridge_line = [(x0, yf_o, z_dr), (x0, y_r, z_dr)]
        eave_line = [(xe, y_c, z_de), (xe, y_f, z_de), (xe, yf_o, z_de)]
        m.polygon(ridge_line + eave_line, "dormer", mtl, out)
    gable_walls(m, half_w, half_d, wall_h, ridge)
    zf = z(y_f)
    front = [
        (xa, y_f, zf),
        (xb, y_f, zf),
        (xb, y_f, z_de),
        (x0, y_f, z_dr),
        (xa, y_f, z_de),
    ]
    m.polygon(front, "walls", "wall", (0, 1, 0))
    m.polygon(
        [(xa, y_f, zf), (xa, y_f, z_de), (xa, y_c, z_de)], "walls", "wall", (-1, 0, 0)
    )
    m.polygon(
        [(xb, y_f, zf), (xb, y_f, z_de), (xb, y_c, z_de)], "walls", "wall", (1, 0, 0)
    )
    return m


def standing_seam() -> Mesh:
    m = Mesh()
    t = math.tan(math.radians(30.0))
    half_w, half_d, wall_h, eave_out, gable_out, panel = 5.0, 4.3, 3.2, 0.4, 0.3, 0.5
    ridge = wall_h + half_d * t
    ye = half_d + eave_out
    xs = np.linspace(-half_w - gable_out, half_w + gable_out, 22)  # 21 panels ~0.5 m
    assert abs(xs[1] - xs[0] - panel) < 0.03
    for sgn in (1.0, -1.0):
        out = (0.0, sgn * 0.5, 1.0)
        for x0, x1 in zip(xs[:-1], xs[1:], strict=True):
            quad = [
                (x0, 0.0, ridge),
                (x1, 0.0, ridge),
                (x1, sgn * ye, ridge - ye * t),
                (x0, sgn * ye, ridge - ye * t),
            ]
            m.polygon(quad, "roof", "standing_seam_metal", out)
    gable_walls(m, half_w, half_d, wall_h, ridge)
    return m


def porch() -> Mesh:
    m = Mesh()
    t = math.tan(math.radians(35.0))
    half_w, half_d, wall_h, eave_out, gable_out = 4.0, 3.5, 5.6, 0.4, 0.3
    ridge = wall_h + half_d * t
    ye, xl, xr = half_d + eave_out, -half_w - gable_out, half_w + gable_out
    for sgn in (1.0, -1.0):
        quad = [
            (xl, 0.0, ridge),
            (xr, 0.0, ridge),
            (xr, sgn * ye, ridge - ye * t),
            (xl, sgn * ye, ridge - ye * t),
        ]
        m.polygon(quad, "roof", "metal", (0.0, sgn * 0.5, 1.0))
    gable_walls(m, half_w, half_d, wall_h, ridge)
    # lean-to porch against the south wall: 6 m wide, 2.5 m deep, eave at 2.5 m
    px, top, depth, eave_z, post = 3.0, 3.2, 2.5, 2.5, 0.15
    y_eave = half_d + depth
    lean_to = [(-px, half_d, top), (px, half_d, top), (px, y_eave, eave_z)]
    lean_to.append((-px, y_eave, eave_z))
    m.polygon(lean_to, "porch", "modified_bitumen", (0.0, 0.3, 1.0))
    slope = (top - eave_z) / depth
    y_post = y_eave - 0.2 - post
    for x in (-px + 0.1, px - 0.1 - post):
        height = top - (y_post + post - half_d) * slope  # under the porch roof
        m.box(
            (x, y_post, 0.0),
            (x + post, y_post + post, height),
            "walls",
            "wall",
            top=False,
        )
    return m


def write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


EXAMPLES = {
    "gable_dormer.obj": (gable_dormer, "gable house with a dormer and two valleys"),
    "standing_seam.obj": (standing_seam, "gable house, standing-seam metal roof"),
    "porch.obj": (porch, "two-storey house with a low porch roof under its eave"),
}


def main() -> None:
    for name, (make, title) in EXAMPLES.items():
        mesh = make()
        path = HERE / name
        write_atomic(path, mesh.obj_text(title))
        check = trimesh.load(str(path), force="mesh", process=False)
        assert len(check.faces) == mesh.n_triangles() < 2000
        print(f"{path}: {mesh.n_triangles()} triangles, {len(mesh.vertices)} vertices")


if __name__ == "__main__":
    main()
