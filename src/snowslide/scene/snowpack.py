"""The initial snowpack, step S1 (DESIGN §6).

A lattice of particles on the first roof face, with the density field of the
paper's Figs. 1-2 (denser at the middle of the width, toward the eave and at
the bottom, plus noise) and the moisture field of Fig. 3 (wetter deep inside
the pack than near its free surfaces), then the EDEM bonds of Eq. (4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from snowslide.config import Scenario, Snowpack
from snowslide.physics.bonds import (
    bond_stiffness,
    damping_coefficient,
    jamieson_shear_strength,
    sigrist_tensile_strength,
)
from snowslide.physics.roof import adhesion_force, paper_adhesion_stress
from snowslide.scene.roof import RoofGeometry, build_roof
from snowslide.state import BondState, ParticleState


@dataclass(slots=True)
class Scene:
    """Initial state of a run: particles, bonds and roof, all SI."""

    scenario: Scenario  # resolved
    particles: ParticleState
    bonds: BondState
    roof: RoofGeometry


def _lattice_steps(pack: Snowpack) -> tuple[float, float, float]:
    """(row spacing along the slope, layer spacing, particle volume) [m, m, m^3]."""
    r = pack.radius
    if pack.lattice == "hcp":
        return (
            math.sqrt(3.0) * r,
            2.0 * math.sqrt(2.0 / 3.0) * r,
            4.0 * math.sqrt(2.0) * r**3,
        )
    return 2.0 * r, 2.0 * r, 8.0 * r**3


def pack_extent(pack: Snowpack) -> tuple[float, float]:
    """Size of the pack (along the slope, along the eave) [m]."""
    r = pack.radius
    dy, _, _ = _lattice_steps(pack)
    shift = r if pack.lattice == "hcp" else 0.0
    along = (
        2.0 * r + dy * (pack.ny - 1) + (shift / math.sqrt(3.0) if pack.nz > 1 else 0.0)
    )
    across = 2.0 * r * pack.nx + (shift if (pack.ny > 1 or pack.nz > 1) else 0.0)
    return along, across


def lattice_local(pack: Snowpack, rng: np.random.Generator) -> NDArray[np.float64]:
    """(N, 3) particle centres in pack coordinates (across, up-slope, height) [m].

    The origin is the pack's corner at its lower (eave-side) edge on the roof
    plane; jitter moves centres by up to ``jitter * r`` per axis, never below
    the roof plane.
    """
    r = pack.radius
    dy, dz, _ = _lattice_steps(pack)
    k, j, i = np.meshgrid(
        np.arange(pack.nz), np.arange(pack.ny), np.arange(pack.nx), indexing="ij"
    )
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    if pack.lattice == "hcp":
        a = r + 2.0 * r * i + r * ((j + k) % 2)  # layer B: rows shifted by r
        s = r + dy * j + (r / math.sqrt(3.0)) * (k % 2)
    else:
        a = r + 2.0 * r * i
        s = r + dy * j
    h = r + dz * k
    pts = np.stack([a, s, h], axis=1).astype(np.float64)
    pts += rng.uniform(-1.0, 1.0, size=pts.shape) * pack.jitter * r
    pts[:, 2] = np.maximum(pts[:, 2], r)
    return pts


def density_field(
    local: NDArray[np.float64], pack: Snowpack, rng: np.random.Generator
) -> NDArray[np.float64]:
    """Density [kg/m^3] per particle, Figs. 1-2 plus noise, inside the range.

    Each trend is a score in [0, 1]: across the width 1 - (2u - 1)^2 (1 at the
    middle), along the slope 1 - u (1 at the eave edge), in depth 1 - u (1 at
    the bottom); noise is uniform in [0, 1]. Their weighted mean maps linearly
    onto [density_min, density_max].
    """
    u = _unit_coords(local)
    scores = (
        pack.density_width_weight * (1.0 - (2.0 * u[:, 0] - 1.0) ** 2)
        + pack.density_slope_weight * (1.0 - u[:, 1])
        + pack.density_depth_weight * (1.0 - u[:, 2])
        + pack.density_noise * rng.uniform(0.0, 1.0, size=len(local))
    )
    total = (
        pack.density_width_weight
        + pack.density_slope_weight
        + pack.density_depth_weight
        + pack.density_noise
    )
    return pack.density_min + (pack.density_max - pack.density_min) * scores / total


def moisture_field(
    local: NDArray[np.float64], pack: Snowpack, rng: np.random.Generator
) -> NDArray[np.float64]:
    """Moisture [-] per particle, Fig. 3: wetter with depth below the free surfaces.

    The depth score is the distance to the nearest free surface (top, the two
    side edges, the eave-side and ridge-side edges; the base lies on the roof)
    over its largest value in the pack.
    """
    lo, hi = local.min(axis=0), local.max(axis=0)
    dist = np.minimum.reduce(
        [
            local[:, 0] - lo[0],
            hi[0] - local[:, 0],
            local[:, 1] - lo[1],
            hi[1] - local[:, 1],
            hi[2] - local[:, 2],
        ]
    )
    depth = dist / dist.max() if dist.max() > 0.0 else np.zeros(len(local))
    w_d, w_n = pack.moisture_depth_weight, pack.moisture_noise
    score = (w_d * depth + w_n * rng.uniform(0.0, 1.0, size=len(local))) / (w_d + w_n)
    return pack.moisture_min + (pack.moisture_max - pack.moisture_min) * score


def _unit_coords(local: NDArray[np.float64]) -> NDArray[np.float64]:
    lo, hi = local.min(axis=0), local.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    return (local - lo) / span


def _bonded_pairs(p: ParticleState, extension: float):
    """Pairs of Eq. (4), sorted by (i, j) with i < j, and their distances.

    Written to keep the transient memory small (a 1M-particle pack has ~5.5M
    pairs): int32 indices, per-axis distances, the candidates dropped early.
    """
    tree = cKDTree(p.x)
    pairs = tree.query_pairs(
        extension * 2.0 * float(p.radius.max()), output_type="ndarray"
    )
    del tree
    order = np.lexsort((pairs[:, 1], pairs[:, 0])) if len(pairs) else np.zeros(0, int)
    i = pairs[order, 0].astype(np.int32)
    j = pairs[order, 1].astype(np.int32)
    del pairs, order
    d2 = np.zeros(len(i))
    for a in range(3):
        d2 += (p.x[j, a] - p.x[i, a]) ** 2
    d = np.sqrt(d2)
    del d2
    keep = d <= extension * (p.radius[i] + p.radius[j])
    return i[keep], j[keep], d[keep]


def build_bonds(
    scenario: Scenario, p: ParticleState, rng: np.random.Generator
) -> BondState:
    """Bonds of Eq. (4) with stiffness (6), damping and strengths (DESIGN §3, §3a).

    A bond's breaking force is the measured strength at the pair's mean density
    times the bond's cross-section (2 r)^2, scaled by ``tensile_scale`` or
    ``shear_scale`` and by k_ij / k: wetter or mismatched pairs, whose spring
    (6) is weaker, also break sooner (the paper's rules A and B). The elastic
    limit is the tensile breaking force over k_ij L0, unless
    ``bonds.elastic_limit`` fixes it.
    """
    b = scenario.bonds
    i, j, d = _bonded_pairs(p, b.extension)
    nb = len(i)
    # the laws are scalar @njit functions; their Python bodies vectorise on arrays
    k_n = bond_stiffness.py_func(
        b.stiffness, p.density[i], p.density[j], p.moisture[i], p.moisture[j]
    )
    k_n *= 1.0 + b.randomness * rng.uniform(-1.0, 1.0, size=nb)
    eta_n = damping_coefficient.py_func(b.damping_ratio, p.mass[i], p.mass[j], k_n)
    # breaking forces: strength x cross-section (2 r)^2 x k_ij / k
    area = (p.radius[i] + p.radius[j]) ** 2
    weaken = k_n / b.stiffness
    rho = 0.5 * (p.density[i] + p.density[j])
    tau = (
        jamieson_shear_strength(rho)
        if b.shear_strength == "jamieson"
        else np.full(nb, float(b.shear_strength))
    )
    cohesion = b.shear_scale * tau * area * weaken
    del tau
    if b.elastic_limit == "auto":
        sigma_t = (
            sigrist_tensile_strength(rho)
            if b.tensile_strength == "sigrist"
            else np.full(nb, float(b.tensile_strength))
        )
        f_tension = b.tensile_scale * sigma_t * area * weaken
        limit = f_tension / (k_n * d)
    else:
        limit = np.full(nb, float(b.elastic_limit))
    return BondState(
        i=i,
        j=j,
        rest_length=d,
        k_n=k_n,
        eta_n=eta_n,
        limit=limit,
        cohesion=cohesion,
        shear=np.zeros((nb, 3)),
        intact=np.ones(nb, dtype=np.bool_),
    )


def new_particles(
    scenario: Scenario, x, radius, mass, density, moisture, v=None, omega=None
) -> ParticleState:
    """Particles at rest (unless ``v``/``omega``), stuck to the roof, with the
    roof adhesion of ``roof.adhesion``: Eq. (10) of their moisture, or a stress."""
    n = len(x)
    if scenario.roof.adhesion == "paper":
        stress = paper_adhesion_stress(moisture)
    else:
        stress = np.full(n, float(scenario.roof.adhesion))
    return ParticleState(
        x=np.ascontiguousarray(x, dtype=np.float64),
        v=np.zeros((n, 3)) if v is None else v,
        omega=np.zeros((n, 3)) if omega is None else omega,
        radius=radius,
        mass=mass,
        density=density,
        moisture=moisture,
        adhesion=adhesion_force(stress, radius),
        roof_spring=np.zeros((n, 3)),
        roof_stuck=np.ones(n, dtype=np.int8),
        roof_face=np.full(n, -1, dtype=np.int32),
        ground_spring=np.zeros((n, 3)),
    )


def build_scene(scenario: Scenario) -> Scene:
    """S1: the resolved scenario's roof, particles and bonds, from its seed."""
    scenario = scenario.resolved()
    pack = scenario.snowpack
    roof = build_roof(scenario.roof)
    rng = np.random.default_rng(scenario.simulation.seed)
    local = lattice_local(pack, rng)
    density = density_field(local, pack, rng)
    moisture = moisture_field(local, pack, rng)
    _, across = pack_extent(pack)
    width = float(roof.width[0])
    face = np.column_stack(
        [local[:, 0] + 0.5 * (width - across), local[:, 1] + pack.eave_gap, local[:, 2]]
    )
    x = roof.world(0, face)
    n = len(x)
    _, _, volume = _lattice_steps(pack)
    radius = np.full(n, pack.radius)
    mass = density * volume
    particles = new_particles(scenario, x, radius, mass, density, moisture)
    bonds = build_bonds(scenario, particles, rng)
    return Scene(scenario=scenario, particles=particles, bonds=bonds, roof=roof)
