"""Constants shared across the package: physics, run-folder names, frame keys."""

from __future__ import annotations

from snowslide.state import FRAMED

GRAVITY = 9.81  # [m/s^2] magnitude of gravity, along -z (DESIGN §1)

# the files of a run folder (DESIGN §8)
SCENARIO_FILE = "scenario.toml"
SUMMARY_FILE = "summary.json"
GEOMETRY_FILE = "geometry.npz"
BONDS_FILE = "bonds.npz"
CHECKPOINT_FILE = "checkpoint.npz"
RUN_LOG = "run.log"
FRAME_DIR = "frames"

# arrays of every frame at the default output.fields (DESIGN §8); frames also
# hold omega, temperature and intact (io.frames reads both frame formats)
FRAME_KEYS = (
    "t",
    "x",
    "v",
    "radius",
    "mass",
    "density",
    "moisture",
    "fragment",
    "on_roof",
)

# what ``output.fields`` may name (DESIGN §8; "guards": the guard_* arrays), in
# the order of a frame's arrays: the format's first arrays, then every other
# State field declared framed (snowslide.state, Spec.frame), then the guards'
_FIRST_FRAME_FIELDS = ("x", "v", "omega", "radius", "mass", "density", "moisture",
                       "temperature", "fragment", "on_roof", "intact")  # fmt: skip
FRAME_FIELDS = (
    *_FIRST_FRAME_FIELDS,
    *(name for name in FRAMED if name not in _FIRST_FRAME_FIELDS),
    "guards",
)

MIN_BLOCK = 10  # particles: a fragment at least this big is a block (DESIGN §8)

# what ``snowslide export`` writes; the mesh sequences need a surface mesh
EXPORT_FORMATS = ("vtk", "ply", "obj", "usd", "csv", "parquet")
MESH_FORMATS = ("ply", "obj")
