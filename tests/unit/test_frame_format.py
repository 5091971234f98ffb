"""Frames in format 1 (before output.fields/precision), 2 and 3 (issue 36
item 3: the rows that did not change since a key frame left out).

Format 1 frames are written here with plain ``np.savez`` of the engine's
arrays, as the writer of every run before format 2 did; format 2 frames by
write_frame under a run folder's particles.npz (io.frames.write_particles).
Both must load into the same keys, dtypes and (float64, or float32's
rounding) values.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from snowslide.constants import FRAME_FIELDS
from snowslide.errors import RunError
from snowslide.io import frames
from snowslide.io.frames import MissingArray, load_frame, write_frame, write_particles

# the default scene's counts (2,184 particles, 10,491 bonds) and a small one
DEFAULT = (2184, 10491)
SMALL = (72, 226)


def engine_frame(n: int, n_bonds: int, guards: int = 0, seed: int = 0) -> dict:
    """Arrays shaped and typed as Engine.frame() makes them, random values."""
    rng = np.random.default_rng(seed)
    frame = {
        "t": np.float64(1234.5678901234),
        "x": rng.normal(2.0, 1.5, (n, 3)),
        "v": rng.normal(0.0, 0.3, (n, 3)),
        "omega": rng.normal(0.0, 2.0, (n, 3)),
        "radius": np.full(n, 0.075),
        "mass": rng.uniform(0.5, 0.8, n),
        "density": rng.uniform(250.0, 450.0, n),
        "moisture": rng.uniform(0.0, 0.1, n),
        "temperature": rng.uniform(-4.0, 0.0, n),
        "fragment": np.sort(rng.integers(0, max(n // 3, 1), n)).astype(np.int32),
        "on_roof": rng.random(n) < 0.7,
        "intact": rng.random(n_bonds) < 0.9,
    }
    if guards:
        load = rng.normal(0.0, 100.0, (guards, 3))
        frame |= {
            "guard_force": load,
            "guard_force_n": np.linalg.norm(load, axis=1),
            "guard_downslope_n": load[:, 0].copy(),
            "guard_peak_n": np.abs(load[:, 1]),
            "guard_intact": np.array([True, False] * (guards // 2)),
            "guard_failed_t": np.full(guards, np.inf),
        }
    return frame


def run_folder(tmp_path: Path, frame: dict, fields=FRAME_FIELDS, precision="float32"):
    """A run folder with particles.npz (format 2): the folder."""
    write_particles(tmp_path, frame["radius"], frame["mass"], fields, precision)
    return tmp_path


def test_format_1_frames_load_as_they_were_written(tmp_path):
    """A frame written as before format 2 (np.savez of the engine's arrays)."""
    frame = engine_frame(*SMALL, guards=2)
    path = frames.frame_path(tmp_path, 0)
    path.parent.mkdir()
    np.savez(path, **frame)
    got = load_frame(path)
    assert list(got) == list(frame)
    for k, a in frame.items():
        assert got[k].dtype == a.dtype, k
        np.testing.assert_array_equal(got[k], a, err_msg=k)


def test_without_particles_npz_write_frame_writes_format_1(tmp_path):
    """A run folder from before format 2 (resumed) goes on in format 1."""
    frame = engine_frame(*SMALL)
    path = write_frame(tmp_path, 3, frame)
    with np.load(path) as raw:
        assert "format" not in raw.files and raw["x"].dtype == np.float64


@pytest.mark.parametrize("guards", [0, 4])
def test_float64_frames_are_the_engine_arrays_bit_for_bit(tmp_path, guards):
    frame = engine_frame(*DEFAULT, guards=guards)
    got = load_frame(write_frame(run_folder(tmp_path, frame, precision="float64"),
                                 0, frame))  # fmt: skip
    assert list(got) == list(frame)  # the same keys in the same order
    for k, a in frame.items():
        assert got[k].dtype == a.dtype, k
        assert got[k].tobytes() == np.asarray(a).tobytes(), k


def test_float32_frames_round_to_float32_and_read_back_as_float64(tmp_path):
    """Each float is the float32 nearest the engine's (round to nearest, so
    within half a float32 spacing); flags, labels, t, radius, mass exact."""
    frame = engine_frame(*DEFAULT, guards=2)
    got = load_frame(write_frame(run_folder(tmp_path, frame), 0, frame))
    assert list(got) == list(frame)
    for k, a in frame.items():
        assert got[k].dtype == a.dtype, k
        if k in frames.FLOATS:
            np.testing.assert_array_equal(got[k], a.astype(np.float32), err_msg=k)
            spacing = np.spacing(np.abs(a).astype(np.float32)).astype(np.float64)
            assert np.all(np.abs(got[k] - a) <= 0.5 * spacing), k
        else:
            assert got[k].tobytes() == np.asarray(a).tobytes(), k


@pytest.mark.parametrize("n", [0, 1, 7, 8, 9, 10491])
def test_intact_and_on_roof_bits_round_trip_exactly(tmp_path, n):
    frame = engine_frame(max(n, 1), n, seed=n)
    frame["on_roof"] = frame["on_roof"][: max(n, 1)]
    got = load_frame(write_frame(run_folder(tmp_path, frame), 0, frame))
    for k in ("intact", "on_roof"):
        assert got[k].dtype == np.bool_ and got[k].shape == frame[k].shape
        np.testing.assert_array_equal(got[k], frame[k])
    with np.load(frames.frame_path(tmp_path, 0)) as raw:
        assert raw["intact_bits"].nbytes == (n + 7) // 8  # 1 bit a bond


def test_fields_choose_the_arrays_and_a_missing_one_is_named(tmp_path):
    frame = engine_frame(*SMALL, guards=2)
    folder = run_folder(tmp_path, frame, fields=["x", "radius", "intact"])
    got = load_frame(write_frame(folder, 0, frame))
    assert list(got) == ["t", "x", "radius", "intact"]
    np.testing.assert_array_equal(got["radius"], frame["radius"])  # particles.npz
    assert "v" not in got and got.get("v") is None
    with pytest.raises(MissingArray) as err:
        got["v"]
    msg = str(err.value)
    assert "\n" not in msg and "'v'" in msg and "output.fields" in msg
    assert isinstance(err.value, KeyError)  # readers that catch KeyError still do


def test_guards_field_writes_every_guard_array(tmp_path):
    frame = engine_frame(*SMALL, guards=2)
    got = load_frame(write_frame(run_folder(tmp_path, frame, fields=["x", "guards"]),
                                 0, frame))  # fmt: skip
    assert [k for k in got if k.startswith("guard_")] == [
        k for k in frame if k.startswith("guard_")
    ]


def test_format_2_without_particles_npz_is_a_one_line_error(tmp_path):
    frame = engine_frame(*SMALL)
    path = write_frame(run_folder(tmp_path, frame), 0, frame)
    (tmp_path / frames.PARTICLES_FILE).unlink()
    with pytest.raises(RunError, match=r"particles\.npz.*missing") as err:
        load_frame(path)
    assert "\n" not in str(err.value)


def test_a_newer_format_is_refused_in_one_line(tmp_path):
    path = frames.frame_path(tmp_path, 0)
    path.parent.mkdir()
    np.savez(path, format=np.int64(frames.FORMAT + 1), t=np.float64(0.0),
             fields=np.array(["x"]), x=np.zeros((1, 3)))  # fmt: skip
    with pytest.raises(RunError, match=f"frame format {frames.FORMAT + 1}"):
        load_frame(path)


def _bytes_per_particle(tmp_path: Path, n: int, n_bonds: int, **kw) -> float:
    frame = engine_frame(n, n_bonds)
    path = write_frame(run_folder(tmp_path, frame, **kw), 0, frame)
    return path.stat().st_size / n


@pytest.mark.parametrize(("n", "n_bonds"), [DEFAULT, SMALL])
def test_frame_size_a_particle(tmp_path, n, n_bonds):
    """Bytes a particle a frame, all of today's arrays (the default fields).

    Format 1 (np.savez of the engine's float64 arrays): 8 * 15 + 4 + 1 +
    bonds/N bytes a particle, 123.2 on the default scene. Format 2 float32:
    x, v, omega 36, density, moisture, temperature 12, fragment 2 (uint16
    below 65,536 particles), on_roof 1/8, intact bonds/N/8: 50.7 on the
    default scene, plus the npz's members' headers and the frame's list of
    its arrays (measured 280 B a member: 1.8 B a particle here, 55 on the
    72-particle scene). Issue 36's 24 B a particle needs the
    frames to leave out particles that did not change (sleeping snow, not
    built): x and v alone are 24 B in float32.
    """
    old = io.BytesIO()
    np.savez(old, **engine_frame(n, n_bonds))
    before = len(old.getvalue()) / n
    after = _bytes_per_particle(tmp_path, n, n_bonds)
    payload = 36 + 12 + 2 + 1 / 8 + n_bonds / n / 8
    # 14 npz members, each a zip entry (local + central header, zip64 extra:
    # ~120 B) and an npy header (128 B), plus "fields" (11 names of 11 chars)
    header = 14 * 300 / n
    assert payload < after <= payload + header
    if (n, n_bonds) == DEFAULT:
        assert before == pytest.approx(123.2, abs=0.1)
        assert after <= 53.0
    x_v = _bytes_per_particle(tmp_path, n, n_bonds, fields=["x", "v"])
    assert 24 < x_v <= 24 + 5 * 300 / n


@pytest.mark.parametrize(
    ("output", "words"),
    [
        ({"precision": "float16"}, ["output.precision", "float16", "float32"]),
        ({"fields": ["x", "speed"]}, ["output.fields", "'speed'", "allowed: x, v"]),
        ({"fields": ["v", "mass"]}, ["output.fields", "must hold 'x'"]),
        ({"fields": ["x", "x"]}, ["output.fields", "twice"]),
    ],
)
def test_bad_output_keys_are_one_line_errors(output, words):
    from snowslide import Scenario
    from snowslide.errors import ScenarioError

    with pytest.raises(ScenarioError) as err:
        Scenario.from_dict({"output": output})
    msg = str(err.value)
    assert "\n" not in msg and all(w in msg for w in words), msg


def test_a_missing_array_is_a_one_line_error_for_the_cli(tmp_path):
    frame = engine_frame(*SMALL)
    got = load_frame(write_frame(run_folder(tmp_path, frame, fields=["x"]), 0, frame))
    with pytest.raises(RunError):  # snowslide's CLI prints RunError as one line
        got["mass"]


def _moved(frame: dict, share: float, seed: int = 1) -> dict:
    """``frame`` with a ``share`` of its particles moved and heated (the rest
    at rest: asleep) and a later time."""
    rng = np.random.default_rng(seed)
    n = len(frame["x"])
    move = rng.random(n) < share
    out = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in frame.items()}
    out["t"] = np.float64(frame["t"] + 600.0)
    for name in ("x", "v", "omega"):
        out[name][move] += 1e-3
    out["temperature"][move] -= 0.01
    return out


