"""snowslide: roof snow that splits into blocks and slides off (Mukai et al. 2017).

``Scenario``, ``run`` and ``resume`` are the Python API (DESIGN §8); the
simulation module (and numba) loads on first use, so importing is quick.
"""

from __future__ import annotations

from typing import Any

from snowslide.config import Scenario, ScenarioError

__all__ = ["RunError", "Scenario", "ScenarioError", "resume", "run"]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    if name in ("run", "resume", "RunError"):
        from snowslide import simulate

        return getattr(simulate, name)
    raise AttributeError(f"module 'snowslide' has no attribute {name!r}")
