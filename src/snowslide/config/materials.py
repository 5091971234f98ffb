"""Roof materials: static sliding angles of snow measured in the lab and the
interface of a thawing pack, per material, with sources (DESIGN §3a, §4, §10, §11).

``mu_s = tan(angle)``; the kinetic coefficient is taken as 0.8 mu_s, the usual
static/kinetic ratio of snow on smooth solids. Painted steel: NIED's mu = 0.08
for new painted steel; membranes: NRC Canada's lab sliding angles (PVC 6 deg,
TPO 15, EPDM 20, metal 22, modified bitumen 57); see docs/references.md.
The built-in roofs take one material (``roof.material``); each surface of a
mesh roof names its own (OBJ ``usemtl``), and ``[materials.NAME]`` overrides
any value (:func:`resolve_material`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from snowslide.errors import ScenarioError

ROOF_MATERIALS: dict[str, float] = {
    "painted_steel": math.degrees(math.atan(0.08)),
    "pvc": 6.0,
    "tpo": 15.0,
    "epdm": 20.0,
    "metal": 22.0,
    "modified_bitumen": 57.0,
    # assigned, not measured: a standing-seam panel is painted steel sheet
    # (NRC's painted metal profile); shingles are bituminous and granular,
    # the nearest measured surface is modified bitumen (Taylor 1984: shingled
    # test roofs kept more snow than smooth metal ones as the slope grew)
    "standing_seam_metal": 22.0,
    "asphalt_shingle": 57.0,
}
KINETIC_OVER_STATIC = 0.8

# The interface of a thawing pack (DESIGN §4, §10), per material.
# Wet kinetic friction [-]: meltwater at the base lubricates smooth roofing;
# NIED's mu = 0.08 on new painted steel and the slide of wet roof snow on
# metal at 5-10 degrees are the anchors for smooth surfaces (estimates for
# the membranes; modified bitumen's granules keep most of their grip).
WET_FRICTION: dict[str, float] = {
    "painted_steel": 0.06,
    "pvc": 0.06,
    "tpo": 0.1,
    "epdm": 0.15,
    "metal": 0.1,
    "modified_bitumen": 0.6,
    "standing_seam_metal": 0.1,
    "asphalt_shingle": 0.6,
}
# Freeze-bond shear strength [Pa] of snow frozen onto the roof: ice on roofing
# holds 0.1-1 MPa at -4...-8 C and more on rougher surfaces (direct shear,
# Frontiers in Earth Science 2022, doi:10.3389/feart.2022.862134); snow
# touches the roof over a few percent of its area, so its freeze bond is
# taken as ~2 % of that: an estimate that holds a 0.5 m pack on any pitch
# until meltwater reaches the base, which is what sets the release.
FREEZE_STRENGTH: dict[str, float] = {
    "painted_steel": 6.0e3,
    "pvc": 5.0e3,
    "tpo": 5.0e3,
    "epdm": 8.0e3,
    "metal": 6.0e3,
    "modified_bitumen": 2.0e4,
    "standing_seam_metal": 6.0e3,
    "asphalt_shingle": 2.0e4,
}
# Wet strength [Pa]: the shear a wet base holds beyond mu_wet N before it
# lets go (DESIGN §4: the glide regime's limit; past it the interface slides
# on mu_wet N and a water film's drag). An estimate: no lab tau(v) law of wet
# snow on roofing is published. Smooth roofing is bounded by NRC CBD-228
# (sudden release of wet-based roof snow "even at 10 degrees": 0.3 m of
# 300 kg/m^3 snow at 10 degrees on mu_wet 0.1 drives 66 Pa beyond friction,
# so smooth roofing holds less); membranes and granular surfaces, which
# keep more of their grip wet, more.
WET_STRENGTH: dict[str, float] = {
    "painted_steel": 50.0,
    "pvc": 50.0,
    "tpo": 100.0,
    "epdm": 150.0,
    "metal": 50.0,
    "modified_bitumen": 500.0,
    "standing_seam_metal": 50.0,
    "asphalt_shingle": 500.0,
}
# [m/s] glide of a wet base carrying its whole wet strength: 1 cm an hour.
# Snow glides at mm to m a day (WSL-SLF, gliding avalanches; Clarke &
# McClung 1999), and wet roof snow glides at mm to cm an hour before it lets
# go; so the glide viscosity of a wet interface, tau - mu_wet sigma = eta_g v
# below the wet strength, is eta_g = wet_strength / GLIDE_RATE (an estimate).
GLIDE_RATE = 0.01 / 3600.0
GLIDE_VISCOSITY: dict[str, float] = {
    name: tau / GLIDE_RATE for name, tau in WET_STRENGTH.items()
}

# A built-in house's walls (brick, render, siding) against the snow that
# meets them (scene.build): they hold no snow, so the snow slides down them
# and does not stick: Coulomb friction of a rough solid, no adhesion, no
# freeze bond (a wall is vertical and warm from inside). mu 0.5 is an
# estimate; where the snow lands beside the wall hardly depends on it.
WALL: dict[str, float] = {"mu_s": 0.5, "mu_k": 0.5, "mu_wet": 0.5, "freeze": 0.0,
                          "glide": 0.0, "wet_strength": 0.0,
                          "adhesion": 0.0}  # fmt: skip

_SOURCES = {
    "painted_steel": "NIED: new painted steel, mu = 0.08",
    "pvc": "NRC: PVC membrane, 6 deg",
    "tpo": "NRC: TPO membrane, 15 deg",
    "epdm": "NRC: EPDM membrane, 20 deg",
    "metal": "NRC: painted metal profile, 22 deg",
    "modified_bitumen": "NRC: modified bitumen membrane, 57 deg",
    "standing_seam_metal": "assigned: NRC painted metal profile, 22 deg",
    "asphalt_shingle": "estimate: as modified bitumen (57 deg); Taylor 1984",
}
_EST = {
    "mu_kinetic": "estimate: 0.8 mu_s (KINETIC_OVER_STATIC); no kinetic data",
    "mu_wet": "estimate: WET_FRICTION (meltwater film), at most mu_kinetic",
    "adhesion": "paper Eq. (10) of the moisture, read as a stress (DESIGN §4)",
    "freeze_strength": "estimate: ~2 % of ice-on-roofing shear strength "
    "(Frontiers 2022), FREEZE_STRENGTH",
    "glide_viscosity": "estimate: wet_strength / (1 cm/h), glide rates of "
    "WSL-SLF and Clarke & McClung 1999 (GLIDE_VISCOSITY)",
    "wet_strength": "estimate: below the 66 Pa of a 10-degree release "
    "(NRC CBD-228) on smooth roofing (WET_STRENGTH)",
}
# the keys of a [materials.NAME] table besides "like"
VALUE_KEYS = (
    "mu_static", "mu_kinetic", "mu_wet", "adhesion", "freeze_strength",
    "glide_viscosity", "wet_strength",
)  # fmt: skip
_LIMITS = {
    "adhesion": 1.0e5,
    "freeze_strength": 1.0e7,
    "glide_viscosity": 1.0e12,
    "wet_strength": 1.0e5,
}


@dataclass(slots=True, frozen=True)
class RoofMaterial:
    """Snow-roof interface values of one material (DESIGN §4).

    sliding_angle_deg : lab sliding angle of snow [deg]; mu_static = tan of it
    mu_static, mu_kinetic : dry friction while stuck / once slipping [-]
    mu_wet            : friction with meltwater at the base [-]
    adhesion          : dry adhesion shear stress [Pa], or None for Eq. (10)
                        of each particle's moisture
    freeze_strength   : shear strength of the snow's freeze bond [Pa] at
                        -4 degC (physics.roof.freeze_strength_scale)
    glide_viscosity   : viscous glide of a wet interface [Pa s/m]
    wet_strength      : shear a wet interface holds beyond mu_wet N [Pa]
    sources           : field name -> source, or "estimate: ..."
    """

    name: str
    sliding_angle_deg: float
    mu_static: float
    mu_kinetic: float
    mu_wet: float
    adhesion: float | None
    freeze_strength: float
    glide_viscosity: float
    wet_strength: float
    sources: Mapping[str, str]


def table_material(name: str) -> RoofMaterial:
    """The table's values of a material named in :data:`ROOF_MATERIALS`."""
    angle = ROOF_MATERIALS[name]
    mu_s = math.tan(math.radians(angle))
    mu_k = KINETIC_OVER_STATIC * mu_s
    return RoofMaterial(
        name=name,
        sliding_angle_deg=angle,
        mu_static=mu_s,
        mu_kinetic=mu_k,
        mu_wet=min(WET_FRICTION[name], mu_k),
        adhesion=None,
        freeze_strength=FREEZE_STRENGTH[name],
        glide_viscosity=GLIDE_VISCOSITY[name],
        wet_strength=WET_STRENGTH[name],
        sources={
            "sliding_angle_deg": _SOURCES[name],
            "mu_static": "tan(sliding_angle_deg)",
            **_EST,
        },
    )