def test_frames_at_rest_keep_only_what_changed_and_load_whole(tmp_path):
    """Format 3: a frame after its key holds of x, v, omega, density,
    moisture, temperature only the rows whose stored bits changed; it loads
    (load_frame and load_arrays) to exactly the arrays format 2 gives, and
    is the smaller for it: 10 % of the default scene's particles moving
    leave about 10 % of the 48 B of floats, plus the 2 B of fragments, the
    flags' bits and six 1/8 B row masks."""
    first = engine_frame(*DEFAULT)
    folder = run_folder(tmp_path, first)
    key_path = write_frame(folder, 0, first)
    later = _moved(first, 0.1)
    path = write_frame(folder, 1, later)
    with np.load(path) as raw:
        assert int(raw["key"]) == 0 and raw["x"].shape[0] < 0.15 * DEFAULT[0]
    whole = frames.decode_frame(frames.encode_frame(later, FRAME_FIELDS, "float32"),
                                path)  # fmt: skip
    got = load_frame(path)
    for name in whole:
        assert np.array_equal(got[name], whole[name]), name
    part = frames.load_arrays(path, ["x", "temperature", "on_roof"])
    assert np.array_equal(part["x"], whole["x"])
    assert np.array_equal(part["temperature"], whole["temperature"])
    size = path.stat().st_size / DEFAULT[0]
    assert (
        size
        < 0.2 * 48 + 2 + 1 / 8 + DEFAULT[1] / DEFAULT[0] / 8 + 1 + 20 * 300 / DEFAULT[0]
    )
    assert size < 0.35 * key_path.stat().st_size / DEFAULT[0]


