"""Mesh roofs (DESIGN §11): read OBJ/STL/PLY, find flat facets and eaves, lay snow.

Pure numpy/scipy/trimesh; the scalar contact law lives in
:mod:`snowslide.physics.triangle`.
"""

from snowslide.scene.mesh.grid import TriangleGrid, triangle_grid
from snowslide.scene.mesh.io import MeshError
from snowslide.scene.mesh.laying import LaidSnow, lay_snow
from snowslide.scene.mesh.roof import (
    TriangleRoof,
    load_roof_mesh,
    roof_from_arrays,
    roof_from_geometry,
)

__all__ = [
    "LaidSnow",
    "MeshError",
    "TriangleGrid",
    "TriangleRoof",
    "lay_snow",
    "load_roof_mesh",
    "roof_from_arrays",
    "roof_from_geometry",
    "triangle_grid",
]
