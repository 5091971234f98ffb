"""Scene construction: a resolved scenario -> Model + initial State (S1)."""

from __future__ import annotations

import numpy as np

from snowslide.config import Scenario
from snowslide.roof.faces import RoofGeometry
from snowslide.scene.assemble import Scene, build_model
from snowslide.scene.bonds import build_bonds
from snowslide.scene.guards import build_guards
from snowslide.scene.meshscene import build_mesh_scene
from snowslide.scene.roof import build_roof
from snowslide.scene.snowpack import (
    density_field,
    drop_ridge_overlaps,
    lattice_local,
    moisture_field,
    particle_volume,
    place_on_roof,
)
from snowslide.state import State

__all__ = ["Scene", "build_model", "build_scene"]


def _lay_pack(pack, roof: RoofGeometry, rng: np.random.Generator):
    """S1's lattice with its fields on the faces ``snowpack.faces`` names:
    (x (N, 3), density (N,), moisture (N,), the pack frame (3, 3), or one
    per particle (N, 3, 3) when two faces carry snow). On a gable's two
    faces each is laid as face 0's and cut at the ridge's vertical plane
    (RoofGeometry.below_ridge), and of two particles crushed together
    where the packs meet one goes; the bonds of Eq. (4) then join the packs
    across the ridge, so one face's snow can hang from the other's."""
    faces = roof.roof_faces if pack.faces == "all" else [0]
    parts = []
    for f in faces:
        local = lattice_local(pack, rng)
        density = density_field(local, pack, rng)
        moisture = moisture_field(local, pack, rng)
        x = place_on_roof(local, pack, roof, face=f)
        frame = np.stack([roof.across[f], roof.up[f], roof.normal[f]])
        parts.append((x, density, moisture, frame))
    if len(parts) == 1:
        return parts[0]
    keep = [roof.below_ridge(p[0], f) for f, p in zip(faces, parts, strict=True)]
    face = np.concatenate([np.full(int(k.sum()), f) for f, k in enumerate(keep)])
    x, density, moisture = (
        np.concatenate([p[c][k] for p, k in zip(parts, keep, strict=True)])
        for c in range(3)
    )
    frames = np.stack([p[3] for p in parts])[face]
    ok = drop_ridge_overlaps(x, face, pack.radius)
    return x[ok], density[ok], moisture[ok], frames[ok]


def build_scene(scenario: Scenario) -> Scene:
    """S1: the resolved scenario's roof, particles and bonds, from its seed."""
    scenario = scenario.resolved()
    if scenario.roof.shape == "mesh":
        return build_mesh_scene(scenario)
    pack = scenario.snowpack
    roof = build_roof(scenario.roof)
    rng = np.random.default_rng(scenario.simulation.seed)
    x, density, moisture, frame = _lay_pack(pack, roof, rng)
    radius = np.full(len(x), pack.radius)
    mass = density * particle_volume(pack)
    bonds = build_bonds(scenario.bonds, x, radius, rng, pack.lattice, frame)
    guards = build_guards(scenario.guards, roof)
    model = build_model(
        scenario, radius, mass, bonds, roof, pack.lattice, guards=guards
    )
    state = State.at_rest(x, density, moisture, bonds.rest_length, n_guards=guards.n)
    return Scene(scenario=scenario, model=model, state=state)
