"""Each law of physics/ against its equation, as plain functions.

These run compiled and, in CI, once more with NUMBA_DISABLE_JIT=1, so the laws
are checked as the Python they read as. Inputs are tuples, as the kernels
give them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from snowslide.physics import bonds, contact, friction, ground, kinematics, roof

R = 0.03  # [m]
M = 0.05  # [kg]


def end(x, v=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0), r=R, m=M):
    return kinematics.End(tuple(map(float, x)), tuple(map(float, v)),
                          tuple(map(float, omega)), r, m)  # fmt: skip


SPRINGS = bonds.BondSprings(k_n=2.0e4, k_s=1.0e4, eta_n=0.0, eta_s=0.0)
STRONG = bonds.BondStrength(limit=1.0, cohesion=1.0e6, friction=0.5)


def test_eq6_stiffness_in_grams_per_cubic_centimetre():
    k = bonds.bond_stiffness(2.0e4, 200.0, 400.0, 0.1, 0.05)
    assert k == pytest.approx(2.0e4 / (0.2 + 1.0) * (1.0 - 0.075), rel=1e-14)


def test_damping_coefficient_of_the_reduced_mass():
    eta = bonds.damping_coefficient(0.5, 0.1, 0.3, 2.0e4)
    assert eta == pytest.approx(2.0 * 0.5 * math.sqrt(0.075 * 2.0e4), rel=1e-14)


def test_a_stretched_bond_pulls_its_ends_together_by_k_stretch():
    a, b = end((0, 0, 0)), end((2 * R + 1e-4, 0, 0))
    res = bonds.bond_force(a, b, 2 * R, SPRINGS, STRONG, 1e-5, (0.0, 0.0, 0.0))
    assert res.acting
    assert res.force[0] == pytest.approx(2.0e4 * 1e-4, rel=1e-9)  # toward b: +x
    assert res.force[1] == res.force[2] == 0.0
    assert res.arm_a + res.arm_b == pytest.approx(2 * R + 1e-4, rel=1e-15)


def test_a_rigid_rotation_moves_no_shear_spring():
    w = (0.0, 0.0, 3.0)  # [rad/s] about z through the pair's middle
    d = 2 * R
    a = end((-R, 0, 0), v=(0.0, -3.0 * R, 0.0), omega=w)
    b = end((R, 0, 0), v=(0.0, 3.0 * R, 0.0), omega=w)
    res = bonds.bond_force(a, b, d, SPRINGS, STRONG, 1e-3, (0.0, 0.0, 0.0))
    assert np.allclose(res.spring, 0.0, atol=1e-18)
    assert np.allclose(res.force, 0.0, atol=1e-12)


@pytest.mark.parametrize("stretch, broken", [(0.99e-2, False), (1.01e-2, True)])
def test_tension_breaks_past_the_elastic_limit(stretch, broken):
    strength = bonds.BondStrength(limit=0.01, cohesion=1.0e6, friction=0.5)
    rest = 2 * R
    b = end((rest * (1 + stretch), 0, 0))
    res = bonds.bond_force(end((0, 0, 0)), b, rest, SPRINGS, strength, 1e-5,
                           (0.0, 0.0, 0.0))  # fmt: skip
    assert res.acting is not broken
    if broken:  # a bond that breaks gives no force
        assert res.force == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "fn,lam,broken",
    [(-10.0, 0.5, False), (-1.0, 0.5, True), (10.0, 0.5, True), (-10.0, 0.0, True)],
)
def test_eq5_counts_only_compression(fn, lam, broken):
    # |F_s| = 5 N against F_a = 1 N + lambda |F_n| when compressive
    assert bonds.breaks_in_shear(5.0, fn, 1.0, lam) == broken
    assert bonds.breaks_in_shear_squared(25.0, fn, 1.0, lam) == broken


def test_shear_force_is_spring_plus_dashpot():
    f = bonds.bond_shear_force((1e-4, 0.0, 0.0), (0.0, 0.1, 0.0), 1.0e4, 3.0)
    assert f == pytest.approx((1.0, 0.3, 0.0))


def test_contact_pushes_overlapping_spheres_apart_by_k_overlap():
    law = contact.ContactLaw(k=2.0e4, zeta=0.0, mu=0.5, kt_ratio=0.5)
    a, b = end((0, 0, 0)), end((2 * R - 1e-4, 0, 0))
    res = contact.contact_force(a, b, law, 1e-5, (0.0, 0.0, 0.0), 2 * R)
    assert res.acting
    assert res.force[0] == pytest.approx(-2.0e4 * 1e-4, rel=1e-9)  # a pushed to -x


def test_apart_spheres_exert_nothing_and_forget_their_spring():
    law = contact.ContactLaw(k=2.0e4, zeta=0.3, mu=0.5, kt_ratio=0.5)
    res = contact.contact_force(end((0, 0, 0)), end((3 * R, 0, 0)), law, 1e-5,
                                (1e-5, 1e-5, 0.0), 2 * R)  # fmt: skip
    assert not res.acting and res.force == (0.0, 0.0, 0.0) and res.spring == (
        0.0, 0.0, 0.0)  # fmt: skip


def test_the_normal_contact_force_is_never_attractive():
    assert contact.contact_normal_force(1e-4, -10.0, 2.0e4, 50.0) == 0.0
    assert contact.contact_normal_force(1e-4, 0.0, 2.0e4, 50.0) == pytest.approx(2.0)


@pytest.mark.parametrize("e", [0.1, 0.3, 0.9])
def test_restitution_damping_ratio_is_the_exact_linear_relation(e):
    zeta = contact.restitution_damping_ratio(e)
    # e = exp(-zeta pi / sqrt(1 - zeta^2)) for a linear spring-dashpot
    assert math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta)) == pytest.approx(e)


def test_capped_spring_is_elastic_below_the_cap_and_exactly_the_cap_above():
    k = 1.0e4
    held = friction.capped_spring((1e-5, 0.0, 0.0), (0.0, 0.0, 0.0), 1e-4, k, 0.0, 1.0)
    assert not held.slipped and held.force == pytest.approx((0.1, 0.0, 0.0))
    slid = friction.capped_spring((1e-3, 0.0, 0.0), (0.0, 0.0, 0.0), 1e-4, k, 0.0, 1.0)
    assert slid.slipped
    assert math.hypot(*slid.force) == pytest.approx(1.0)  # exactly mu N
    assert slid.spring == pytest.approx((1.0 / k, 0.0, 0.0))  # cut back to carry it


SURFACE = roof.Surface(mu_s=0.4, mu_k=0.3, mu_wet=0.1, freeze=6.0e3, wet_strength=50.0)


def test_friction_cap_is_static_plus_adhesion_while_stuck_then_kinetic():
    cap = roof.friction_cap
    assert cap(10.0, SURFACE, 0.5, 7.0, 0.2, True, roof.ADHERED) == pytest.approx(4.5)
    assert cap(10.0, SURFACE, 0.5, 7.0, 0.2, False, roof.ADHERED) == pytest.approx(3.0)
    # frozen on: the freeze bond instead of adhesion; dry: friction alone
    assert cap(10.0, SURFACE, 0.5, 7.0, 0.2, True, roof.FROZEN) == pytest.approx(11.0)
    assert cap(10.0, SURFACE, 0.5, 7.0, 0.2, True, roof.DRY) == pytest.approx(4.0)
    # wet: mu_wet N plus the wet strength while it holds, mu_wet N once it slides
    assert cap(10.0, SURFACE, 0.5, 7.0, 0.2, True, roof.WET) == pytest.approx(1.2)
    assert cap(10.0, SURFACE, 0.5, 7.0, 0.2, False, roof.WET) == pytest.approx(1.0)


def test_only_a_sliding_wet_contact_feels_the_water_films_drag():
    law = roof.RoofLaw(k=2.0e4, zeta=0.0, kt_ratio=0.5, mu_s=0.4, mu_k=0.3)
    touch = roof.FacePoint(R - 1e-4, (0.0, 0.0, 1.0), True)
    rest = ((0.0, 0.0, 0.0), R, M, 0.0)

    def force(stuck, interface):
        return roof.roof_force(touch, *rest, stuck, interface, law, SURFACE, 1e-5,
                               (0.0,) * 3)  # fmt: skip

    # eta_water / h_film over the contact patch: 1.792e-3 Pa s / 0.1 mm
    assert force(False, roof.WET).drag == pytest.approx(17.92 * math.pi * R * R)
    assert force(True, roof.WET).drag == 0.0  # holding: its glide is the slow clock's
    dry = force(True, roof.DRY)
    assert dry.drag == 0.0 and dry.resting


def test_a_base_near_its_melting_point_that_slips_slides_wet():
    assert roof.broken_interface(roof.freeze_strength_scale(0.0)) == roof.WET
    assert roof.broken_interface(roof.freeze_strength_scale(-0.99)) == roof.WET
    assert roof.broken_interface(roof.freeze_strength_scale(-1.01)) == roof.DRY
    assert roof.broken_interface(1.0) == roof.DRY  # isothermal runs: no melt


def test_freeze_strength_rises_linearly_with_coldness_from_zero_at_melting():
    scale = roof.freeze_strength_scale
    assert scale(0.0) == 0.0 and scale(-4.0) == pytest.approx(1.0)  # the reference
    assert scale(-2.0) == pytest.approx(0.5)
    assert scale(-20.0) == pytest.approx(roof.FREEZE_SCALE_MAX)  # capped


def test_paper_adhesion_reads_as_a_stress():
    # Eq. (10) as printed: 90 - (79 - (1 + 0.3 (1 - w))) = 12 + 0.3 (1 - w)
    assert roof.paper_adhesion_stress(0.0) == pytest.approx(12.3)
    assert roof.paper_adhesion_stress(1.0) == pytest.approx(12.0)


FACE = dict(origin=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), across=(1.0, 0.0, 0.0),
            normal=(0.0, 0.0, 1.0), length=2.0, width=1.0)  # fmt: skip


def test_face_distance_is_the_height_over_the_face_and_from_the_rim_past_it():
    over = roof.nearest_on_face((0.5, 1.0, 0.02), **FACE)
    assert over.inside and over.distance == pytest.approx(0.02)
    assert over.normal == (0.0, 0.0, 1.0)
    below = roof.nearest_on_face((0.5, 1.0, -0.02), **FACE)
    assert below.normal[2] == -1.0  # below the plate: pushed down
    past = roof.nearest_on_face((0.5, -0.03, 0.04), **FACE)  # past the eave (s < 0)
    assert not past.inside and past.distance == pytest.approx(0.05)  # 3-4-5
    assert past.normal == pytest.approx((0.0, -0.6, 0.8))


def test_face_distance_is_continuous_across_the_eave():
    eps = 1e-9
    inside = roof.nearest_on_face((0.5, eps, 0.02), **FACE).distance
    outside = roof.nearest_on_face((0.5, -eps, 0.02), **FACE).distance
    assert inside == pytest.approx(outside, abs=1e-8)


def test_a_particle_resting_on_a_face_is_held_by_k_overlap():
    law = roof.RoofLaw(k=2.0e4, zeta=0.0, kt_ratio=0.5, mu_s=0.4, mu_k=0.3)
    touch = roof.FacePoint(R - 1e-4, (0.0, 0.0, 1.0), True)
    res = roof.roof_force(touch, (0.0, 0.0, 0.0), R, M, 0.0, True, roof.ADHERED,
                          law, SURFACE, 1e-5, (0.0, 0.0, 0.0))  # fmt: skip
    assert res.force[2] == pytest.approx(2.0, rel=1e-9) and not res.slipped


def test_ground_pushes_up_by_k_overlap_and_lets_go_above_r():
    law = ground.GroundLaw(k=2.0e3, zeta=0.0, mu=0.3, yield_stress=math.inf,
                           max_dent=0.0)  # fmt: skip
    res = ground.ground_force((0.0, 0.0, R - 1e-3), (0.0, 0.0, 0.0), R, M, law,
                              1e-5, (0.0, 0.0, 0.0), 0.0)  # fmt: skip
    assert res.touching and res.force[2] == pytest.approx(2.0)
    free = ground.ground_force((0.0, 0.0, 2 * R), (0.0, 0.0, 0.0), R, M, law,
                               1e-5, (0.0, 0.0, 0.0), 0.0)  # fmt: skip
    assert not free.touching and free.force == (0.0, 0.0, 0.0)


def test_a_snow_cover_holds_its_yield_force_and_keeps_its_dent():
    """Pressed past p_y pi r^2 the cover carries exactly that and compacts;
    unloaded, only the elastic part (p_y pi r^2 / k) springs back."""
    law = ground.GroundLaw(k=2.0e3, zeta=0.0, mu=0.3, yield_stress=1.0e3,
                           max_dent=1.0)  # fmt: skip
    yield_force = 1.0e3 * math.pi * R * R
    deep = R - 0.01  # 1 cm into the cover: k x 1 cm = 20 N > the yield force
    res = ground.ground_force((0.0, 0.0, deep), (0.0, 0.0, 0.0), R, M, law,
                              1e-5, (0.0, 0.0, 0.0), 0.0)  # fmt: skip
    assert res.force[2] == pytest.approx(yield_force, rel=1e-12)
    assert res.dent == pytest.approx(0.01 - yield_force / law.k, rel=1e-12)
    # lifted by less than the elastic part: still pushed, by k x what is left
    lift = 0.5 * yield_force / law.k
    up = ground.ground_force((0.0, 0.0, deep + lift), (0.0, 0.0, 0.0), R, M, law,
                             1e-5, (0.0, 0.0, 0.0), res.dent)  # fmt: skip
    assert up.force[2] == pytest.approx(0.5 * yield_force, rel=1e-9)
    # lifted past it: out of contact, the dent stays (no spring-back)
    off = ground.ground_force((0.0, 0.0, deep + 2 * lift), (0.0, 0.0, 0.0), R, M,
                              law, 1e-5, (0.0, 0.0, 0.0), res.dent)  # fmt: skip
    assert not off.touching and off.dent == res.dent


def test_a_snow_cover_pressed_flat_carries_the_load_like_the_ground():
    """Past its compaction depth the cover yields no more: the dent stops at
    max_dent and the spring carries k x (overlap - max_dent), past the yield
    force (the ground under the cover takes it)."""
    floor = 2.0e-3  # [m]
    law = ground.GroundLaw(k=2.0e3, zeta=0.0, mu=0.3, yield_stress=1.0e3,
                           max_dent=floor)  # fmt: skip
    yield_force = 1.0e3 * math.pi * R * R
    deep = R - 0.01  # 1 cm in: 8 mm past the compaction depth
    res = ground.ground_force((0.0, 0.0, deep), (0.0, 0.0, 0.0), R, M, law,
                              1e-5, (0.0, 0.0, 0.0), 0.0)  # fmt: skip
    assert res.dent == floor
    assert res.force[2] == pytest.approx(law.k * (0.01 - floor), rel=1e-12)
    assert res.force[2] > yield_force
    # a dent already at the floor stays there however hard it is pressed
    again = ground.ground_force((0.0, 0.0, deep - 0.01), (0.0, 0.0, 0.0), R, M,
                                law, 1e-5, (0.0, 0.0, 0.0), res.dent)  # fmt: skip
    assert again.dent == floor
    assert again.force[2] == pytest.approx(law.k * (0.02 - floor), rel=1e-12)


@pytest.mark.parametrize("angle", [1e-6, 1e-3, 0.3, 1.2])
def test_shear_spring_turns_into_the_new_plane_at_its_length(angle):
    rng = np.random.default_rng(3)
    for _ in range(20):
        n_old = rng.normal(size=3)
        n_old /= np.linalg.norm(n_old)
        u = np.cross(n_old, rng.normal(size=3)) * 1e-4  # tangent, ~0.1 mm
        axis = np.cross(n_old, rng.normal(size=3))
        axis /= np.linalg.norm(axis)
        n = n_old * math.cos(angle) + np.cross(axis, n_old) * math.sin(angle)
        t = np.array(kinematics.turn_into_plane(tuple(u), tuple(n)))
        assert abs(t @ n) <= 1e-12 * np.linalg.norm(u)  # tangent to the new n
        assert np.linalg.norm(t) == pytest.approx(np.linalg.norm(u), rel=1e-12)
