"""Creep (physics.creep, simulate.slow.creep): bonds as Maxwell elements of the
snow's viscosity, so a cantilever of snow sags at the rate viscous beam
theory gives for that viscosity.

A Maxwell material under a constant load creeps at its elastic strain over
its relaxation time, everywhere at once (the correspondence principle: the
elastic solution with E replaced by eta d/dt). So a self-weighted cantilever,
whose elastic tip deflection is ``q L^4 / (8 E I)`` (Euler-Bernoulli), sags at
``q L^4 / (8 eta I) = 3 rho g L^4 / (2 eta h^2)`` for a rectangular section
of depth h. The test builds the cantilever from the scenario's own lattice,
bonds and laws (the lab's specimen), clamps its two root rows, lets it settle
into its elastic sag, then runs the slow clock's creep step (the function runs
use) and lets the beam find its new equilibrium after each, and fits the rate.

Gravity is scaled to 1 % so the beam stays in the linear regime the theory is
for (its elastic sag is 1.5 % of its length, 2.7 cm over 1.8 m; at full
gravity this soft lattice would sag by its own length). The settling between
creep steps is a damped dynamic relaxation to 0.1 % of a step's creep, not
the runs' 100 kinetic-damped steps: this tests the creep law, not how fast the
runs' quasi-static response follows it.
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.constants import GRAVITY
from snowslide.lab.loading import grip_engine
from snowslide.lab.specimen import specimen
from snowslide.physics.creep import (
    LATTICE_MODULUS,
    crocus_eta,
    crocus_viscosity,
    relax_bonds,
    relaxation_time,
)
from snowslide.simulate.slow import creep

pytestmark = pytest.mark.heavy  # ~15 s: ./dev test --quick skips it

RHO, WET = 350.0, 0.05  # [kg/m^3], liquid water mass fraction [-]
SCALE = 0.01  # gravity's share (module docstring)
SLOW_DT, SLOW_STEPS = 2400.0, 3  # [s]: 2 h, a quarter of the relaxation time


def test_crocus_viscosity():
    """Vionnet et al. (2012) Eq. 7: 3.3e10 Pa s for dry 350 kg/m^3 snow at
    0 degC; e^0.5 stiffer 5 K colder; 1 / (1 + 60 theta_w) when wet."""
    dry = 7.62e6 * (350.0 / 250.0) * math.exp(0.023 * 350.0)
    assert crocus_viscosity(350.0, 0.0, 0.0) == pytest.approx(dry, rel=1e-12)
    assert dry == pytest.approx(3.34e10, rel=0.01)
    assert crocus_viscosity(350.0, -5.0, 0.0) == pytest.approx(dry * math.exp(0.5))
    theta_w = 0.05 * 350.0 / 1000.0
    wet = crocus_viscosity(350.0, 0.0, 0.05)
    assert wet == pytest.approx(dry / (1.0 + 60.0 * theta_w), rel=1e-12)


def test_the_compiled_laws_round_as_libm_does():
    """The creep laws run compiled with libm's exp (issue 33 item 5): bit for
    bit the law written with Python's math.exp, whatever numpy's exp (its
    AVX-512 routine rounds differently) gives."""
    rng = np.random.default_rng(3)
    rho = rng.uniform(150.0, 600.0, 500)
    temp = -rng.uniform(0.0, 20.0, 500)
    wet = rng.uniform(0.0, 0.1, 500)
    want = [crocus_eta.py_func(*args) for args in zip(rho, temp, wet, strict=True)]
    assert np.array_equal(crocus_viscosity(rho, temp, wet), np.array(want))
    tau = rng.uniform(10.0, 1e5, 500)
    rest, shear = np.zeros(500), np.ones((500, 3))
    relax_bonds(rest, np.ones(500), shear, tau, 60.0, np.ones(500, dtype=bool))
    keep = np.array([math.exp(-60.0 / t) for t in tau])
    assert np.array_equal(shear[:, 1], keep)
    assert np.array_equal(rest, 1.0 - keep)


def test_a_maxwell_bond_held_at_its_length_relaxes_exponentially():
    """Held at a fixed length, the spring's stretch and the shear spring decay
    as exp(-t / tau), whatever the step: each step is exact."""
    tau = np.array([100.0, 1000.0])
    for dt, n in ((1.0, 300), (30.0, 10), (300.0, 1)):
        rest = np.zeros(2)
        shear = np.ones((2, 3))
        intact = np.array([True, True])
        for _ in range(n):
            relax_bonds(rest, 1.0 - rest, shear, tau, dt, intact)
        np.testing.assert_allclose(1.0 - rest, np.exp(-300.0 / tau), rtol=1e-12)
        np.testing.assert_allclose(shear[:, 0], np.exp(-300.0 / tau), rtol=1e-12)
    broken = np.array([False, False])
    rest, shear = np.zeros(2), np.ones((2, 3))
    relax_bonds(rest, np.ones(2), shear, tau, 100.0, broken)
    assert not rest.any() and (shear == 1.0).all()  # a broken bond keeps its state


def test_the_lattice_relaxes_with_the_snows_viscosity():
    """tau = eta / E with E the lattice's Young's modulus, c_L k / (r_i + r_j)."""
    k, span, eta = 1.88e4, 0.06, 3.0e10
    for lattice, c in LATTICE_MODULUS.items():
        assert relaxation_time(eta, k, span, lattice) == pytest.approx(
            eta / (c * k / span)
        )


class Cantilever:
    """The scenario's snow as a cantilever along y (the slope axis), ``nz``
    layers deep, its two root rows a clamp 1e9 times heavier."""

    def __init__(self, counts, lattice="hcp"):
        sc = Scenario().with_overrides({"snowpack.lattice": lattice})
        spec = specimen(sc, counts, RHO, WET, gravity=True)
        model, state = spec.scene.model, spec.scene.state
        model = dataclasses.replace(model, gravity=SCALE * model.gravity)
        y = spec.local[:, 1]
        self.clamp = y <= y.min() + 1.5 * spec.steps[1]
        self.tip = y >= y.max() - 1e-9
        # the free length, from the clamp's last row to the tip's; depth: the
        # layers' share of the section (the lattice's layer step each)
        self.length = float(y.max() - y[self.clamp].max())
        self.depth = float(spec.steps[2] * counts[2])
        state.temperature[:] = 0.0
        spec.scene.model = model
        self.engine = grip_engine(spec.scene, self.clamp)
        constants = self.engine.constants
        # the fundamental bending mode by beam theory (the lattice's modulus):
        # dynamic relaxation damps it critically
        e = (
            LATTICE_MODULUS[lattice]
            * float(constants.k_n.mean())
            / (2 * sc.snowpack.radius)
        )
        self.modulus = e
        self.omega = 3.516 / self.length**2 * self.depth * math.sqrt(e / (12.0 * RHO))
        self.level = 0.0
        self.level = self.sag()  # the unloaded tip's height below the clamp's

    def sag(self) -> float:
        """The tip's deflection below the clamp [m], from where it began."""
        x = self.engine.state.x
        return float(x[self.clamp, 2].mean() - x[self.tip, 2].mean()) - self.level

    def settle(self, seconds: float) -> None:
        """Damped dynamic relaxation: the speeds decay at 2 omega (critical for
        the fundamental mode). The clamp is never moved back (a jump of its
        position would slip every bond spring it holds): every 10 steps it gets
        the upward speed 5.5 g dt that gravity takes from it again by the 10th
        step, so that it ends each 10 where it began (were it stopped instead,
        it would fall 0.2 mm a second and the beam, damped, lag behind it:
        -0.06 % of its sag a period)."""
        eng, st = self.engine, self.engine.state
        keep = math.exp(-2.0 * self.omega * 10 * eng.dt)
        lift = 5.5 * eng.model.gravity * eng.dt
        for _ in range(int(seconds / (10 * eng.dt))):
            eng.advance(10)
            st.v *= keep
            st.omega *= keep
            st.v[self.clamp] = (0.0, 0.0, lift)
            st.omega[self.clamp] = 0.0


