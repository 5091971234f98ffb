"""Frames, summary and atomic writes of a run folder (DESIGN §8).

Every file is written to a temporary name in the same folder, flushed to disk
and renamed over its final name, so a killed process never leaves a truncated
file under a name that later tools read as valid.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.constants import FRAME_DIR, FRAME_KEYS, SUMMARY_FILE  # noqa: F401
from snowslide.errors import RunError
from snowslide.state import FRAMED, SPECS

_UMASK = os.umask(0)
os.umask(_UMASK)


def write_atomic(
    path: str | Path, write: Callable[[Any], None], binary: bool = True
) -> None:
    """Write a file through ``write(fileobj)`` to a temporary name, then rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(
            fd, "wb" if binary else "w", encoding=None if binary else "utf-8"
        ) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_bytes(path: str | Path, data: bytes) -> None:
    write_atomic(path, lambda fh: fh.write(data))


def write_json(path: str | Path, obj: Any) -> None:
    write_atomic(
        path, lambda fh: fh.write(json.dumps(obj, indent=2) + "\n"), binary=False
    )


# The frame format (docs/run-folder.md). Format 1 (no "format" key; every
# frame before output.fields/precision): the engine's arrays as they are,
# float64, ``intact`` and ``on_roof`` one byte a flag, radius and mass in
# every frame. Format 2: ``format``, ``fields`` (the keys load_frame returns)
# and the arrays of output.fields, the floats in output.precision, the flags
# as bits (``NAME_bits``, ``NAME_n``), radius and mass once in the run's
# particles.npz. Format 3: format 2, and a frame may hold of each
# per-particle float array only the rows that differ from its key frame
# (``key``: that frame's index, a frame that holds every row): ``NAME_rows_bits``
# says which rows it holds (snow at rest, asleep, keeps its rows). load_frame
# reads every format into the same arrays: float64, bool, int32 fragment
# labels, radius and mass supplied from particles.npz.
FORMAT = 3
# frames from one key frame to the next, at most; a frame with more than
# KEY_SHARE of its floats' rows changed becomes a key itself (it would be
# nearly as big)
KEY_EVERY = 20
KEY_SHARE = 0.5
PARTICLES_FILE = "particles.npz"
CONSTANT = ("radius", "mass")  # fixed for a run (Model): in particles.npz
# the State's framed fields (snowslide.state) by their dtype: floats in
# output.precision, flags as bits; on_roof is a flag the engine makes
FLOATS = tuple(n for n in FRAMED if np.dtype(SPECS[n].dtype).kind == "f")
FLAGS = ("on_roof", *(n for n in FRAMED if np.dtype(SPECS[n].dtype).kind == "b"))


class MissingArray(RunError, KeyError):
    """A frame read for an array its run did not write (output.fields): a
    KeyError to code that asks, a one-line RunError to the CLI."""

    def __str__(self) -> str:
        return str(self.args[0])


class Frame(dict):
    """A frame's arrays by name; a missing one raises :class:`MissingArray`
    naming the frame and what it holds (one line for the user)."""

    def __init__(self, arrays, path: str | Path = "frame") -> None:
        super().__init__(arrays)
        self.path = str(path)

    def __missing__(self, key: str):
        raise MissingArray(
            f"{self.path}: the frame has no {key!r} (it holds "
            f"{', '.join(self)}; the run's output.fields chose them)"
        )


def frame_path(run_dir: str | Path, index: int) -> Path:
    return Path(run_dir) / FRAME_DIR / f"frame_{index:05d}.npz"


def write_particles(
    run_dir: str | Path,
    radius: np.ndarray,
    mass: np.ndarray,
    fields: tuple[str, ...] | list[str],
    precision: str,
) -> None:
    """``DIR/particles.npz``: the run's constant per-particle arrays (radius
    [m], mass [kg], float64) and how its frames are written (``fields``,
    ``precision``: [output]). write_frame reads it; without it frames are
    written in format 1, as before output.fields existed."""
    arrays: dict[str, np.ndarray] = {
        "format": np.array(FORMAT, dtype=np.int64),
        "radius": np.asarray(radius, dtype=np.float64),
        "mass": np.asarray(mass, dtype=np.float64),
        "fields": np.array(list(fields), dtype=str),
        "precision": np.array(precision),
    }
    write_atomic(
        Path(run_dir) / PARTICLES_FILE,
        lambda fh: np.savez(fh, **arrays),  # type: ignore[arg-type]  # as below
    )
    _PARTICLES.pop(str(Path(run_dir) / PARTICLES_FILE), None)
    _KEYS.pop(str(Path(run_dir).resolve()), None)  # a new run: a new key


_PARTICLES: dict[str, tuple[tuple[int, int, int], dict[str, np.ndarray]]] = {}


