"""The roof-material table and ``[materials.NAME]`` resolution (DESIGN §4, §11)."""

from __future__ import annotations

import math

import pytest

from snowslide.config import ROOF_MATERIALS, ScenarioError
from snowslide.config.materials import (
    FREEZE_STRENGTH,
    VALUE_KEYS,
    WET_FRICTION,
    resolve_material,
    resolve_materials,
    table_material,
)

ROOF_MATERIAL_TABLE = {name: table_material(name) for name in ROOF_MATERIALS}


def test_table_agrees_with_the_lab_angles_of_design_3a():
    for name, angle in ROOF_MATERIALS.items():
        m = ROOF_MATERIAL_TABLE[name]
        assert m.sliding_angle_deg == pytest.approx(angle, abs=1e-12)
        assert m.mu_static == pytest.approx(math.tan(math.radians(angle)), rel=1e-12)
    assert ROOF_MATERIAL_TABLE["painted_steel"].mu_static == pytest.approx(0.08)


def test_every_value_has_a_source_and_friction_is_ordered():
    for m in ROOF_MATERIAL_TABLE.values():
        for key in ("sliding_angle_deg", *VALUE_KEYS):
            assert m.sources[key], (m.name, key)
        assert 0.0 < m.mu_wet <= m.mu_kinetic <= m.mu_static
        assert m.adhesion is None and m.freeze_strength > 0.0
        assert m.mu_wet == min(WET_FRICTION[m.name], m.mu_kinetic)
    # PVC sheds at 6 degrees, modified bitumen holds to 57 (NRC)
    assert ROOF_MATERIAL_TABLE["pvc"].mu_static < ROOF_MATERIAL_TABLE["tpo"].mu_static
    assert ROOF_MATERIAL_TABLE["modified_bitumen"].mu_static > math.tan(
        math.radians(56)
    )


def test_the_built_in_roof_and_a_mesh_surface_get_the_same_values():
    from snowslide.config import Scenario

    for name in ROOF_MATERIALS:
        roof = Scenario().with_overrides({"roof.material": name}).resolved().roof
        m = ROOF_MATERIAL_TABLE[name]
        assert roof.mu_static == pytest.approx(m.mu_static, abs=1e-6)
        assert roof.mu_kinetic == pytest.approx(m.mu_kinetic, abs=1e-6)
        assert roof.mu_wet == pytest.approx(m.mu_wet, abs=1e-6)
        assert roof.freeze_strength == FREEZE_STRENGTH[name] == m.freeze_strength


def test_overrides_like_and_custom_materials():
    m = resolve_material("wall", {"like": "modified_bitumen", "freeze_strength": 1.0e5})
    assert m.name == "wall" and m.freeze_strength == 1.0e5
    assert m.mu_static == ROOF_MATERIAL_TABLE["modified_bitumen"].mu_static
    assert m.sources["freeze_strength"] == "materials.wall.freeze_strength"
    m = resolve_material("metal", {"mu_static": 0.5})  # kinetic, wet follow
    metal = ROOF_MATERIAL_TABLE["metal"]
    assert m.mu_kinetic == pytest.approx(0.4)
    assert m.mu_wet == pytest.approx(0.4 * metal.mu_wet / metal.mu_kinetic)
    assert m.sliding_angle_deg == pytest.approx(math.degrees(math.atan(0.5)))
    full = dict(
        mu_static=0.6, mu_kinetic=0.5, mu_wet=0.3, adhesion=20.0, freeze_strength=1e5
    )
    glass = resolve_material("glass", full)
    assert glass.mu_wet == 0.3 and glass.adhesion == 20.0
    assert glass.glide_viscosity == 0.0  # none unless given


@pytest.mark.parametrize(
    ("name", "table", "text"),
    [
        ("brick", None, "'brick' is not in the roof-material table"),
        ("brick", {"like": "marble"}, "materials.brick.like = 'marble'"),
        ("metal", {"mu_static": -1.0}, "materials.metal.mu_static = -1.0"),
        ("metal", {"mu_static": True}, "materials.metal.mu_static = True"),
        ("metal", {"friction": 0.3}, "materials.metal.friction: unknown key"),
        ("metal", {"mu_static": 0.2, "mu_kinetic": 0.3}, "must not exceed static"),
        ("metal", {"mu_wet": 0.5}, "never makes the roof grip more"),
        ("metal", {"adhesion": 1e9}, "materials.metal.adhesion = 1000000000.0"),
        ("metal", "slippery", "[materials.metal] must be a table"),
    ],
)
def test_bad_materials_are_one_line_errors(name, table, text):
    with pytest.raises(ScenarioError) as info:
        resolve_material(name, table)
    assert text in str(info.value) and "\n" not in str(info.value)


def test_mesh_materials_name_the_file():
    with pytest.raises(ScenarioError, match=r"^house\.obj: material 'brick'"):
        resolve_materials(["metal", "brick"], {}, source="house.obj")
    with pytest.raises(ScenarioError, match=r"\[materials\.metl\] names no surface"):
        resolve_materials(["metal"], {"metl": {"like": "metal"}}, source="house.obj")
    got = resolve_materials(["metal", "wall"], {"wall": {"like": "epdm"}})
    assert set(got) == {"metal", "wall"}
