"""S1 on a mesh roof (DESIGN §6, §11): a resolved scenario with ``roof.shape =
"mesh"`` -> Model + initial State.

The mesh is read (scene.mesh), each surface gets its material
(config.materials, ``[materials.NAME]``), snow is laid on every roof facet to
``snowpack.depth`` with the fields of Figs. 1-3 measured on each facet from its
own eave and ridge (density) and from the facet's free surfaces (moisture),
and the contact gets a triangle grid of cell 2 r (every triangle within r of a
cell is listed in it).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import numpy as np

from snowslide.config import Scenario
from snowslide.config.lattice import lattice_steps
from snowslide.config.materials import resolve_materials
from snowslide.model import RoofSurfaces
from snowslide.roof.guards import plate_distance
from snowslide.scene.assemble import Scene, build_model
from snowslide.scene.bonds import build_bonds
from snowslide.scene.guards import build_guards
from snowslide.scene.mesh import lay_snow, load_roof_mesh
from snowslide.scene.mesh.grid import triangle_grid
from snowslide.scene.mesh.roof import TriangleRoof, roof_geometry
from snowslide.scene.snowpack import density_of_units, moisture_of_depth
from snowslide.state import State


@functools.lru_cache(maxsize=8)
def _load(path: str, mtime: float, scale: float, up: str) -> TriangleRoof:
    return load_roof_mesh(path, scale, up)


def mesh_roof(scenario: Scenario) -> TriangleRoof:
    """The scenario's roof mesh (read once per file version and units)."""
    r = scenario.roof
    try:
        mtime = os.stat(r.mesh).st_mtime
    except OSError:
        mtime = -1.0  # load_roof_mesh names the missing file
    return _load(str(Path(r.mesh)), mtime, float(r.mesh_scale), r.mesh_up)


def snow_depth(scenario: Scenario) -> float:
    """``snowpack.depth`` [m]; "auto": the thickness of ``nz`` layers."""
    pack = scenario.snowpack
    if pack.depth != "auto":
        return float(pack.depth)
    _, dz, _ = lattice_steps(pack.lattice, pack.radius)
    return 2.0 * pack.radius + dz * (pack.nz - 1)


def contact_grid(roof: TriangleRoof, r_max: float) -> dict:
    """The Model's ``triangle_grid`` and ``triangle_cell`` for particles of
    radius up to ``r_max`` [m]: cell 2 r_max, every triangle within r_max of
    a cell listed in it (scene.mesh.grid)."""
    cell = 2.0 * r_max
    return {
        "triangle_grid": triangle_grid(roof, cell, reach=0.5 * cell),
        "triangle_cell": cell,
    }


def check_grid_size(roof: TriangleRoof, cell: float, source: str) -> None:
    """Refuse (one line) a contact grid of cell 2 r too fine for the mesh,
    before the snow is laid."""
    from snowslide.errors import ScenarioError
    from snowslide.scene.mesh.grid import MAX_CELLS, grid_frame

    _, shape = grid_frame(roof.vertices, cell, reach=0.5 * cell)
    cells = float(np.prod(shape.astype(np.float64)))
    if cells > MAX_CELLS:
        raise ScenarioError(
            f"{source}: snowpack.radius = {0.5 * cell:g} m on a mesh "
            f"{' x '.join(f'{e:.4g}' for e in np.ptp(roof.vertices, axis=0))} m "
            f"needs {cells:.3g} contact cells, at most {MAX_CELLS:.3g}: use "
            "larger particles, or check roof.mesh_scale (metres per mesh unit)"
        )


def _subset(laid, keep):
    """The laid snow at the centres ``keep`` (N,) bool."""
    import dataclasses

    if keep.all():
        return laid
    per_particle = {
        f.name: getattr(laid, f.name)[keep]
        for f in dataclasses.fields(laid)
        if isinstance(getattr(laid, f.name), np.ndarray)
    }
    return dataclasses.replace(laid, **per_particle)