def _particles(path: Path) -> dict[str, np.ndarray] | None:
    """particles.npz's arrays (none when absent), read once per file version."""
    try:
        st = path.stat()
    except FileNotFoundError:
        return None
    stamp = (st.st_ino, st.st_mtime_ns, st.st_size)
    hit = _PARTICLES.get(str(path))
    if hit is not None and hit[0] == stamp:
        return hit[1]
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    _PARTICLES[str(path)] = (stamp, arrays)
    return arrays


def encode_frame(
    arrays: dict[str, np.ndarray], fields: tuple[str, ...] | list[str], precision: str
) -> dict[str, np.ndarray]:
    """A frame's arrays in format 2 (see FORMAT), in the engine's key order."""
    dtype = np.dtype(precision)
    out = {"format": np.array(FORMAT, dtype=np.int64), "t": arrays["t"]}
    held: list[str] = []
    for name, a in arrays.items():
        wanted = "guards" if name.startswith("guard_") else name
        if name == "t" or wanted not in fields:
            continue
        held.append(name)
        if name in CONSTANT:
            continue  # in particles.npz
        if name in FLOATS:
            out[name] = np.asarray(a).astype(dtype, copy=False)
        elif name in FLAGS:
            out[f"{name}_bits"] = np.packbits(np.asarray(a, dtype=bool))
            out[f"{name}_n"] = np.array(len(a), dtype=np.int64)
        elif name == "fragment":  # labels 0 .. n-1: the smallest type holding n
            out[name] = a.astype(np.min_scalar_type(max(len(a) - 1, 0)), copy=False)
        else:
            out[name] = a
    out["fields"] = np.array(held, dtype=str)
    return out


# the writer's last key frame of each run folder: (its index, its encoded
# arrays, frames written against it)
_KEYS: dict[str, tuple[int, dict[str, np.ndarray], int]] = {}


def against_key(
    encoded: dict[str, np.ndarray], index: int, key: tuple | None
) -> tuple[dict[str, np.ndarray], tuple]:
    """Frame ``index`` (encoded, format 3) with the rows of its per-particle
    floats that equal the key frame's (bit for bit) left out, and the key to
    write the next frame against. ``key``: (index, encoded arrays, frames
    written against it) of the last key frame, or None; the frame becomes a
    key itself when there is none, after KEY_EVERY frames, when the arrays
    differ in shape, when more than KEY_SHARE of the rows changed, or when it
    is not after the key (a run writing its frames again from an earlier
    one)."""
    names = [n for n in FLOATS if n in encoded]
    if key is not None and key[0] < index and key[2] < KEY_EVERY:
        k_index, k_arrays, count = key
        if all(n in k_arrays and k_arrays[n].shape == encoded[n].shape for n in names):
            rows = {n: _changed_rows(encoded[n], k_arrays[n]) for n in names}
            total = sum(len(r) for r in rows.values())
            if total and sum(int(r.sum()) for r in rows.values()) <= KEY_SHARE * total:
                out = dict(encoded, key=np.array(k_index, dtype=np.int64))
                for n, r in rows.items():
                    out[n] = encoded[n][r]
                    out[f"{n}_rows_bits"] = np.packbits(r)
                return out, (k_index, k_arrays, count + 1)
    return encoded, (index, encoded, 1)


def _changed_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) bool: the rows of ``a`` whose bits differ from ``b``'s (NaN and
    signed zeros compared as stored)."""
    ua = a.view(np.dtype(f"u{a.dtype.itemsize}")).reshape(len(a), -1)
    ub = b.view(np.dtype(f"u{b.dtype.itemsize}")).reshape(len(b), -1)
    return np.any(ua != ub, axis=1)


def write_frame(run_dir: str | Path, index: int, arrays: dict[str, np.ndarray]) -> Path:
    """Write ``frames/frame_NNNNN.npz`` atomically (uncompressed: fast to write),
    as the run's particles.npz says (format 3: against the last key frame this
    process wrote in the folder, :func:`against_key`), else as format 1."""
    meta = _particles(Path(run_dir) / PARTICLES_FILE)
    if meta is not None:
        fields = [str(f) for f in meta["fields"]]
        arrays = encode_frame(arrays, fields, str(meta["precision"]))
        where = str(Path(run_dir).resolve())
        arrays, _KEYS[where] = against_key(arrays, index, _KEYS.get(where))
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # type: ignore[arg-type]  # numpy's stub: allow_pickle
    path = frame_path(run_dir, index)
    write_bytes(path, buf.getvalue())
    return path


def frame_paths(run_dir: str | Path) -> list[Path]:
    """The frame files of a run, in order (temporary files excluded)."""
    return sorted(
        (Path(run_dir) / FRAME_DIR).glob("frame_[0-9][0-9][0-9][0-9][0-9].npz")
    )


def decode_frame(raw: dict[str, np.ndarray], path: str | Path) -> Frame:
    """A format-2 frame's stored arrays as load_frame returns them."""
    version = int(raw["format"])
    if version > FORMAT:
        raise RunError(
            f"{path}: frame format {version}; this snowslide reads formats "
            f"1 to {FORMAT} (a newer snowslide wrote it)"
        )
    frame = Frame({"t": raw["t"]}, path)
    for name in (str(k) for k in raw["fields"]):
        frame[name] = _decoded(raw, name, path)
    return frame