def _value(name: str, key: str, val) -> float:
    ok = isinstance(val, int | float) and not isinstance(val, bool)
    hi = 10.0 if key.startswith("mu_") else _LIMITS[key]
    if not ok or not math.isfinite(val) or not (0.0 <= val <= hi):
        raise ScenarioError(
            f"materials.{name}.{key} = {val!r}: allowed a number 0 <= value <= {hi:g}"
        )
    return float(val)


def resolve_material(name: str, table: Mapping | None = None) -> RoofMaterial:
    """The material ``name``: the table's, overridden by a ``[materials.NAME]`` table.

    table : keys ``like`` (a table material to start from) and any of
            VALUE_KEYS; a name not in the table needs ``like`` or the three
            friction values (the interface then has no freeze bond or glide
            unless given, and Eq. (10) adhesion). A new mu_static brings
            mu_kinetic and mu_wet along by the table's ratios unless given.
    """
    if table is not None and not isinstance(table, Mapping):
        raise ScenarioError(
            f"[materials.{name}] must be a table of keys, got {table!r}"
        )
    table = dict(table or {})
    unknown = sorted(set(table) - {"like", *VALUE_KEYS})
    if unknown:
        raise ScenarioError(
            f"materials.{name}.{unknown[0]}: unknown key; allowed like, "
            + ", ".join(VALUE_KEYS)
        )
    like = table.pop("like", name if name in ROOF_MATERIALS else None)
    if like is not None and (not isinstance(like, str) or like not in ROOF_MATERIALS):
        raise ScenarioError(
            f"materials.{name}.like = {like!r}: allowed " + ", ".join(ROOF_MATERIALS)
        )
    if like is None:
        if "mu_static" not in table:
            raise ScenarioError(
                f"material {name!r} is not in the roof-material table "
                f"({', '.join(ROOF_MATERIALS)}): give [materials.{name}] a "
                f"'like' or at least mu_static"
            )
        base = RoofMaterial(name, float("nan"), 0.0, 0.0, 0.0, None, 0.0, 0.0, 0.0, {})
    else:
        base = replace(table_material(like), name=name)
    values: dict = {k: _value(name, k, v) for k, v in table.items()}
    if "mu_static" in values:  # friction not given follows the new mu_static
        mu_s = values["mu_static"]
        values.setdefault("mu_kinetic", KINETIC_OVER_STATIC * mu_s)
        wet_share = base.mu_wet / base.mu_kinetic if base.mu_kinetic > 0 else 1.0
        values.setdefault("mu_wet", wet_share * values["mu_kinetic"])
        values["sliding_angle_deg"] = math.degrees(math.atan(mu_s))
    if "mu_wet" not in values:  # meltwater never makes the roof grip more
        mu_k = values.get("mu_kinetic", base.mu_kinetic)
        values["mu_wet"] = min(values.get("mu_wet", base.mu_wet), mu_k)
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
    if out.mu_wet > out.mu_kinetic:
        raise ScenarioError(
            f"materials.{name}: mu_wet = {out.mu_wet:g} > mu_kinetic = "
            f"{out.mu_kinetic:g}: meltwater never makes the roof grip more"
        )
    return out


def resolve_materials(
    names: Iterable[str], tables: Mapping[str, Mapping], source: str = ""
) -> dict[str, RoofMaterial]:
    """Materials of a mesh's surfaces (``group_material``), by name.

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
