"""The bonded lattice is as strong as configured (issue 12), measured by the lab.

Tolerances are the issue's: tension within 10 % along the slope and across the
eave (the directions that decide an overhang), within 20 % normal to the roof,
basal shear within 10 %. Each figure is the mean of 3 specimens (seeds 0-2):
one cubic specimen scatters by up to +-9 % (its weakest bond, k -15 % by
bonds.randomness, fails first in a chain), an hcp one by 1-5 %. CI measures
350 kg/m^3 at w = 0.05 for both lattices; ``-m slow`` adds 200 and
500 kg/m^3 (q = F_t / F_a of the cohesion curve's ends) and w = 0 and 0.1.
"""

from __future__ import annotations

import numba
import pytest

from snowslide.config import Scenario
from snowslide.lab import strength as lab
from snowslide.lab.cantilever import beam_length, beam_stress, cantilever
from snowslide.lab.run import run_lab

TOLERANCE = {"across": 0.10, "slope": 0.10, "normal": 0.20}
SHEAR_TOLERANCE = 0.10
SEEDS = 3


@pytest.fixture(autouse=True)
def one_thread():
    before = numba.get_num_threads()
    numba.set_num_threads(1)  # specimens of 576-1,280 particles
    yield
    numba.set_num_threads(before)


def snow(lattice: str) -> Scenario:
    return Scenario().with_overrides({"snowpack.lattice": lattice})


def check_strengths(lattice, density, moisture):
    tension = run_lab("tension", snow(lattice), density, moisture, seeds=SEEDS)
    shear = run_lab("shear", snow(lattice), density, moisture, seeds=SEEDS)
    for r in tension.results:
        assert r["ratio"] == pytest.approx(1.0, abs=TOLERANCE[r["axis"]]), r
    for r in shear.results:
        assert r["ratio"] == pytest.approx(1.0, abs=SHEAR_TOLERANCE), r


# the default lattice in CI; the cubic one (not the default) behind -m slow:
# CI's whole run must stay under 15 minutes
@pytest.mark.parametrize(
    "lattice", ["hcp", pytest.param("cubic", marks=pytest.mark.slow)]
)
def test_tension_and_basal_shear_match_the_configured_strengths(lattice):
    check_strengths(lattice, 350.0, 0.05)


@pytest.mark.slow
@pytest.mark.parametrize("lattice", ["hcp", "cubic"])
@pytest.mark.parametrize(
    "density, moisture", [(200.0, 0.05), (500.0, 0.05), (350.0, 0.0), (350.0, 0.1)]
)
def test_the_calibration_holds_across_densities_and_moistures(
    lattice, density, moisture
):
    check_strengths(lattice, density, moisture)


def test_an_uncalibrated_hcp_lattice_is_twice_as_strong():
    """What the calibration corrects (physics.calibration): with every bond
    sharing sigma (2 r)^2 alone, the hcp bar along the slope is 2.15-2.17x."""
    from snowslide.physics import calibration

    saved = calibration.TENSION_FACTORS["hcp"]
    calibration.TENSION_FACTORS["hcp"] = saved * 0 + 1.0
    try:
        r = lab.tension(snow("hcp"), "slope", 350.0, 0.05)
    finally:
        calibration.TENSION_FACTORS["hcp"] = saved
    assert r.ratio == pytest.approx(2.16, rel=0.05)


def test_youngs_modulus_and_failure_strain_are_consistent():
    """Elastic-brittle: the strength is E times the failure strain, to the
    curvature of the last few records before the peak (< 15 %)."""
    r = lab.tension(snow("hcp"), "slope", 350.0, 0.05)
    assert r.youngs_modulus_pa > 0
    assert r.strength_pa == pytest.approx(
        r.youngs_modulus_pa * r.failure_strain, rel=0.15
    )


def test_compression_reports_the_mohr_coulomb_target():
    r = lab.compression(snow("hcp"), "slope", 350.0, 0.05)
    c = r.target_pa / 3.2361  # 2 cos(phi) / (1 - sin(phi)) at lambda = 0.5
    assert c == pytest.approx(
        lab.configured_strengths(snow("hcp").resolved(), 350.0, 0.05)[1], rel=1e-3
    )
    assert r.strength_pa > 0


def test_the_beam_formula_inverts():
    for theta in (0.0, 0.35, 0.7):
        length = beam_length(350.0, theta, 0.2, 3000.0, 9.81)
        assert beam_stress(350.0, theta, 0.2, length, 9.81) == pytest.approx(3000.0)


@pytest.mark.parametrize(
    "density",
    [
        pytest.param(
            200.0,
            marks=[
                pytest.mark.slow,
                pytest.mark.xfail(
                    strict=True,
                    reason="open: dry at 200 kg/m^3 the overhang breaks 1.33x "
                    "the beam length (mean of 3; 1.22 at w = 0.05), as since "
                    "the lab was built (7572df3)",
                ),
            ],
        ),
        # ~17 s: opt-in with the rest of the cantilever matrix, CI's time goes
        # to the thaw scene
        pytest.param(500.0, marks=pytest.mark.slow),
    ],
)
def test_the_overhang_breaks_at_the_beam_length(density):
    """Flat roof, 3 specimens, dry snow: within the issue's 25 % of beam theory
    (at w = 0.05 the wet-snow factor shortens the beams at 500 kg/m^3 to a
    few particles, where the lattice's steps show: 1.30)."""
    sc = snow("hcp").with_overrides({"roof.pitch_deg": 0.001})
    report = run_lab("cantilever", sc, density, 0.0, seeds=SEEDS)
    assert report.results[0]["length_ratio"] == pytest.approx(1.0, abs=0.25)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="open: at 350 kg/m^3 the overhang breaks 1.30x the beam length "
    "(mean of 3; docs/calibration.md): the lattice's bending strength is about "
    "1.7x its tensile strength",
)
def test_the_overhang_breaks_at_the_beam_length_at_350():
    sc = snow("hcp").with_overrides({"roof.pitch_deg": 0.001})
    report = run_lab("cantilever", sc, 350.0, 0.05, seeds=SEEDS)
    assert report.results[0]["length_ratio"] == pytest.approx(1.0, abs=0.25)


def test_one_cantilever_result_has_what_the_json_promises():
    r = cantilever(snow("hcp").with_overrides({"roof.pitch_deg": 20.0}), 500.0, 0.05)
    row = r.row()
    for key in ("strength_pa", "target_pa", "break_length_m", "beam_length_m"):
        assert row[key] is not None and row[key] > 0
