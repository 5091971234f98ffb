"""The landing zone's front against NIED's point mass (DESIGN §12).

A loose row of three particles (cubic lattice, no jitter, bonds a thousandth
of their default strength, no adhesion, ``mu_static = mu_kinetic = mu``)
starts at the ridge of a shed roof, slides off and lands. The front of the
landing zone (``throw_max_m``) is the particle that started at the ridge:
every particle slides with the same acceleration, so the one with the longest
slide leaves the eave fastest and lands farthest.

The honest reference for it is the point mass of :func:`point_mass_reach`
moved to where that particle's centre is: it starts ``L - r`` up the slope (its
centre is ``r`` below the ridge), slides on the plane ``r`` above the roof,
leaves the eave at ``(y, z) = (r sin t, H + r cos t)`` and lands, by the
landing criterion, when its centre is ``1.5 r`` above the ground. NIED's own
number (from the ridge line at the roof surface to ``z = 0``) differs from it
by a few centimetres and is printed beside it.

The row's front lands beyond that point mass: its particles land within
``2 r`` of each other (the front one first, slower), and the front one sinks
into the snow cover and ploughs to a stop where it lands
(physics.ground.plough_force), so the rear ones strike it there and are
deflected on, by 4-16 cm (1.5-5.5 r) in these cases; a single particle, which
has nothing to strike, lands within 2.5 % of the point mass (the second
test).
"""

from __future__ import annotations

import math

import pytest

from snowslide.analysis.hazard import RoofInfo, hazard_figures, point_mass_reach
from snowslide.config import Scenario

R = 0.03  # [m] particle radius
L, H = 1.5, 1.2  # [m] slope length of the roof, eave height
CASES = [(mu, pitch) for pitch in (30.0, 45.0) for mu in (0.08, 0.1, 0.3)]


def loose_row(mu: float, pitch: float, n: int = 3) -> Scenario:
    along = n * 2 * R  # n touching particles along the slope
    return Scenario().with_overrides(
        {
            "simulation.duration": 2.0,
            "roof.pitch_deg": pitch,
            "roof.length": L,
            "roof.width": 1.0,
            "roof.walls": False,  # the roof alone: no house under 1 m
            "roof.eave_height": H,
            "roof.mu_static": mu,
            "roof.mu_kinetic": mu,
            "roof.adhesion": 0.0,
            "snowpack.nx": 1,
            "snowpack.ny": n,
            "snowpack.nz": 1,
            "snowpack.lattice": "cubic",
            "snowpack.jitter": 0.0,
            "snowpack.eave_gap": L - along,  # the pack's top edge at the ridge
            "bonds.tensile_scale": 1e-3,
            "bonds.shear_scale": 1e-3,
        }
    )


def reference(mu: float, pitch: float) -> float:
    th = math.radians(pitch)
    drop = H + R * math.cos(th) - 1.5 * R  # launch height of the centre to 1.5 r
    return R * math.sin(th) + point_mass_reach(L - R, pitch, mu, drop)


@pytest.mark.parametrize(("mu", "pitch"), CASES)
def test_front_of_landing_zone_matches_point_mass(mu, pitch, tmp_path):
    from snowslide.simulate import run

    run(loose_row(mu, pitch), out=tmp_path)
    fig, detail = hazard_figures(tmp_path, RoofInfo.from_run(tmp_path))
    assert fig["landings"] == 3  # the row came apart: three point-like landings
    ref = reference(mu, pitch)
    nied = point_mass_reach(L, pitch, mu, H)
    print(
        f"mu {mu} pitch {pitch}: sim {fig['throw_max_m']:.3f} m, point mass "
        f"{ref:.3f} m, NIED {nied:.3f} m"
    )
    # from 2 % short (the single particle's bound) to 6 r beyond: the rear
    # particle strikes the stopped front one (module docstring)
    assert 0.98 * ref <= fig["throw_max_m"] <= ref + 6.0 * R


@pytest.mark.parametrize(("mu", "pitch"), CASES)
def test_single_particle_lands_at_the_point_mass_reach(mu, pitch, tmp_path):
    from snowslide.simulate import run

    run(loose_row(mu, pitch, n=1), out=tmp_path)
    fig, _ = hazard_figures(tmp_path, RoofInfo.from_run(tmp_path))
    assert fig["landings"] == 1
    print(f"mu {mu} pitch {pitch}: one particle {fig['throw_max_m']:.3f} m")
    # 2.5 %: a stick-slip spring and penalty contacts, not ideal Coulomb and
    # rigid contact (measured 0-2.2 %, largest at the lowest friction)
    assert fig["throw_max_m"] == pytest.approx(reference(mu, pitch), rel=0.025)
