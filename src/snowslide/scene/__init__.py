"""Scene construction (S1): roof faces and the initial snowpack."""

from snowslide.scene.roof import RoofGeometry, build_roof
from snowslide.scene.snowpack import Scene, build_scene, pack_extent

__all__ = ["RoofGeometry", "Scene", "build_roof", "build_scene", "pack_extent"]
