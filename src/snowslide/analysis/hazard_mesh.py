"""Hazard figures of a mesh roof: distances from its eave segments (DESIGN §12).

A mesh roof's eaves are segments at any bearing and height
(:mod:`snowslide.roof.eaves`), not lines ``y = const``. So here:

- throw distance is measured in plan from the nearest eave segment, along its
  outward normal (away from the face that owns it); the built-in roofs' ``y``
  beyond ``y = 0`` is the same measure for their one eave;
- the deposit's length is its extent along the eaves (mass quantiles along
  each eave of the snow that lies nearest it, summed over the eaves);
- per metre of eave means per metre of the eaves that shed snow: for each
  eave, the extent along it of where the snow that landed beyond it lay at
  the start (+ one particle diameter), at most that eave's length;
- the point-mass reach starts from the highest snow on the face of the main
  eave (:meth:`snowslide.roof.eaves.Eaves.main`, the longest), at that face's
  pitch, and falls that eave's height.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from snowslide.roof.eaves import Eaves, eaves, pitch_deg, wall_setbacks
from snowslide.roof.faces import RoofGeometry


def mesh_friction(run_dir: str | Path, roof: RoofGeometry, face: int) -> float:
    """Kinetic friction of ``face``'s surface: its material as the run
    resolved it (the table's values, overridden by the resolved scenario's
    ``[materials.NAME]``), else ``roof.mu_kinetic``."""
    from snowslide.config.materials import resolve_material
    from snowslide.errors import ScenarioError

    with open(Path(run_dir) / "scenario.toml", "rb") as fh:
        scenario = tomllib.load(fh)
    material = str(roof.group_material[roof.face_group[face]])
    try:
        table = scenario.get("materials", {}).get(material)
        return float(resolve_material(material, table).mu_kinetic)
    except ScenarioError:  # a hand-made run folder's unknown material
        return float(scenario["roof"]["mu_kinetic"])


def mesh_roof_fields(run_dir: str | Path, roof: RoofGeometry) -> dict:
    """The :class:`~snowslide.analysis.hazard.RoofInfo` fields of a mesh roof;
    RunFolderError (one line) if it has no eave to measure from."""
    from snowslide.io.runfolder import RunFolderError

    try:
        lines = eaves(roof)
    except ValueError as exc:
        raise RunFolderError(
            f"{run_dir}: {exc}: no throw distance to measure"
        ) from None
    k = lines.main()
    face = int(lines.face[k])
    return {
        "eaves": (),
        "ridge_y": float("nan"),
        "width": roof.eave_length,
        "eave_height": float(lines.height[k]),
        "pitch_deg": pitch_deg(roof, face),
        "mu_kinetic": mesh_friction(run_dir, roof, face),
        "outlines": tuple(roof.outlines()),
        "geometry": roof,
        "eave_lines": lines,
        "setbacks": tuple(wall_setbacks(roof, lines).tolist()),
        "walls": roof.wall_lines(),
    }


def along_extent(lines: Eaves, xy: NDArray, k: NDArray, mass: NDArray, lo: float,
                 hi: float) -> float:  # fmt: skip
    """Sum over the eaves of the mass-quantile extent (``lo`` .. ``hi``) along
    each eave of the plan points ``xy`` (M, 2) assigned to it (``k``) [m]."""
    from snowslide.analysis.impacts import weighted_quantile

    along = lines.along_eave(xy, k)
    total = 0.0
    for e in np.unique(k):
        mine = k == e
        total += weighted_quantile(along[mine], mass[mine], hi) - weighted_quantile(
            along[mine], mass[mine], lo
        )
    return float(total)


def loaded_eave(lines: Eaves, start_xy: NDArray, k: NDArray, diameter: float):
    """Length of eave that shed snow [m]: per eave, the extent along it of the
    start positions ``start_xy`` (M, 2) of the snow that landed beyond it
    (``k``), plus ``diameter``, at most the eave's length; summed."""
    along = lines.along_eave(start_xy, k)
    length = lines.length
    return float(
        sum(
            min(float(np.ptp(along[k == e])) + diameter, float(length[e]))
            for e in np.unique(k)
        )
    )


def top_of_snow(roof: RoofGeometry, lines: Eaves, x: NDArray) -> float | None:
    """Slope distance [m] from the main eave up to the highest centre of
    ``x`` (M, 3) that lies over that eave's face, or None if none does."""
    k = lines.main()
    f = int(lines.face[k])
    over = on_face(roof, f, x)
    if not over.any():
        return None
    a = np.array([*lines.a[k], lines.height[k]])
    return float(((x[over] - a) @ roof.up[f]).max())


def on_face(roof: RoofGeometry, face: int, x: NDArray) -> NDArray[np.bool_]:
    """(M,) centres inside a triangle of ``face`` seen along its normal and
    above its plane."""
    return roof.over_triangles(x, roof.tri_face == face)