def supported(laid, geometry, reach: float = 2.2) -> np.ndarray:
    """(N,) bool: the particles that lie on the roof or on snow that does.

    Laying removes centres near walls, seams and guards layer by layer, and
    can leave one of a higher layer over a gap (in front of a dormer's wall,
    say): it would start by falling. A particle is supported if it touches
    its facet's plane (height < 1.5 r) or rests on a supported one, within
    ``reach`` r and lower by more than r / 2 (a layer below is 1.63 r lower
    in hcp, 2 r in cubic); kept ones are found from the bottom up.
    """
    from scipy.spatial import cKDTree

    r = laid.radius
    h = np.einsum(
        "ij,ij->i", laid.x - geometry.origin[laid.facet], geometry.normal[laid.facet]
    )
    ok = h < 1.5 * r
    pairs = cKDTree(laid.x).query_pairs(reach * r, output_type="ndarray")
    if len(pairs) == 0:
        return ok
    a, b = pairs[:, 0], pairs[:, 1]
    lower_a = h[a] < h[b] - 0.5 * r  # a can hold b
    below = np.where(lower_a, a, b)
    above = np.where(lower_a, b, a)
    holds = np.abs(h[a] - h[b]) > 0.5 * r
    below, above = below[holds], above[holds]
    while True:
        now = ok.copy()
        now[above[ok[below]]] = True
        if (now == ok).all():
            return ok
        ok = now


def build_mesh_scene(scenario: Scenario):
    """:class:`~snowslide.scene.assemble.Scene` of a resolved mesh-roof scenario."""
    pack = scenario.snowpack
    roof = mesh_roof(scenario)
    materials = resolve_materials(
        roof.group_material, scenario.materials, source=scenario.roof.mesh
    )
    geometry = roof_geometry(roof)
    per_face = [materials[roof.group_material[g]] for g in roof.facet_group]
    check_grid_size(roof, 2.0 * pack.radius, scenario.roof.mesh)
    rng = np.random.default_rng(scenario.simulation.seed)
    laid = lay_snow(
        roof, snow_depth(scenario), pack.radius, pack.lattice, pack.jitter, rng,
        overhang=pack.overhang,
    )  # fmt: skip
    guards = build_guards(scenario.guards, geometry)
    # snow falls around a guard: no particle starts inside its plates
    clear = plate_distance(guards, laid.x) >= laid.radius
    laid = _subset(laid, clear)
    laid = _subset(laid, supported(laid, geometry))
    units = np.stack([laid.u_across, laid.u_slope, laid.u_depth], axis=1)
    density = density_of_units(np.clip(units, 0.0, 1.0), pack, rng)
    moisture = moisture_of_depth(laid.free_distance, pack, rng)
    radius = np.full(laid.n, laid.radius)
    mass = density * laid.volume
    frames = np.stack(
        [geometry.across[laid.facet], geometry.up[laid.facet],
         geometry.normal[laid.facet]], axis=1,
    )  # fmt: skip
    bonds = build_bonds(scenario.bonds, laid.x, radius, rng, pack.lattice, frames)
    model = build_model(
        scenario, radius, mass, bonds, geometry, pack.lattice,
        surfaces=RoofSurfaces.of_materials(per_face),
        **contact_grid(roof, float(radius.max())),
        guards=guards,
    )  # fmt: skip
    state = State.at_rest(
        laid.x, density, moisture, bonds.rest_length, n_guards=guards.n
    )
    return Scene(scenario=scenario, model=model, state=state)


def with_mesh_roof(model, roof: TriangleRoof, surfaces: RoofSurfaces | None = None):
    """``model`` on the roof mesh ``roof`` instead of its own roof: the same
    particles, bonds and laws (tests of the triangle contact; a scripted
    scene). ``surfaces``: per facet; default: every facet gets the model's
    first surface."""
    import dataclasses

    geometry = roof_geometry(roof)
    if surfaces is None:
        first = {k: v[:1] for k, v in model.surfaces.arrays().items()}
        surfaces = RoofSurfaces(
            **{k: np.repeat(v, geometry.n_faces) for k, v in first.items()}
        )
    return dataclasses.replace(
        model,
        roof=geometry,
        surfaces=surfaces,
        **contact_grid(roof, float(model.radius.max())),
    )