def _decoded(stored, name: str, path: str | Path) -> np.ndarray:
    """The array ``name`` of a format-2 or 3 frame as load_frame returns it,
    from ``stored`` (its arrays by name: a dict or the open npz)."""
    if name in CONSTANT:
        return _constant(path, name)
    if name in FLAGS:
        bits, n = stored[f"{name}_bits"], int(stored[f"{name}_n"])
        return np.unpackbits(bits, count=n).astype(bool)
    if name in FLOATS and f"{name}_rows_bits" in _names(stored):
        full = _key_array(path, int(stored["key"]), name)
        rows = np.unpackbits(stored[f"{name}_rows_bits"], count=len(full)).astype(bool)
        full[rows] = stored[name]
        return full
    if name in FLOATS:
        return stored[name].astype(np.float64)
    if name == "fragment":
        return stored[name].astype(np.int32)
    return stored[name]


def _names(stored) -> list[str] | Any:
    """The array names of ``stored`` (a dict or an open npz)."""
    return stored.files if hasattr(stored, "files") else stored


# the last key frame read: (its path, its stamp, its arrays as stored)
_KEY_READ: list[tuple[str, tuple[int, int, int], dict[str, np.ndarray]]] = []


def _key_array(frame_file: str | Path, index: int, name: str) -> np.ndarray:
    """The float64 array ``name`` of key frame ``index`` of ``frame_file``'s
    run folder (a copy), its file read once while frames against it are."""
    where = frame_path(Path(frame_file).resolve().parent.parent, index)
    try:
        st = where.stat()
        stamp = (st.st_ino, st.st_mtime_ns, st.st_size)
        if not (_KEY_READ and _KEY_READ[0][:2] == (str(where), stamp)):
            with np.load(where, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
            _KEY_READ[:] = [(str(where), stamp, arrays)]
    except (OSError, ValueError) as exc:
        raise RunError(
            f"{frame_file}: it holds only what changed since its key frame "
            f"{where.name}, which is unreadable ({exc}); keep a run folder whole"
        ) from None
    return _KEY_READ[0][2][name].astype(np.float64)


def _constant(frame_file: str | Path, name: str) -> np.ndarray:
    """``name`` (radius, mass) of a format-2 frame: from its run's particles.npz."""
    where = Path(frame_file).resolve().parent.parent / PARTICLES_FILE
    try:
        particles = _particles(where)
    except (OSError, ValueError) as exc:
        raise RunError(f"{where}: unreadable ({exc})") from None
    if particles is None:
        raise RunError(
            f"{frame_file}: its {name} is in the run folder's {PARTICLES_FILE}, "
            f"which is missing ({where}); keep a run folder whole"
        )
    return particles[name].copy()


def load_frame(path: str | Path) -> Frame:
    """One frame's arrays (either format: see FORMAT); refuses pickled objects."""
    with np.load(path, allow_pickle=False) as data:
        raw = {k: data[k] for k in data.files}
    if "format" not in raw:
        return Frame(raw, path)  # format 1
    return decode_frame(raw, path)


def load_arrays(path: str | Path, names: tuple[str, ...] | list[str]) -> Frame:
    """Only the arrays ``names`` of one frame (either format), as
    :func:`load_frame` returns them; an ``.npz`` is a zip, so the frame's
    other arrays are not read (for the analyses that follow one or two arrays
    through every frame). A name the frame lacks raises :class:`MissingArray`."""
    with np.load(path, allow_pickle=False) as data:
        version_2 = "format" in data.files
        held = [str(k) for k in data["fields"]] + ["t"] if version_2 else data.files
        for name in names:
            if name not in held:
                raise MissingArray(
                    f"{path}: the frame has no {name!r} (it holds "
                    f"{', '.join(held)}; the run's output.fields chose them)"
                )
        frame = Frame({}, path)
        for name in names:  # format 1: the arrays as they are
            frame[name] = _decoded(data, name, path) if version_2 else data[name]
    return frame


def load_frames(run_dir: str | Path) -> list[Frame]:
    """Every frame of a run folder, in order: one dict of arrays a frame.

    The arrays (docs/run-folder.md): ``t`` [s]; per particle ``x``, ``v``,
    ``omega`` (N, 3), ``radius``, ``mass``, ``density``, ``moisture``,
    ``temperature``, ``fragment``, ``on_roof``; per bond ``intact``; with
    guards the ``guard_*`` arrays; those of them the run's ``output.fields``
    chose (all by default). Frame 0 is the initial state.
    """
    return [load_frame(p) for p in frame_paths(run_dir)]


def load_summary(run_dir: str | Path) -> dict[str, Any]:
    """A run folder's ``summary.json`` as a dict (docs/run-folder.md)."""
    with open(Path(run_dir) / SUMMARY_FILE, encoding="utf-8") as fh:
        return json.load(fh)
