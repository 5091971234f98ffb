"""snowslide: roof snow that splits into blocks and slides off (Mukai et al. 2017)."""

from snowslide.config import Scenario, ScenarioError
from snowslide.simulate import RunError, run

__all__ = ["RunError", "Scenario", "ScenarioError", "run"]
__version__ = "0.1.0"