@pytest.fixture(autouse=True)
def one_thread():
    before = numba.get_num_threads()
    numba.set_num_threads(1)  # 576 particles
    yield
    numba.set_num_threads(before)


@pytest.mark.slow  # ~30 s of a quiet machine: CI's whole run stays under 15 min
def test_cantilever_sags_at_the_viscous_beam_rate():
    """4 x 36 x 4 hcp particles of r = 3 cm: 1.8 m long, 0.20 m deep.

    Measured (seed 0): the rate is 0.991 of the Maxwell identity and 1.11 of
    Euler-Bernoulli; settling 1, 2 or 4 periods a step moves both by 0.5 %.
    Tolerances. Against the Maxwell identity (sag rate = elastic sag / tau)
    3 %: what the settling leaves and the drift taken off (0.5 %), jitter.
    Against Euler-Bernoulli 20 %, the issue's: the lattice beam is softer than
    the continuum one (measured, elastic and creeping alike: +31 % at 3
    layers, +12 % at 4, +5 % in a cubic lattice of 3): four planes of particle
    centres have 15/16 of a solid section's I, and where the root sits, half
    a row either way of the clamp's last, moves L^4 by 6 %.
    """
    beam = Cantilever((4, 36, 4))
    eng = beam.engine
    period = 2.0 * math.pi / beam.omega
    beam.settle(4.0 * period)
    before = beam.sag()
    beam.settle(period)
    elastic = beam.sag()
    # what one period of settling still moves it: -0.06 % of the sag, steady
    # (not a decay: the vibrating bonds' shear springs turned into their new
    # planes ratchet by second-order amounts, more so with no bond damping);
    # taken off the creep steps' settling alike
    drift = elastic - before
    assert abs(drift) < 1e-3 * elastic  # settled
    settling = 1.5 * period
    sags = [elastic]
    for k in range(SLOW_STEPS):
        creep(eng.model, eng.state, eng.constants, SLOW_DT)
        beam.settle(settling)
        sags.append(beam.sag() - drift * (k + 1) * settling / period)
    t = SLOW_DT * np.arange(SLOW_STEPS + 1)
    rate = float(np.polyfit(t, sags, 1)[0])
    assert np.all(np.diff(sags) > 0.0)  # it sags, step after step

    eta = float(crocus_viscosity(RHO, 0.0, WET))
    tau = eta / beam.modulus
    # each creep step takes up 1 - exp(-dt / tau) of the elastic stretch (exact
    # at a fixed length): under a fixed load that is the rate dt / tau, less
    # its second-order term (-4 % at dt / tau = 0.08)
    maxwell = elastic * (1.0 - math.exp(-SLOW_DT / tau)) / SLOW_DT
    assert rate == pytest.approx(maxwell, rel=0.03)

    g = SCALE * GRAVITY
    theory = 1.5 * RHO * g * beam.length**4 / (eta * beam.depth**2)
    assert rate == pytest.approx(theory, rel=0.20), rate / theory
