"""The figures of a report, as ``Fig`` records that the templates print.

A :class:`Fig` is one number of the page with its unit and its source: the
file and key it was read from (``hazard.json`` / ``summary.json``, a dotted
path such as ``releases.0.mass``), or the formula it was computed by. The
template writes each as ``<span class="fig" data-source=... data-key=...
data-value=...>``, so a test in a browser can read every figure of the page
and check it against the file (``tests/e2e/test_report_browser.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

FILE_SOURCES = ("hazard.json", "summary.json")


@dataclass(frozen=True)
class Fig:
    """One figure of the page.

    value  : the number as read or computed, in the unit of its source (None:
             not in this run)
    unit   : the unit shown after it ("m", "kN/m²", ...); "" for a count
    source : "hazard.json" / "summary.json" (then ``key`` is its dotted path
             there), or the formula or code clause it comes from
    key    : dotted path in the source file, or a name for a computed figure
    digits : decimals shown
    scale  : shown value = value * scale (N shown as kN: 1e-3)
    """

    value: float | int | None
    unit: str
    source: str
    key: str
    digits: int = 2
    scale: float = 1.0

    @property
    def present(self) -> bool:
        return self.value is not None and not (
            isinstance(self.value, float) and math.isnan(self.value)
        )

    @property
    def text(self) -> str:
        """The number as the page shows it (thousands separated)."""
        if not self.present:
            return "not in this run"
        shown = float(self.value) * self.scale
        if isinstance(self.value, int) and self.scale == 1.0:
            return f"{self.value:,d}"
        return f"{shown:,.{self.digits}f}"

    @property
    def from_file(self) -> bool:
        return self.source in FILE_SOURCES


def lookup(data: Any, key: str) -> Any:
    """``data`` at a dotted path (``"releases.0.mass"``); None where absent."""
    for part in key.split("."):
        if isinstance(data, list):
            try:
                data = data[int(part)]
            except (ValueError, IndexError):
                return None
        elif isinstance(data, dict):
            if part not in data:
                return None
            data = data[part]
        else:
            return None
    return data


class Figures:
    """Makes the page's figures from its two files: ``f.hazard("throw_p95_m",
    "m")``; computed ones with ``f.computed(value, unit, source, key)``."""

    def __init__(self, hazard: dict[str, Any], summary: dict[str, Any]) -> None:
        self.files = {"hazard.json": hazard, "summary.json": summary}

    def read(
        self, source: str, key: str, unit: str, digits: int = 2, scale: float = 1.0
    ) -> Fig:
        value = lookup(self.files[source], key)
        if isinstance(value, bool) or not isinstance(value, int | float | None):
            raise TypeError(f"{source} {key}: {value!r} is not a number")
        return Fig(value, unit, source, key, digits, scale)

    def hazard(self, key: str, unit: str, digits: int = 2, scale: float = 1.0) -> Fig:
        return self.read("hazard.json", key, unit, digits, scale)

    def summary(self, key: str, unit: str, digits: int = 2, scale: float = 1.0) -> Fig:
        return self.read("summary.json", key, unit, digits, scale)

    @staticmethod
    def computed(
        value: float | None, unit: str, source: str, key: str, digits: int = 2
    ) -> Fig:
        if value is not None and not math.isfinite(float(value)):
            value = None  # a formula without its input here: "not in this run"
        return Fig(None if value is None else float(value), unit, source, key, digits)


def conservative(code: Fig, simulated: Fig, what: str) -> str:
    """One sentence: which of the code value and the simulated value is the
    conservative one (the larger load, force or distance)."""
    if not (code.present and simulated.present):
        return "no comparison: one of the two is not in this run"
    a, b = float(code.value) * code.scale, float(simulated.value) * simulated.scale
    if b == 0.0 and a == 0.0:
        return "both are zero"
    if b < 0.0 <= a:  # e.g. a lower roof that lost more of its own snow than it caught
        return (
            f"the code value is conservative: the simulated {what} is negative "
            "(less at the end than at the start)"
        )
    ratio = a / b if b else math.inf
    if a >= b:
        return (
            f"the code value is conservative: {ratio:.2f}x the simulated {what}"
            if math.isfinite(ratio)
            else f"the code value is conservative (the simulated {what} is zero)"
        )
    return (
        f"the simulation is the conservative one: the code value is "
        f"{ratio:.2f}x the simulated {what}, below it"
    )
