"""Per-frame, per-fragment tables (CSV, Parquet) for pandas.

One row per fragment per exported frame:

=========  ========  =====================================================
column     unit      meaning
=========  ========  =====================================================
frame      -         run frame number (``frames/frame_NNNNN.npz``)
t          s         simulated time of the frame
fragment   -         the frame's bond-graph component label (DESIGN §8);
                     labels are per frame: a fragment that splits keeps the
                     label of its lowest-index particle, the rest get new ones
particles  -         particle count
mass       kg        total mass
x, y, z    m         centre of mass
vx, vy, vz m/s       centre-of-mass velocity (momentum / mass)
speed      m/s       ``|(vx, vy, vz)|``
z_min      m         lowest particle centre
state      -         ``on_roof``: some particle is on the roof (``on_roof``
                     flag of the frame); else ``landed``: some particle
                     touches the ground (centre below 1.5 r, as the landing
                     map counts a first contact); else ``falling``
=========  ========  =====================================================

``pandas.read_csv(DIR/"fragments.csv")`` or ``pandas.read_parquet(DIR/
"fragments.parquet")``; the Parquet schema carries the units as metadata.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.io.frames import write_atomic

GROUND_CONTACT = 1.5  # a particle touches the ground when z < 1.5 r
STATES = ("on_roof", "falling", "landed")
COLUMNS = ("frame t fragment particles mass x y z vx vy vz speed z_min state").split()
UNITS = {
    "t": "s",
    "mass": "kg",
    **{c: "m" for c in ("x", "y", "z", "z_min")},
    **{c: "m/s" for c in ("vx", "vy", "vz", "speed")},
}
FORMATS = ("csv", "parquet")


def fragment_rows(frame: dict[str, np.ndarray], index: int) -> dict[str, np.ndarray]:
    """The table rows of one frame, as columns (fragments in label order)."""
    labels = np.asarray(frame["fragment"], dtype=np.int64)
    m = np.asarray(frame["mass"], dtype=np.float64)
    x = np.asarray(frame["x"], dtype=np.float64)
    v = np.asarray(frame["v"], dtype=np.float64)
    n_frag = int(labels.max()) + 1 if len(labels) else 0
    count = np.bincount(labels, minlength=n_frag)
    present = np.flatnonzero(count)
    mass = np.bincount(labels, weights=m, minlength=n_frag)[present]
    centre = (
        np.stack(
            [np.bincount(labels, m * x[:, a], n_frag)[present] for a in range(3)],
            axis=1,
        )
        / mass[:, None]
    )
    vel = (
        np.stack(
            [np.bincount(labels, m * v[:, a], n_frag)[present] for a in range(3)],
            axis=1,
        )
        / mass[:, None]
    )
    z_min = np.full(n_frag, np.inf)
    np.minimum.at(z_min, labels, x[:, 2])
    roof = np.bincount(labels, np.asarray(frame["on_roof"], float), n_frag)[present]
    ground = x[:, 2] < GROUND_CONTACT * np.asarray(frame["radius"])
    touch = np.bincount(labels, ground.astype(float), n_frag)[present]
    state = np.where(roof > 0, 0, np.where(touch > 0, 2, 1))
    k = len(present)
    return {
        "frame": np.full(k, index, dtype=np.int64),
        "t": np.full(k, float(frame["t"])),
        "fragment": present.astype(np.int64),
        "particles": count[present].astype(np.int64),
        "mass": mass,
        "x": centre[:, 0],
        "y": centre[:, 1],
        "z": centre[:, 2],
        "vx": vel[:, 0],
        "vy": vel[:, 1],
        "vz": vel[:, 2],
        "speed": np.linalg.norm(vel, axis=1),
        "z_min": z_min[present],
        "state": np.array(STATES, dtype=object)[state],
    }


def csv_text(columns: dict[str, np.ndarray]) -> str:
    """CSV with a header row; floats to 12 significant digits."""
    kinds = {"f": "%.12g", "i": "%d", "O": "%s"}
    row = ",".join(kinds[columns[c].dtype.kind] for c in COLUMNS) + "\n"
    cells = zip(*(columns[c].tolist() for c in COLUMNS), strict=True)
    n = len(columns[COLUMNS[0]])
    body = (row * n) % tuple(itertools.chain.from_iterable(cells))
    return ",".join(COLUMNS) + "\n" + body


def parquet_bytes(columns: dict[str, np.ndarray]) -> bytes:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ImportError(
            "Parquet export needs the pyarrow module: pip install pyarrow"
        ) from None
    table = pa.table(
        {
            name: (
                pa.array(columns[name].tolist(), pa.string()).dictionary_encode()
                if name == "state"
                else pa.array(columns[name])
            )
            for name in COLUMNS
        }
    )
    table = table.replace_schema_metadata(
        {"snowslide.units": json.dumps(UNITS), "snowslide.columns": "fragments"}
    )
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return sink.getvalue().to_pybytes()


class FragmentTableWriter:
    """Collects rows frame by frame; writes ``DIR/fragments.{csv,parquet}``."""

    needs_mesh = False

    def __init__(self, run_dir: str | Path, formats: tuple[str, ...]) -> None:
        self.run_dir = Path(run_dir)
        self.formats = formats
        if "parquet" in formats:
            parquet_bytes(fragment_rows(_EMPTY, 0))  # fail early without pyarrow
        self.parts: list[dict[str, np.ndarray]] = []

    def add(self, index: int, frame: dict[str, np.ndarray], mesh: Any = None) -> None:
        self.parts.append(fragment_rows(frame, index))

    def columns(self) -> dict[str, np.ndarray]:
        parts = self.parts or [fragment_rows(_EMPTY, 0)]
        return {c: np.concatenate([p[c] for p in parts]) for c in COLUMNS}

    def close(self) -> list[Path]:
        cols, paths = self.columns(), []
        if "csv" in self.formats:
            path = self.run_dir / "fragments.csv"
            text = csv_text(cols)
            write_atomic(path, lambda fh: fh.write(text), binary=False)
            paths.append(path)
        if "parquet" in self.formats:
            path = self.run_dir / "fragments.parquet"
            data = parquet_bytes(cols)
            write_atomic(path, lambda fh: fh.write(data))
            paths.append(path)
        return paths


_EMPTY: dict[str, Any] = {
    "t": np.float64(0.0),
    "x": np.zeros((0, 3)),
    "v": np.zeros((0, 3)),
    "mass": np.zeros(0),
    "radius": np.zeros(0),
    "fragment": np.zeros(0, dtype=np.int32),
    "on_roof": np.zeros(0, dtype=bool),
}
