"""The automatic step keeps a pack that nothing loads intact (DESIGN §7).

A 6 x 6 x 4 pack lies still on a roof whose friction (mu = 2) holds it, for
1 s at ``dt = "auto"`` (0.9 of the critical step of simulate.stability):
not one bond may break. Before, the rule ``0.1 sqrt(m_min / k_max)`` ignored
the dashpots, the ~12 bonds of a particle and its spin, and a uniform
350 kg/m^3 pack lost 518 of 7,439 bonds in 0.05 s lying still.

The pack starts settled, as a run does (simulate.settle): from unloaded
bonds, the first swing of a weak deep pack (150 kg/m^3, r >= 3 cm) overshoots
its static load and breaks a bond at any dt, down to 0.1 of the limit -- the
sudden load, not the step.

A bond that the settled pack's own weight already loads past its strength
(the settle holds every bond) breaks at the first step, at any dt: gravity
breaks it, not the step. In the whole matrix that happens once: the bottom
eave-side corner bond of a wet, light, coarse pack (150 kg/m^3, 15 % water,
r = 5 cm, hcp) settles at 1.22 x its tensile limit. So the test is that the
automatic step breaks exactly the bonds the static load overloads: none in
every other pack.
"""

from __future__ import annotations

import itertools
import math

import numba
import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.physics.bonds import breaks_in_shear_squared, breaks_in_tension
from snowslide.scene import build_scene
from snowslide.simulate import Engine
from snowslide.simulate.settle import settle
from snowslide.simulate.stability import oscillator_dt
from snowslide.simulate.timestep import auto_dt, step_limit

DURATION = 1.0  # [s]


def still_pack(density, moisture, lattice="hcp", radius=0.03, damping=0.6):
    rho = density if isinstance(density, tuple) else (density, density)
    w = moisture if isinstance(moisture, tuple) else (moisture, moisture)
    sc = Scenario().with_overrides(
        {
            "snowpack.nx": 6, "snowpack.ny": 6, "snowpack.nz": 4,
            "snowpack.lattice": lattice, "snowpack.radius": radius,
            "snowpack.density_min": rho[0], "snowpack.density_max": rho[1],
            "snowpack.moisture_min": w[0], "snowpack.moisture_max": w[1],
            "snowpack.eave_gap": 0.3, "roof.mu_static": 2.0, "roof.mu_kinetic": 2.0,
            "bonds.damping_ratio": damping,
        }
    )  # fmt: skip
    return build_scene(sc)


def overloaded(engine) -> set[int]:
    """Bonds the pack's present static state loads past their strength: the
    law's own tests (physics.bonds) on the springs alone, as the kernels
    apply them (tension; Eq. 5 on k_s |u| against F_a + lambda F_n_c)."""
    b, st, laws = engine.model.bonds, engine.state, engine.constants
    law = engine.model.bond_law
    stretch = np.linalg.norm(st.x[b.j] - st.x[b.i], axis=1) - st.bond_rest
    spring2 = (law.shear_ratio * laws.k_n) ** 2 * (st.shear**2).sum(axis=1)
    return {
        q
        for q in np.flatnonzero(st.intact).tolist()
        if breaks_in_tension(stretch[q], st.bond_rest[q], laws.limit[q])
        or breaks_in_shear_squared(
            spring2[q], laws.k_n[q] * stretch[q], laws.cohesion[q], law.friction
        )
    }


def bonds_lost(scene) -> tuple[set[int], set[int]]:
    """The bonds broken in DURATION from the settled pack (as a run starts),
    and those its settled static state already overloaded."""
    dt = auto_dt(scene, scene.scenario.simulation.dt_safety)
    before = numba.get_num_threads()
    numba.set_num_threads(1)  # 144 particles: faster on one thread
    try:
        assert not settle(scene.model, scene.state, dt).slid
        engine = Engine.from_scene(scene, dt)
        static = overloaded(engine)
        assert engine.advance(round(DURATION / dt)) == 0
    finally:
        numba.set_num_threads(before)
    return set(np.flatnonzero(~engine.state.intact).tolist()), static


# the cases and a spread of the matrix; the whole matrix: -m slow
CASES = [
    (350.0, 0.05, "hcp", 0.03, 0.6),  # the uniform pack
    (310.0, 0.0, "hcp", 0.03, 0.6),  # dry, 300-320 kg/m^3 lost ~480 bonds
    ((150.0, 550.0), (0.0, 0.15), "hcp", 0.03, 0.6),
    (550.0, 0.15, "hcp", 0.05, 1.0),
    (150.0, 0.0, "hcp", 0.02, 0.0),
    (350.0, (0.0, 0.15), "cubic", 0.03, 0.6),
    ((150.0, 550.0), 0.05, "cubic", 0.05, 1.0),
    (550.0, 0.0, "cubic", 0.03, 0.3),
]


@pytest.mark.parametrize("density, moisture, lattice, radius, damping", CASES)
def test_a_still_pack_keeps_every_bond_at_the_auto_dt(
    density, moisture, lattice, radius, damping
):
    lost, static = bonds_lost(still_pack(density, moisture, lattice, radius, damping))
    assert lost == static == set()


def test_a_bond_the_static_load_overloads_breaks_and_no_other():
    """The one pack of the matrix whose settled weight overloads a bond (the
    bottom corner bond at the eave, at 1.22 x its tensile limit): that bond
    breaks at once, at any damping, and the step breaks no other."""
    for damping in (0.0, 1.0):
        lost, static = bonds_lost(still_pack(150.0, 0.15, "hcp", 0.05, damping))
        assert len(static) == 1
        assert lost == static


FULL = list(
    itertools.product(
        [150.0, 350.0, 550.0, (150.0, 550.0)],
        [0.0, 0.15, (0.0, 0.15)],
        ["hcp", "cubic"],
        [0.01, 0.03, 0.05],
        [0.0, 0.3, 0.6, 1.0],
    )
)


@pytest.mark.slow
@pytest.mark.parametrize("density, moisture, lattice, radius, damping", FULL)
def test_the_whole_matrix_of_still_packs_keeps_every_bond(
    density, moisture, lattice, radius, damping
):
    lost, static = bonds_lost(still_pack(density, moisture, lattice, radius, damping))
    assert lost == static


@pytest.mark.parametrize("zeta", [0.0, 0.3, 0.6, 1.0, 2.0])
def test_the_oscillator_limit_is_the_schemes_own(zeta):
    """Just below the critical step a damped oscillator stepped by the kernels'
    scheme (v += a(x, v) dt; x += v dt) decays; just above it, it grows."""
    omega = 1.0
    for factor, grows in ((0.999, False), (1.001, True)):
        dt = factor * oscillator_dt(omega, zeta)
        x, v = 1.0, 0.0
        peaks = []
        for _ in range(10):  # the largest |x| of each of 10 runs of 500 steps
            peak = 0.0
            for _ in range(500):
                v += (-(omega**2) * x - 2.0 * zeta * omega * v) * dt
                x += v * dt
                peak = max(peak, abs(x))
            peaks.append(peak)
        # growth by 100x from the first stretch to the last (or overflow):
        # unstable; an undamped stable one just below the limit keeps a
        # bounded ellipse
        grew = not math.isfinite(peaks[-1]) or peaks[-1] > 100.0 * peaks[0]
        assert grew == grows, (zeta, factor, peaks)


def test_the_auto_dt_is_a_fraction_of_the_limit():
    scene = still_pack(350.0, 0.05)
    limit = step_limit(scene)
    assert limit.method == "lanczos"
    assert auto_dt(scene, 0.9) == pytest.approx(0.9 * limit.dt, rel=1e-12)
