"""``[[guards]]``: snow guards fixed to the roof (DESIGN §8, §11).

Each table is one guard line: a ``rail`` (pipe or bar snow rail), ``pad``
(small plates spaced along the eave) or ``fence`` (a tall snow fence or
barrier), standing on the roof at ``slope_distance`` up the slope from the
eave. One entry becomes one guard on every roof face of its ``surface``
(``"all"``: every roof face; else the name of a surface group of the roof,
``face0``/``face1`` on the built-in roofs), each reported on its own.
``capacity_n`` is the total force one such guard holds before it fails
(``"none"``: it never fails).

Default heights are typical catalogue sizes, estimates: pipe and bar snow
rails stand about 15 cm above the roof, pad guards 5-10 cm (8 cm), snow
fences and barriers 20-50 cm (40 cm). Pads default to 15 cm wide plates
every 50 cm along the eave, the middle of the usual 12-20 cm pads set
30-60 cm apart in manufacturers' layouts (estimates as well).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, model_validator

GUARD_KINDS = ("rail", "pad", "fence")
DEFAULT_HEIGHT = {"rail": 0.15, "pad": 0.08, "fence": 0.4}  # [m] (module doc)
PAD_WIDTH = 0.15  # [m] along the eave
PAD_SPACING = 0.5  # [m] centre to centre along the eave
MAX_SIZE = 1000.0  # [m] no roof is larger (as roof.length, roof.width)


class Guard(BaseModel):
    """One ``[[guards]]`` table (module docstring)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    kind: Literal["rail", "pad", "fence"] = "rail"
    slope_distance: float = 0.5  # [m] up the slope from the eave
    height: float | Literal["auto"] = "auto"  # [m] above the roof; auto: by kind
    capacity_n: float | Literal["none"] = "none"  # [N] total; none: never fails
    surface: str = "all"  # a surface group of the roof, or every roof face
    pad_width: float = PAD_WIDTH  # [m] pads only
    pad_spacing: float = PAD_SPACING  # [m] pads only

    @model_validator(mode="after")
    def _check(self) -> Guard:
        if not (0.0 < self.slope_distance < MAX_SIZE):
            raise ValueError(
                f"slope_distance = {self.slope_distance!r}: allowed 0 < distance "
                f"< {MAX_SIZE:g} m up the slope from the eave"
            )
        if self.height != "auto" and not (0.0 < self.height <= 10.0):
            raise ValueError(
                f"height = {self.height!r}: allowed 'auto' or 0 < height <= 10 m"
            )
        cap = self.capacity_n
        if cap != "none" and not (0.0 < cap and math.isfinite(cap)):
            raise ValueError(
                f"capacity_n = {cap!r}: allowed 'none' (never fails) or a finite "
                "force > 0 N"
            )
        if not self.surface:
            raise ValueError(
                "surface = '': allowed 'all' or the name of a roof surface group"
            )
        if not (0.0 < self.pad_width <= 10.0):
            raise ValueError(
                f"pad_width = {self.pad_width!r}: allowed 0 < width <= 10 m"
            )
        if not (self.pad_width <= self.pad_spacing <= MAX_SIZE):
            raise ValueError(
                f"pad_spacing = {self.pad_spacing!r}: allowed pad_width "
                f"({self.pad_width:g}) <= spacing <= {MAX_SIZE:g} m"
            )
        return self

    @property
    def height_m(self) -> float:
        """The height [m]: the configured one, or the kind's default."""
        return DEFAULT_HEIGHT[self.kind] if self.height == "auto" else self.height

    @property
    def capacity(self) -> float:
        """The capacity [N]; inf when it never fails."""
        return math.inf if self.capacity_n == "none" else float(self.capacity_n)


def check_guard_tables(body) -> None:
    """Raise ScenarioError unless ``body`` is a list of tables of known keys."""
    from snowslide.config.errors import check_table_keys
    from snowslide.errors import ScenarioError

    if not isinstance(body, (list, tuple)) or not all(
        isinstance(g, dict) for g in body
    ):
        raise ScenarioError(
            f"guards = {body!r}: must be a list of tables ([[guards]] in TOML)"
        )
    allowed = list(Guard.model_fields)
    for n, table in enumerate(body):
        check_table_keys(table, allowed, f"guards[{n}]", "[[guards]]")


def check_on_planar_roof(guards, shape: str, length: float) -> None:
    """Raise ScenarioError for a guard off a built-in roof of ``shape`` whose
    faces (``face0``, a gable's ``face1``) are ``length`` [m] eave to ridge
    (scene.guards checks any roof once it is built)."""
    from snowslide.errors import ScenarioError

    names = ("face0", "face1") if shape == "gable" else ("face0",)
    for n, g in enumerate(guards):
        if g.surface != "all" and g.surface not in names:
            raise ScenarioError(
                f"guards[{n}].surface = {g.surface!r}: allowed 'all' or a roof "
                f"surface ({', '.join(names)})"
            )
        if g.slope_distance >= length:
            raise ScenarioError(
                f"guards[{n}].slope_distance = {g.slope_distance!r}: allowed 0 < "
                f"distance < {length:g} m (roof.length, eave to ridge)"
            )
