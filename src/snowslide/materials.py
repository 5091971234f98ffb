"""Roof materials: snow friction, adhesion and freeze-bond strength, with sources.

Each surface of a mesh roof names a material (OBJ ``usemtl``); its values come
from :data:`ROOF_MATERIAL_TABLE` unless a scenario's ``[materials.NAME]`` sets
them (DESIGN §4, §11). Every number carries its source; those no measurement
backs are marked "estimate" with what they rest on.

Sources (see also docs/references.md):

- NRC: NRC Publications Archive record cbda0dec-b838-42ac-9361-28cddc8b5d19,
  https://nrc-publications.canada.ca/eng/view/object/?id=cbda0dec-b838-42ac-9361-28cddc8b5d19
  (tilting-table tests of fresh snow on roofing samples: average sliding
  angles PVC 6, TPO 15, EPDM 20, modified bitumen 57, painted industrial
  metal profile 22 degrees; mu_s = tan of the angle).
- NIED: snow on new painted steel, mu ~ 0.08 (DESIGN §3a, "Sources of numbers").
- Paper Eq. (10), read as a stress (DESIGN §4): F_a = 12 + 0.3 (1 - w) Pa.
- Ronneberg, Laforte, Volat, He & Zhang (2019), "The effect of ice type on ice
  adhesion", AIP Advances 9, 055304: centrifuge tests on bare aluminium,
  0.28 +- 0.08 MPa (bulk water ice) to 0.78 +- 0.10 MPa (precipitation ice).
- Makkonen (2012), "Ice adhesion - theory, measurements and countermeasures",
  J. Adhesion Sci. Technol. 26, 413-445: adhesion falls with the substrate's
  surface energy (low-energy polymers hold ice less than metals).
- Harbin ice-roof interface tests, Front. Earth Sci. 10:862134 (2022),
  doi:10.3389/feart.2022.862134: the interface shear strength grows with the
  surface roughness and with the ice's contact-area ratio.
- Taylor, "Snow loads on sloping roofs: two pilot studies in the Ottawa area",
  Can. J. Civ. Eng. (NRC Canada, accepted 1984): rough shingled test roofs kept
  more snow than smooth metal ones as the slope grew.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from snowslide.config import ScenarioError

ICE_DENSITY = 917.0  # [kg/m^3]
KINETIC_OVER_STATIC = 0.8  # estimate, as config.KINETIC_OVER_STATIC
WET_OVER_KINETIC = 0.5  # estimate: no measured wet/dry ratio was found
PAPER_ADHESION = 12.0 + 0.3  # [Pa] Eq. (10) as DESIGN §4 reads it, at w = 0
FREEZE_METAL = 0.28e6  # [Pa] Ronneberg et al. 2019, bulk water ice on aluminium

_EST_KINETIC = "estimate: 0.8 mu_s (config.KINETIC_OVER_STATIC); no kinetic data"
_EST_WET = "estimate: half the dry kinetic value (a meltwater film); no data found"
_ADHESION = "paper Eq. (10) read as a stress (DESIGN §4); not material-specific"
_FREEZE_METAL = "Ronneberg et al. 2019: bulk water ice on bare aluminium, 0.28 MPa"
_FREEZE_POLY = (
    "estimate: half the metal value; low-energy polymer (Makkonen 2012), no "
    "measurement on this membrane found"
)
_FREEZE_ROUGH = (
    "estimate: twice the metal value; rough granular surface (Harbin 2022: "
    "strength grows with roughness), no measurement found"
)


@dataclass(slots=True, frozen=True)
class RoofMaterial:
    """Snow-roof interface values of one material (DESIGN §4).

    sliding_angle_deg : lab sliding angle of snow [deg]; mu_static = tan of it
    mu_static, mu_kinetic : dry friction while stuck / once slipping [-]
    mu_wet            : friction with meltwater at the base [-]
    adhesion          : dry adhesion shear stress [Pa] (Eq. (10) at w = 0)
    freeze_bond       : shear strength of ice frozen to the surface [Pa];
                        for snow see :func:`freeze_bond_stress`
    sources           : field name -> source, or "estimate: ..."
    """

    name: str
    sliding_angle_deg: float
    mu_static: float
    mu_kinetic: float
    mu_wet: float
    adhesion: float
    freeze_bond: float
    sources: Mapping[str, str]


def _material(name, angle, angle_source, freeze, freeze_source) -> RoofMaterial:
    mu_s = math.tan(math.radians(angle))
    return RoofMaterial(
        name=name,
        sliding_angle_deg=angle,
        mu_static=mu_s,
        mu_kinetic=KINETIC_OVER_STATIC * mu_s,
        mu_wet=WET_OVER_KINETIC * KINETIC_OVER_STATIC * mu_s,
        adhesion=PAPER_ADHESION,
        freeze_bond=freeze,
        sources={
            "sliding_angle_deg": angle_source,
            "mu_static": "tan(sliding_angle_deg)",
            "mu_kinetic": _EST_KINETIC,
            "mu_wet": _EST_WET,
            "adhesion": _ADHESION,
            "freeze_bond": freeze_source,
        },
    )


ROOF_MATERIAL_TABLE: dict[str, RoofMaterial] = {
    m.name: m
    for m in (
        _material(
            "painted_steel",
            math.degrees(math.atan(0.08)),
            "NIED: new painted steel, mu = 0.08",
            FREEZE_METAL,
            _FREEZE_METAL,
        ),
        _material(
            "pvc", 6.0, "NRC: PVC membrane, 6 deg", 0.5 * FREEZE_METAL, _FREEZE_POLY
        ),
        _material(
            "tpo", 15.0, "NRC: TPO membrane, 15 deg", 0.5 * FREEZE_METAL, _FREEZE_POLY
        ),
        _material(
            "epdm", 20.0, "NRC: EPDM membrane, 20 deg", 0.5 * FREEZE_METAL, _FREEZE_POLY
        ),
        _material(
            "metal",
            22.0,
            "NRC: painted metal profile, 22 deg",
            FREEZE_METAL,
            _FREEZE_METAL,
        ),
        _material(
            "standing_seam_metal",
            22.0,
            "NRC painted metal profile (22 deg), assigned: a painted steel panel",
            FREEZE_METAL,
            _FREEZE_METAL,
        ),
        _material(
            "modified_bitumen",
            57.0,
            "NRC: modified bitumen membrane, 57 deg",
            2.0 * FREEZE_METAL,
            _FREEZE_ROUGH,
        ),
        _material(
            "asphalt_shingle",
            57.0,
            "estimate: as modified bitumen (57 deg), the nearest measured "
            "bituminous surface; Taylor 1984: shingles keep more snow than metal",
            2.0 * FREEZE_METAL,
            _FREEZE_ROUGH,
        ),
    )
}
VALUE_KEYS = ("mu_static", "mu_kinetic", "mu_wet", "adhesion", "freeze_bond")


def freeze_bond_stress(material: RoofMaterial, density):
    """Freeze-bond strength of snow of ``density`` [kg/m^3] on the material [Pa].

    Estimate: ice bonds only where grains touch the roof, a fraction taken
    as the snow's ice volume fraction rho / 917 (Harbin 2022: the strength
    grows with the contact-area ratio). Works on numbers and numpy arrays.
    """
    return material.freeze_bond * density / ICE_DENSITY


def _value(name: str, key: str, val) -> float:
    ok = isinstance(val, int | float) and not isinstance(val, bool)
    if not ok or not math.isfinite(val) or val < 0.0:
        raise ScenarioError(f"materials.{name}.{key} = {val!r}: allowed a number >= 0")
    if key.startswith("mu_") and val > 10.0:
        raise ScenarioError(f"materials.{name}.{key} = {val!r}: allowed 0 <= mu <= 10")
    return float(val)


def resolve_material(name: str, table: Mapping | None = None) -> RoofMaterial:
    """The material ``name``: the table's, overridden by a ``[materials.NAME]`` table.

    table : keys ``like`` (a table material to start from) and any of
            VALUE_KEYS; a name not in the table needs ``like`` or all values.
            A new mu_static brings mu_kinetic and mu_wet along by the table's
            ratios unless they are given too.
    """
    table = dict(table or {})
    unknown = sorted(set(table) - {"like", *VALUE_KEYS})
    if unknown:
        raise ScenarioError(
            f"materials.{name}.{unknown[0]}: unknown key; allowed like, "
            + ", ".join(VALUE_KEYS)
        )
    like = table.pop("like", name if name in ROOF_MATERIAL_TABLE else None)
    if like is not None and like not in ROOF_MATERIAL_TABLE:
        raise ScenarioError(
            f"materials.{name}.like = {like!r}: allowed "
            + ", ".join(ROOF_MATERIAL_TABLE)
        )
    if like is None:
        missing = [k for k in VALUE_KEYS if k not in table]
        if missing:
            raise ScenarioError(
                f"material {name!r} is not in the roof-material table "
                f"({', '.join(ROOF_MATERIAL_TABLE)}): give [materials.{name}] a "
                f"'like' or all of {', '.join(VALUE_KEYS)} (missing {missing[0]})"
            )
        base = RoofMaterial(name, float("nan"), 0, 0, 0, 0, 0, {})
    else:
        base = replace(ROOF_MATERIAL_TABLE[like], name=name)
    values = {k: _value(name, k, v) for k, v in table.items()}
    if "mu_static" in values:  # friction not given follows the new mu_static
        mu_s = values["mu_static"]
        values.setdefault("mu_kinetic", KINETIC_OVER_STATIC * mu_s)
        values.setdefault("mu_wet", WET_OVER_KINETIC * values["mu_kinetic"])
        values["sliding_angle_deg"] = math.degrees(math.atan(mu_s))
    out = replace(
        base,
        **values,
        sources={**base.sources, **{k: f"materials.{name}.{k}" for k in table}},
    )
    if out.mu_kinetic > out.mu_static:
        raise ScenarioError(
            f"materials.{name}: mu_kinetic = {out.mu_kinetic:g} > mu_static = "
            f"{out.mu_static:g}: kinetic friction must not exceed static"
        )
    return out


def resolve_materials(
    names: Iterable[str], tables: Mapping[str, Mapping], source: str = ""
) -> dict[str, RoofMaterial]:
    """Materials of a mesh's surfaces (``roof.group_material``), by name.

    A ``[materials.NAME]`` table no surface uses is an error too (a typo).
    Errors are one line; with ``source`` (the mesh file) they start with it.
    """
    names = list(dict.fromkeys(names))
    prefix = f"{source}: " if source else ""
    extra = sorted(set(tables) - set(names))
    if extra:
        raise ScenarioError(
            f"{prefix}[materials.{extra[0]}] names no surface material of the "
            f"mesh; its materials are {', '.join(map(repr, names))}"
        )
    try:
        return {n: resolve_material(n, tables.get(n)) for n in names}
    except ScenarioError as exc:
        raise ScenarioError(f"{prefix}{exc}") from None
