"""Scenario schema and TOML in/out (DESIGN §8).

Every key has a default, so ``Scenario()`` (or an empty TOML file) is the
paper's Table II scene: 1,500 particles of r = 3 cm on a 40-degree roof.
Keys that depend on others (``roof.length``, ``roof.mu_static``, ...) may be
left ``"auto"`` in a file; :meth:`Scenario.resolved` fills them in, and the
resolved scenario is what a run writes to ``scenario.toml``.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import (
    BaseModel,
    ValidationError,
    field_validator,
    model_validator,
)

from snowslide.config.errors import (
    ScenarioError,
    check_known_keys,
    format_validation_error,
    unknown,
)
from snowslide.config.guards import Guard, check_guard_tables, check_on_planar_roof
from snowslide.config.lattice import pack_extent
from snowslide.config.materials import (
    FREEZE_STRENGTH,
    GLIDE_VISCOSITY,
    KINETIC_OVER_STATIC,
    ROOF_MATERIALS,
    WET_FRICTION,
    WET_STRENGTH,
)
from snowslide.config.sections import (  # re-exported
    GROUND_DEFAULTS,
    Bonds,
    Contact,
    Ground,
    Output,
    Roof,
    Simulation,
    Snowpack,
    _Section,
)
from snowslide.config.weather import Thermal, Weather, read_weather_file

SECTIONS = (
    "simulation", "roof", "snowpack", "bonds", "contact", "ground", "output",
    "weather", "thermal",
)  # fmt: skip
# not key = value sections: [materials.NAME] tables, the [[guards]] list
NAMED_TABLES = ("materials", "guards")
ISOTHERMAL_MAX_DURATION = 3600.0  # [s] without weather: an hour of real time


class Scenario(_Section):
    """A whole scenario; ``Scenario()`` is the default (paper Table II) scene."""

    simulation: Simulation = Simulation()
    roof: Roof = Roof()
    snowpack: Snowpack = Snowpack()
    bonds: Bonds = Bonds()
    contact: Contact = Contact()
    ground: Ground = Ground()
    output: Output = Output()
    weather: Weather = Weather()
    thermal: Thermal = Thermal()
    # [materials.NAME]: values of a mesh surface's material (config.materials)
    materials: dict[str, dict[str, Any]] = {}
    guards: tuple[Guard, ...] = ()  # [[guards]] (config.guards); not a section

    @field_validator("guards", mode="before")
    @classmethod
    def _guard_list(cls, value: Any) -> Any:
        return tuple(value) if isinstance(value, list) else value  # TOML arrays

    @model_validator(mode="after")
    def _duration(self) -> Scenario:
        dur = self.simulation.duration
        if not self.weather.on and dur > ISOTHERMAL_MAX_DURATION:
            raise ValueError(
                f"simulation.duration = {dur!r}: allowed 0 < duration <= 3600 s "
                "with weather.model = 'off'; longer runs need the weather on"
            )
        return self

    # -- construction -------------------------------------------------------
    @classmethod
    def default(cls) -> Scenario:
        """The default scene (``snowslide run`` with no scenario): the thaw on
        a house in snowslide/scenarios/default.toml (docs/default-scene.md).
        ``Scenario()``, an empty file, is the paper's Table II scene."""
        from importlib.resources import files

        text = files("snowslide").joinpath("scenarios/default.toml").read_text("utf-8")
        return cls.from_dict(tomllib.loads(text))

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scenario:
        """Validate a nested mapping; raise :class:`ScenarioError` on bad input."""
        if not isinstance(data, dict):
            raise ScenarioError("scenario must be a table of sections")
        check_known_keys(data, _section_models(), lists=NAMED_TABLES)
        if "guards" in data:
            check_guard_tables(data["guards"])
        try:
            return cls.model_validate(data)
        except ValidationError as exc:
            raise ScenarioError(format_validation_error(exc)) from None

    @classmethod
    def from_toml(cls, path: str | Path) -> Scenario:
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ScenarioError(f"scenario file not found: {path}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(f"cannot read scenario file {path}: {exc}") from None
        try:
            data = tomllib.loads(text)
        except (ValueError, RecursionError) as exc:  # ValueError: >4300-digit ints
            what = "nested too deeply" if isinstance(exc, RecursionError) else exc
            raise ScenarioError(f"malformed TOML in {path}: {what}") from None
        for section, key in (("weather", "file"), ("roof", "mesh")):
            table = data.get(section)  # files are relative to the scenario file
            if isinstance(table, dict) and isinstance(table.get(key), str):
                file = Path(table[key])
                if table[key] and not file.is_absolute():
                    table[key] = str((path.parent / file).resolve())
        return cls.from_dict(data)

    def with_overrides(self, overrides: dict[str, Any]) -> Scenario:
        """Return a copy with dotted keys replaced: ``{"roof.pitch_deg": 30}``."""
        data = self.model_dump()
        for dotted, value in overrides.items():
            parts = dotted.split(".")
            if len(parts) == 3 and parts[0] == "materials" and all(parts):
                data["materials"].setdefault(parts[1], {})[parts[2]] = value
                continue
            if len(parts) != 2 or not all(parts):
                raise ScenarioError(
                    f"override key {dotted!r}: expected section.key, "
                    "e.g. roof.pitch_deg"
                )
            section, key = parts
            if section not in SECTIONS:
                raise ScenarioError(unknown("section", section, SECTIONS))
            if dotted in ("roof.mesh", "weather.file") and isinstance(value, str):
                if value and not Path(value).is_absolute():  # from the shell:
                    value = str(Path(value).resolve())  # relative to the cwd
            data[section][key] = value
        return Scenario.from_dict(data)

    def to_toml(self) -> str:
        return tomli_w.dumps(self.model_dump())

    # -- derived values -----------------------------------------------------
    def resolved(self) -> Scenario:
        """Fill every ``"auto"`` that depends on other keys (roof size, friction)."""
        roof = self.roof
        mesh = roof.shape == "mesh"  # its size is the mesh's (scene.mesh)
        if self.materials and not mesh:
            raise ScenarioError(
                f"[materials.{next(iter(self.materials))}]: materials name the "
                f"surfaces of a mesh roof; roof.shape = {roof.shape!r} takes "
                "roof.material and the roof.* friction keys"
            )
        updates: dict[str, Any] = {}
        pack = self.snowpack
        along, across = pack_extent(
            pack.lattice, pack.radius, pack.nx, pack.ny, pack.nz
        )
        if roof.length == "auto" and not mesh:
            # a house-sized roof with room above the pack (it fits the pack)
            updates["length"] = round(max(2.5, self.snowpack.eave_gap + along + 0.3), 6)
        if roof.width == "auto" and not mesh:
            updates["width"] = round(max(3.0, across + 0.3), 6)
        ground = {
            k: GROUND_DEFAULTS[self.ground.kind][k]
            for k in ("stiffness", "restitution", "yield_stress", "compaction_depth")
            if getattr(self.ground, k) == "auto" and self.ground.kind == "snow"
        }
        if self.ground.kind == "rigid":  # rigid ground never yields: inf is not TOML
            ground = {
                k: GROUND_DEFAULTS["rigid"][k]
                for k in ("stiffness", "restitution")
                if getattr(self.ground, k) == "auto"
            }
        mu_s = roof.mu_static
        if mu_s == "auto":
            mu_s = round(math.tan(math.radians(ROOF_MATERIALS[roof.material])), 6)
            updates["mu_static"] = mu_s
        if roof.mu_kinetic == "auto":
            updates["mu_kinetic"] = round(KINETIC_OVER_STATIC * mu_s, 6)
        mu_k = updates.get("mu_kinetic", roof.mu_kinetic)
        if roof.mu_wet == "auto":  # meltwater never makes the roof grip more
            updates["mu_wet"] = round(min(WET_FRICTION[roof.material], mu_k), 6)
        if roof.cold_eave == "overhang":  # the slope over the overhang
            pitch = math.radians(roof.pitch_deg)
            updates["cold_eave"] = round(roof.overhang / math.cos(pitch), 6)
        for key, table in (
            ("freeze_strength", FREEZE_STRENGTH),
            ("glide_viscosity", GLIDE_VISCOSITY),
            ("wet_strength", WET_STRENGTH),
        ):
            if getattr(roof, key) == "auto":
                updates[key] = table[roof.material]
        if self.weather.model == "file":  # refuse a bad series before a run
            read_weather_file(Path(self.weather.file))
        data = self.model_dump()
        data["roof"].update(updates)
        data["ground"].update(ground)
        for guard, table in zip(self.guards, data["guards"], strict=True):
            table["height"] = guard.height_m  # "auto": the kind's default
        out = Scenario.from_dict(data)
        if mesh:
            return out
        length = out.roof.length
        assert length != "auto"
        if out.roof.shape in ("shed", "gable"):
            check_on_planar_roof(out.guards, out.roof.shape, length)
        # a gable's two packs (faces "all") are cut where they meet at the ridge
        meets = out.roof.shape == "gable" and out.snowpack.faces == "all"
        if self.snowpack.eave_gap + along > length and not meets:
            raise ScenarioError(
                f"snowpack.eave_gap = {self.snowpack.eave_gap!r}: the pack "
                f"({along:.3f} m along the slope) would reach past the ridge of a "
                f"roof.length = {length!r} m roof"
            )
        return out


def parse_override(text: str) -> tuple[str, Any]:
    """Parse one ``--set section.key=value``; the value is TOML, else plain text."""
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected section.key=value")
    key, raw = text.split("=", 1)
    key = key.strip()
    raw = raw.strip()
    try:
        doc = tomllib.loads(f"v = {raw}")
        value = doc["v"] if len(doc) == 1 else raw  # "1\nx = 2" is not one value
    except (ValueError, RecursionError):  # not TOML, a >4300-digit int, [[[[...
        value = raw
    return key, value


def _section_models() -> dict[str, type[BaseModel]]:
    return {
        name: field.annotation  # type: ignore[misc]
        for name, field in Scenario.model_fields.items()
        if name in SECTIONS
    }
