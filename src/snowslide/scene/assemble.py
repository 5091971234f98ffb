"""The Model of a scene (S1): its laws' parameters from the resolved scenario,
and the :class:`Scene` that pairs it with the initial State. Both the
built-in roofs (scene.build) and the mesh roofs (scene.meshscene) assemble
their scenes here."""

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
