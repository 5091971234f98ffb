"""Scene construction: a resolved scenario -> Model + initial State (S1)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from snowslide.config import Scenario
from snowslide.config.materials import WALL
from snowslide.model import BondParameters, BondTopology, Model, RoofSurfaces
from snowslide.physics.contact import ContactLaw, restitution_damping_ratio
from snowslide.physics.ground import GroundLaw
from snowslide.physics.roof import RoofLaw
from snowslide.roof.faces import RoofGeometry
from snowslide.roof.guards import GuardSet
from snowslide.scene.bonds import build_bonds
from snowslide.scene.guards import build_guards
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


@dataclass(slots=True)
class Scene:
    """A run's start: the resolved scenario, the Model and the initial State."""

    scenario: Scenario
    model: Model
    state: State


def bond_parameters(scenario: Scenario, lattice: str | None) -> BondParameters:
    """The bond laws of ``[bonds]``; ``lattice``: the S1 lattice whose
    calibration the strengths get (None: none)."""
    b = scenario.bonds
    return BondParameters(
        stiffness=b.stiffness,
        shear_ratio=b.shear_ratio,
        damping_ratio=b.damping_ratio,
        friction=b.friction,
        tensile_strength=None
        if b.tensile_strength == "sigrist"
        else float(b.tensile_strength),
        tensile_scale=b.tensile_scale,
        shear_strength=None
        if b.shear_strength == "jamieson"
        else float(b.shear_strength),
        shear_scale=b.shear_scale,
        elastic_limit=None if b.elastic_limit == "auto" else float(b.elastic_limit),
        lattice=lattice,
        fracture_energy=None
        if b.fracture_energy == "brittle"
        else float(b.fracture_energy),
    )


def build_model(
    scenario: Scenario,
    radius: NDArray[np.float64],
    mass: NDArray[np.float64],
    bonds: BondTopology,
    roof: RoofGeometry,
    lattice: str | None = None,
    surfaces: RoofSurfaces | None = None,
    triangle_grid=None,
    triangle_cell: float = 1.0,
    guards: GuardSet | None = None,
) -> Model:
    """The Model of particles with these radii [m] and masses [kg] (resolved
    scenario: friction and roof size filled in); ``lattice``: S1's lattice,
    whose calibration the bond strengths get; ``surfaces``: a mesh roof's
    per-face materials (default: every face of ``[roof]``'s), and its
    triangle grid and cell [m]; ``guards``: the snow guards (None: none)."""
    sc = scenario
    c, r, g = sc.contact, sc.roof, sc.ground
    return Model(
        radius=radius,
        mass=mass,
        bonds=bonds,
        bond_law=bond_parameters(sc, lattice),
        contact=ContactLaw(
            k=c.stiffness,
            zeta=restitution_damping_ratio(c.restitution),
            mu=c.friction,
            kt_ratio=c.tangential_ratio,
        ),
        roof_law=RoofLaw(
            k=r.stiffness,
            zeta=r.damping_ratio,
            kt_ratio=r.tangential_ratio,
            mu_s=float(r.mu_static),
            mu_k=float(r.mu_kinetic),
        ),
        adhesion_stress=None if r.adhesion == "paper" else float(r.adhesion),
        ground=GroundLaw(
            k=float(g.stiffness),
            zeta=restitution_damping_ratio(float(g.restitution)),
            mu=g.friction,
            yield_stress=math.inf if g.kind == "rigid" else float(g.yield_stress),
            max_dent=0.0 if g.kind == "rigid" else float(g.compaction_depth),
        ),
        skin=c.skin * float(radius.max()),
        roof=roof,
        surfaces=surfaces if surfaces is not None else _planar_surfaces(r, roof),
        triangle_grid=triangle_grid,
        triangle_cell=triangle_cell,
        guards=guards,
    )


def _planar_surfaces(r, roof: RoofGeometry) -> RoofSurfaces:
    """A built-in roof's faces take ``[roof]``'s material; its house's walls
    take :data:`~snowslide.config.materials.WALL`'s."""
    faces = RoofSurfaces.uniform(
        roof.n_faces, float(r.mu_static), float(r.mu_kinetic), float(r.mu_wet),
        float(r.freeze_strength), float(r.glide_viscosity), float(r.wet_strength),
    )  # fmt: skip
    walls = roof.wall_faces
    if len(walls) == 0:
        return faces
    arrays = faces.arrays()
    for key, value in WALL.items():
        arrays[key][walls] = value
    return RoofSurfaces(**arrays)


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
        from snowslide.scene.meshscene import build_mesh_scene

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
