"""Scenario schema: defaults, overrides, resolution and TOML round trip (DESIGN §8)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snowslide.config import (
    ROOF_MATERIALS,
    SECTIONS,
    Scenario,
    ScenarioError,
    parse_override,
)
from snowslide.config.lattice import pack_extent
from snowslide.config.schema import GROUND_DEFAULTS, NAMED_TABLES

# -- defaults ---------------------------------------------------------------


def test_defaults_are_the_papers_table_ii() -> None:
    s = Scenario()
    p = s.snowpack
    assert p.nx * p.ny * p.nz == 1500  # particle number
    assert p.radius == 0.03  # 3 cm
    assert s.roof.pitch_deg == 40.0  # tilt angle of the roof


def test_defaults_are_designs_key_table() -> None:
    s = Scenario()
    assert s.simulation.duration > 0.0
    assert s.simulation.dt == "auto"
    assert s.simulation.seed == 0
    assert s.roof.shape == "shed"
    assert s.roof.pitch_deg == 40.0
    assert (s.roof.length, s.roof.width) == ("auto", "auto")  # fit the pack
    assert s.roof.eave_height == 3.0
    assert (s.roof.mu_static, s.roof.mu_kinetic) == ("auto", "auto")  # material
    assert s.roof.adhesion == "paper"
    assert (s.snowpack.nx, s.snowpack.ny, s.snowpack.nz) == (25, 15, 4)
    assert s.snowpack.radius == 0.03
    assert isinstance(s.snowpack.eave_gap, float)
    assert s.output.frame_interval == 1.0 / 30.0


def test_default_density_range_is_fastened_snow() -> None:
    # departs from DESIGN §6's 150-500: settled roof snow, Table I 0.25-0.50 g/cm^3
    p = Scenario().snowpack
    assert (p.density_min, p.density_max) == (250.0, 450.0)


def test_scenario_has_the_designs_sections() -> None:
    # [[guards]] is a list of tables, [materials.NAME] a table of named
    # tables: neither is a section (no --set guards.key)
    assert tuple(Scenario.model_fields) == (*SECTIONS, *NAMED_TABLES)
    assert NAMED_TABLES == ("materials", "guards")
    assert SECTIONS == (
        "simulation",
        "roof",
        "snowpack",
        "bonds",
        "contact",
        "ground",
        "output",
        "weather",
        "thermal",
    )


def test_empty_toml_file_is_the_default(tmp_path: Path) -> None:
    path = tmp_path / "empty.toml"
    path.write_text("", encoding="utf-8")
    assert Scenario.from_toml(path) == Scenario()


def test_empty_sections_are_the_default(tmp_path: Path) -> None:
    path = tmp_path / "sections.toml"
    path.write_text("".join(f"[{s}]\n" for s in SECTIONS), encoding="utf-8")
    assert Scenario.from_toml(path) == Scenario()


def test_toml_file_sets_keys(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        '[roof]\npitch_deg = 30\nshape = "gable"\n[snowpack]\nnx = 7\n',
        encoding="utf-8",
    )
    s = Scenario.from_toml(path)
    assert (s.roof.pitch_deg, s.roof.shape, s.snowpack.nx) == (30.0, "gable", 7)
    assert s.snowpack.ny == Scenario().snowpack.ny  # untouched keys keep defaults


# -- --set parsing ----------------------------------------------------------


@pytest.mark.parametrize(
    "text, key, value",
    [
        ("snowpack.nx=12", "snowpack.nx", 12),
        ("roof.pitch_deg=30.5", "roof.pitch_deg", 30.5),
        ("roof.pitch_deg=1e1", "roof.pitch_deg", 10.0),
        ("simulation.seed=1_000", "simulation.seed", 1000),
        ("snowpack.eave_gap=-0.2", "snowpack.eave_gap", -0.2),
        ("roof.shape=gable", "roof.shape", "gable"),  # bare word: plain text
        ('roof.shape="gable"', "roof.shape", "gable"),  # TOML string
        ("simulation.dt=auto", "simulation.dt", "auto"),
        ("roof.adhesion=paper", "roof.adhesion", "paper"),
        ("roof.pitch_deg=true", "roof.pitch_deg", True),  # bool, rejected later
        (" roof.pitch_deg = 25 ", "roof.pitch_deg", 25),  # spaces around are ok
        ("roof.material=a=b", "roof.material", "a=b"),  # split at the first '='
    ],
)
def test_parse_override(text: str, key: str, value: object) -> None:
    k, v = parse_override(text)
    assert (k, v) == (key, value)
    assert type(v) is type(value)  # 12 stays an int, 10.0 a float


def test_parse_override_needs_equals() -> None:
    with pytest.raises(ScenarioError, match=r"expected section\.key=value"):
        parse_override("roof.pitch_deg")


@pytest.mark.parametrize(
    "text, expect",
    [
        ("snowpack.nx=12", ("snowpack", "nx", 12)),
        ("roof.pitch_deg=30.5", ("roof", "pitch_deg", 30.5)),
        ("roof.shape=gable", ("roof", "shape", "gable")),
        ("simulation.dt=auto", ("simulation", "dt", "auto")),
        ("simulation.dt=0.0001", ("simulation", "dt", 0.0001)),
    ],
)
def test_parsed_override_applies(text: str, expect: tuple) -> None:
    section, key, value = expect
    s = Scenario().with_overrides(dict([parse_override(text)]))
    assert getattr(getattr(s, section), key) == value


# -- with_overrides ---------------------------------------------------------


def test_with_overrides_replaces_only_the_named_keys() -> None:
    base = Scenario()
    s = base.with_overrides({"roof.pitch_deg": 30, "snowpack.nx": 5})
    assert s.roof.pitch_deg == 30.0
    assert isinstance(s.roof.pitch_deg, float)  # an int for a float key is widened
    assert s.snowpack.nx == 5
    assert base.roof.pitch_deg == 40.0  # the original is unchanged (frozen)
    dump, ref = s.model_dump(), base.model_dump()
    dump["roof"].pop("pitch_deg"), ref["roof"].pop("pitch_deg")
    dump["snowpack"].pop("nx"), ref["snowpack"].pop("nx")
    assert dump == ref


def test_with_overrides_empty_is_identity() -> None:
    assert Scenario().with_overrides({}) == Scenario()


def test_with_overrides_last_write_wins_and_chains() -> None:
    s = (
        Scenario()
        .with_overrides({"roof.pitch_deg": 30})
        .with_overrides({"roof.pitch_deg": 35})
    )
    assert s.roof.pitch_deg == 35.0


@pytest.mark.parametrize(
    "overrides, match",
    [
        ({"roof.pich_deg": 30}, r"unknown key 'roof\.pich_deg'.*'roof\.pitch_deg'"),
        ({"rooof.pitch_deg": 30}, r"unknown section 'rooof'.*'roof'"),
        ({"pitch_deg": 30}, r"expected section\.key"),
        ({"roof.pitch_deg": 95}, r"roof\.pitch_deg = 95: .*less than 90"),
        ({"roof.pitch_deg": "steep"}, r"roof\.pitch_deg = 'steep': .*number"),
        ({"snowpack.nx": True}, r"snowpack\.nx = True: .*integer"),
    ],
)
def test_with_overrides_rejects(overrides: dict, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        Scenario().with_overrides(overrides)


def test_scenario_error_is_one_line() -> None:
    with pytest.raises(ScenarioError) as info:
        Scenario().with_overrides({"snowpack.density_min": 500})
    assert "\n" not in str(info.value)


# -- resolved() -------------------------------------------------------------


def test_resolved_fills_every_auto_of_the_roof() -> None:
    s = Scenario()
    r = s.resolved()
    p = s.snowpack
    along, across = pack_extent(p.lattice, p.radius, p.nx, p.ny, p.nz)
    assert isinstance(r.roof.length, float) and isinstance(r.roof.width, float)
    assert s.snowpack.eave_gap + along <= r.roof.length  # the pack fits the slope
    assert across <= r.roof.width  # and the eave
    mu_s = math.tan(math.radians(ROOF_MATERIALS[s.roof.material]))
    # resolved() rounds the friction to 6 decimals so scenario.toml stays readable
    assert r.roof.mu_static == pytest.approx(mu_s, abs=5e-7)
    assert r.roof.mu_kinetic == pytest.approx(0.8 * mu_s, abs=1e-6)
    assert r.roof.mu_kinetic <= r.roof.mu_static
    # the ground's "auto" keys take the kind's values (snow by default)
    assert r.ground.stiffness == GROUND_DEFAULTS["snow"]["stiffness"]
    assert r.ground.yield_stress == GROUND_DEFAULTS["snow"]["yield_stress"]
    assert r.ground.compaction_depth == GROUND_DEFAULTS["snow"]["compaction_depth"]
    # nothing outside the roof's and the ground's "auto" keys changes
    keep = {"roof", "ground"}
    assert r.model_dump(exclude=keep) == s.model_dump(exclude=keep)
    assert r.simulation.dt == "auto"  # resolved at run time, from the particles


@pytest.mark.parametrize("material", sorted(ROOF_MATERIALS))
def test_resolved_friction_follows_the_material(material: str) -> None:
    r = Scenario().with_overrides({"roof.material": material}).resolved()
    angle = math.radians(ROOF_MATERIALS[material])
    # rounded to 6 decimals by resolved()
    assert r.roof.mu_static == pytest.approx(math.tan(angle), abs=5e-7)


def test_resolved_keeps_explicit_values() -> None:
    s = Scenario().with_overrides(
        {
            "roof.length": 4.0,
            "roof.width": 3.0,
            "roof.mu_static": 0.5,
            "roof.mu_kinetic": 0.25,
        }
    )
    r = s.resolved()
    assert (r.roof.length, r.roof.width) == (4.0, 3.0)
    assert (r.roof.mu_static, r.roof.mu_kinetic) == (0.5, 0.25)


def test_resolved_kinetic_follows_an_explicit_static() -> None:
    r = Scenario().with_overrides({"roof.mu_static": 0.5}).resolved()
    assert r.roof.mu_kinetic == 0.4  # 0.8 mu_s, exact after rounding to 6 places


def test_resolved_is_idempotent() -> None:
    r = Scenario().resolved()
    assert r.resolved() == r


def test_resolved_roof_grows_with_the_pack() -> None:
    s = Scenario().with_overrides({"snowpack.ny": 60, "snowpack.nx": 80})
    r = s.resolved()
    p = s.snowpack
    along, across = pack_extent(p.lattice, p.radius, p.nx, p.ny, p.nz)
    assert s.snowpack.eave_gap + along <= r.roof.length
    assert across <= r.roof.width


def test_resolved_rejects_a_roof_too_short_for_the_pack() -> None:
    # the default pack reaches 0.38 m up the slope from the eave
    s = Scenario().with_overrides({"roof.length": 0.2})
    with pytest.raises(ScenarioError, match=r"roof\.length = 0\.2"):
        s.resolved()


# -- to_toml round trip -----------------------------------------------------


def _roundtrip(s: Scenario, tmp_path: Path) -> Scenario:
    path = tmp_path / "scenario.toml"
    path.write_text(s.to_toml(), encoding="utf-8")
    return Scenario.from_toml(path)


def _float_hexes(d: dict) -> dict:
    """Every float leaf as float.hex, so equality is bit-exact."""
    out: dict = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out[k] = _float_hexes(v)
        elif isinstance(v, float):
            out[k] = ("float", v.hex())
        else:
            out[k] = (type(v).__name__, v)
    return out


def test_to_toml_round_trips_the_resolved_default(tmp_path: Path) -> None:
    r = Scenario().resolved()
    back = _roundtrip(r, tmp_path)
    assert back == r
    assert _float_hexes(back.model_dump()) == _float_hexes(r.model_dump())
    assert back.resolved() == r  # nothing left to resolve


def test_to_toml_round_trips_awkward_floats(tmp_path: Path) -> None:
    s = Scenario().with_overrides(
        {
            "output.frame_interval": 1.0 / 3.0,
            "roof.pitch_deg": 0.1 + 0.2,
            "snowpack.radius": 0.03 * (1.0 + 2.0**-52),
            "snowpack.eave_gap": -1e-17,
            "bonds.stiffness": 1.2345678901234567e19,
            "simulation.dt": 5e-324,  # smallest subnormal
            "simulation.seed": 2**63 - 1,
        }
    )
    r = s.resolved()
    back = _roundtrip(r, tmp_path)
    assert _float_hexes(back.model_dump()) == _float_hexes(r.model_dump())


@settings(max_examples=40, deadline=None)  # deadline: pydantic's first validation
@given(
    pitch=st.floats(0.0, 90.0, exclude_min=True, exclude_max=True),
    radius=st.floats(1e-4, 0.2),
    gap=st.floats(-0.5, 0.5, allow_subnormal=True),
    interval=st.floats(1e-6, 60.0),
)
def test_to_toml_round_trips_any_floats(
    tmp_path_factory: pytest.TempPathFactory,
    pitch: float,
    radius: float,
    gap: float,
    interval: float,
) -> None:
    r = (
        Scenario()
        .with_overrides(
            {
                "roof.pitch_deg": pitch,
                "snowpack.radius": radius,
                "snowpack.eave_gap": gap,
                "output.frame_interval": interval,
            }
        )
        .resolved()
    )
    back = _roundtrip(r, tmp_path_factory.mktemp("rt"))
    assert _float_hexes(back.model_dump()) == _float_hexes(r.model_dump())
