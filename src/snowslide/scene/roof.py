"""The roof of a scenario (DESIGN §1, §4): ``[roof]`` -> :class:`RoofGeometry`."""

from __future__ import annotations

from snowslide.config import Roof
from snowslide.errors import ScenarioError
from snowslide.roof.faces import RoofGeometry, planar_roof


def build_roof(roof: Roof) -> RoofGeometry:
    """Faces of a resolved ``[roof]`` section (``length``/``width`` not ``"auto"``)."""
    assert roof.length != "auto" and roof.width != "auto", "resolve the scenario first"
    try:
        return planar_roof(
            roof.shape, roof.pitch_deg, roof.length, roof.width, roof.eave_height,
            overhang=roof.overhang if roof.walls else None, material=roof.material,
        )  # fmt: skip
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
