"""What triangle-mesh roofs cost a step (issue 14, DESIGN §11).

The benchmark slab (``bench_measure.slab_scenario``: an hcp slab of 300 kg/m^3
lying on a 40-degree roof, dt = 1e-4 s) steps on its built-in face and on
the same face made of ``--triangles`` random triangles (a Delaunay
triangulation of the face's corners and random points: one flat surface to
the contact, many triangles per grid cell), in alternating rounds in one
process; the figure is the fastest round's time per step of each and the share of the
mesh roof's step that the triangles add:

    share = (t_mesh - t_plane) / t_mesh

    .venv/bin/python benchmarks/mesh_contact.py   # N = 48,000, 1,000 triangles
    .venv/bin/python benchmarks/mesh_contact.py --n 6000 --json out.json

Compare only figures from one run: this machine's speed drifts.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_measure import DT, slab_scenario, slab_shape  # noqa: E402


def random_face_mesh(geo, n_triangles: int, seed: int = 1):
    """Face 0 of ``geo`` as ``n_triangles`` (even) random Delaunay triangles."""
    from scipy.spatial import Delaunay

    from snowslide.scene.mesh import roof_from_arrays

    rng = np.random.default_rng(seed)
    w, length = float(geo.width[0]), float(geo.length[0])
    corners = np.array([[0, 0], [w, 0], [w, length], [0, length]], dtype=float)
    inner = rng.uniform([0, 0], [w, length], size=(max(n_triangles // 2 - 1, 0), 2))
    ab = np.vstack([corners, inner])
    tri = Delaunay(ab).simplices
    v = geo.world(0, np.column_stack([ab, np.zeros(len(ab))]))
    return roof_from_arrays(v, tri, source=f"{len(tri)} random triangles")


def engines(n: int, n_triangles: int):
    """(plane engine, mesh engine, triangles, particles touching the roof)."""
    from snowslide.scene import build_scene
    from snowslide.scene.meshscene import with_mesh_roof
    from snowslide.simulate import Engine

    sc = slab_scenario(*slab_shape(n))
    plane = build_scene(sc)
    mesh = build_scene(sc)
    roof = random_face_mesh(plane.model.roof, n_triangles)
    model = with_mesh_roof(mesh.model, roof)
    return (
        Engine.from_scene(plane, DT),
        Engine(model, mesh.state, DT),
        roof.n_triangles,
        model,
    )


def time_steps(engine, steps: int) -> float:
    t0 = time.perf_counter()
    status = engine.advance(steps)
    if status != 0:
        raise SystemExit(f"the slab went non-finite (status {status})")
    return (time.perf_counter() - t0) / steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=48_000, help="particles (about)")
    ap.add_argument("--triangles", type=int, default=1_000)
    ap.add_argument("--steps", type=int, default=100, help="steps per round")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--json", type=Path, help="write the figures here")
    args = ap.parse_args(argv)
    plane, mesh, n_tri, model = engines(args.n, args.triangles)
    grid = model.triangle_grid
    per_cell = np.diff(grid.cell_ptr)
    used = per_cell[per_cell > 0]
    for eng in (plane, mesh):  # compile and settle the start
        time_steps(eng, 20)
    t_plane, t_mesh = [], []
    for _ in range(args.rounds):  # alternating: drift hits both alike
        t_plane.append(time_steps(plane, args.steps))
        t_mesh.append(time_steps(mesh, args.steps))
    # the fastest round of each: what the code costs, least disturbed by the
    # other work of a shared machine (the medians are reported too)
    tp, tm = float(np.min(t_plane)), float(np.min(t_mesh))
    touching = int((mesh.state.roof_face >= 0).sum())
    out = {
        "particles": plane.model.n,
        "triangles": n_tri,
        "touching_roof": touching,
        "triangles_per_used_cell_mean": float(used.mean()),
        "threads": os.environ.get("NUMBA_NUM_THREADS", "all"),
        "step_plane_s": tp,
        "step_mesh_s": tm,
        "step_plane_median_s": float(np.median(t_plane)),
        "step_mesh_median_s": float(np.median(t_mesh)),
        "mesh_over_plane": tm / tp,
        "triangle_share": (tm - tp) / tm,
        "rounds": args.rounds,
        "steps_per_round": args.steps,
    }
    print(
        f"N = {out['particles']:,} particles ({touching:,} on the roof), "
        f"{n_tri:,} triangles ({out['triangles_per_used_cell_mean']:.1f} per "
        f"grid cell that has any)\n"
        f"step on the plane {tp * 1e3:.2f} ms, on the mesh {tm * 1e3:.2f} ms "
        f"(x{tm / tp:.3f}): the triangles are {100 * out['triangle_share']:.1f} % "
        f"of the mesh roof's step"
    )
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