def test_a_frame_becomes_a_key_when_most_of_it_moved_or_after_key_every(tmp_path):
    """More than KEY_SHARE of the rows changed: the frame holds them all (a
    key); the KEY_EVERY-th frame after a key is a key again; so a reader
    needs two files for any frame."""
    first = engine_frame(*SMALL)
    folder = run_folder(tmp_path, first)
    write_frame(folder, 0, first)
    moved = _moved(first, 0.9)
    with np.load(write_frame(folder, 1, moved)) as raw:
        assert "key" not in raw.files  # nearly all moved: a key
    keys = []
    for i in range(2, 2 + frames.KEY_EVERY + 1):
        with np.load(write_frame(folder, i, _moved(moved, 0.05, seed=i))) as raw:
            keys.append(int(raw["key"]) if "key" in raw.files else i)
    assert keys[: frames.KEY_EVERY - 1] == [1] * (frames.KEY_EVERY - 1)
    assert keys[frames.KEY_EVERY - 1] == frames.KEY_EVERY + 1  # a new key
    # a run writing its frames again from an earlier one starts a new key
    with np.load(write_frame(folder, 1, _moved(moved, 0.05))) as raw:
        assert "key" not in raw.files


def test_a_frame_whose_key_is_gone_is_a_one_line_error(tmp_path):
    first = engine_frame(*SMALL)
    folder = run_folder(tmp_path, first)
    key = write_frame(folder, 0, first)
    path = write_frame(folder, 1, _moved(first, 0.1))
    key.unlink()
    with pytest.raises(RunError, match="key frame frame_00000.npz") as err:
        load_frame(path)
    assert "\n" not in str(err.value)
