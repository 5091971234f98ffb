"""The run's resolved geometry, written once into its folder (``geometry.npz``).

Render, landing maps, analysis and exports read the roof from here, so nothing
downstream of a run rebuilds it from the scenario. A run folder written before
geometry files existed is read from the ``[roof]`` table of its resolved
``scenario.toml`` (plain TOML, no schema), which holds every number needed.
"""

from __future__ import annotations

import io
import tomllib
from pathlib import Path

import numpy as np

from snowslide.constants import GEOMETRY_FILE, SCENARIO_FILE
from snowslide.io.frames import write_bytes
from snowslide.io.runfolder import RunFolderError
from snowslide.roof.faces import RoofGeometry, planar_roof

GROUND_KINDS = ("snow", "rigid")


def write_geometry(
    run_dir: str | Path, roof: RoofGeometry, ground: str = "snow"
) -> Path:
    """``DIR/geometry.npz``: the roof faces' arrays (RoofGeometry field names)
    and the ground's kind (``ground``: "snow" or "rigid")."""
    if ground not in GROUND_KINDS:
        raise ValueError(f"ground {ground!r}: one of {GROUND_KINDS}")
    buf = io.BytesIO()
    np.savez(
        buf,
        kind=np.array("mesh" if roof.is_mesh else "faces"),
        ground=np.array(ground),
        **roof.arrays(),
    )
    path = Path(run_dir) / GEOMETRY_FILE
    write_bytes(path, buf.getvalue())
    return path


def load_geometry(run_dir: str | Path) -> RoofGeometry:
    """The roof of a run folder (see the module docstring)."""
    run_dir = Path(run_dir)
    path = run_dir / GEOMETRY_FILE
    if path.exists():
        try:
            with np.load(path, allow_pickle=False) as data:
                return RoofGeometry.from_arrays(
                    {k: data[k] for k in data.files if k not in ("ground", "kind")}
                )
        except (OSError, ValueError, KeyError) as exc:
            raise RunFolderError(f"{path}: unreadable ({exc})") from None
    return _from_scenario(run_dir / SCENARIO_FILE)


def load_ground_kind(run_dir: str | Path) -> str:
    """The ground's kind of a run folder: from ``geometry.npz``, else from the
    ``[ground]`` table of ``scenario.toml``; runs from before ground kinds had
    a soft snow-like ground: "snow"."""
    run_dir = Path(run_dir)
    try:
        with np.load(run_dir / GEOMETRY_FILE, allow_pickle=False) as data:
            if "ground" in data.files:
                return str(data["ground"])
    except (OSError, ValueError):
        pass
    try:
        text = (run_dir / SCENARIO_FILE).read_text(encoding="utf-8")
        kind = tomllib.loads(text).get("ground", {}).get("kind", "snow")
    except (OSError, tomllib.TOMLDecodeError):
        return "snow"
    return kind if kind in GROUND_KINDS else "snow"


def _from_scenario(toml: Path) -> RoofGeometry:
    try:
        roof = tomllib.loads(toml.read_text(encoding="utf-8"))["roof"]
        return planar_roof(
            roof.get("shape", "shed"),
            float(roof["pitch_deg"]),
            float(roof["length"]),
            float(roof["width"]),
            float(roof["eave_height"]),
            overhang=float(roof["overhang"]) if roof.get("walls", False) else None,
            material=str(roof.get("material", "roof")),
        )
    except FileNotFoundError:
        raise RunFolderError(
            f"{toml.parent}: no {GEOMETRY_FILE} or {SCENARIO_FILE} (not a run folder?)"
        ) from None
    except (OSError, tomllib.TOMLDecodeError, KeyError, TypeError, ValueError) as exc:
        raise RunFolderError(
            f"{toml}: no resolved [roof] to read the geometry from ({exc!r})"
        ) from None
