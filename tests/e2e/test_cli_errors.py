"""Bad input through the CLI (DESIGN §8, cli.py's contract).

Every configuration error exits with status 2 and prints ONE line on stderr,
``snowslide: error: ...``, naming the key and the value and saying what is
allowed; never a traceback, and no output folder is created. Each case runs
``snowslide`` in a fresh interpreter, as a user would.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import TABLE2, assert_one_error_line, run_cli
from snowslide.io.frames import frame_paths, load_frame, load_summary

EXIT_FAILED, EXIT_USAGE = 1, 2


@dataclass
class Case:
    """``snowslide run [FILE] --out DIR ARGS`` must fail naming every ``expect``."""

    args: list[str]
    expect: list[str]  # substrings of the error line (case-insensitive)
    toml: str | None = None  # written to tmp_path/scenario.toml and passed first
    missing: bool = False  # pass a scenario file that does not exist


def _sets(*pairs: str) -> list[str]:
    return [a for p in pairs for a in ("--set", p)]


CASES = {
    # unknown names: the message names the bad name and suggests the nearest
    "unknown_key_set": Case(
        _sets("roof.pich_deg=30"), ["'roof.pich_deg'", "did you mean 'roof.pitch_deg'"]
    ),
    "unknown_key_file": Case(
        [],
        ["'snowpack.radiuss'", "did you mean 'snowpack.radius'"],
        toml="[snowpack]\nradiuss = 0.02\n",
    ),
    "unknown_section_set": Case(
        _sets("rooof.pitch_deg=30"),
        ["'rooof'", "did you mean 'roof'", "allowed: simulation, roof, snowpack"],
    ),
    "unknown_section_file": Case(
        [], ["'snowpak'", "did you mean 'snowpack'"], toml="[snowpak]\nnx = 3\n"
    ),
    # wrong types
    "string_for_number": Case(
        _sets("roof.pitch_deg=steep"), ["roof.pitch_deg", "'steep'", "valid number"]
    ),
    "bool_for_number": Case(
        _sets("snowpack.radius=true"), ["snowpack.radius", "true", "valid number"]
    ),
    "bool_for_number_file": Case(
        [],
        ["roof.pitch_deg", "true", "valid number"],
        toml="[roof]\npitch_deg = true\n",
    ),
    "float_for_int": Case(
        _sets("snowpack.nx=2.5"), ["snowpack.nx", "2.5", "valid integer"]
    ),
    "string_for_auto_or_number": Case(
        _sets("simulation.dt=fast"),
        ["simulation.dt", "'fast'", "a number or 'auto'"],
    ),
    "string_not_in_choice": Case(
        _sets("roof.shape=dome"), ["roof.shape", "'dome'", "'shed', 'gable' or 'mesh'"]
    ),
    # out of range: the bound is part of the message
    "pitch_0": Case(
        _sets("roof.pitch_deg=0"), ["roof.pitch_deg = 0", "greater than 0"]
    ),
    "pitch_90": Case(
        _sets("roof.pitch_deg=90"), ["roof.pitch_deg = 90", "less than 90"]
    ),
    "pitch_95": Case(
        _sets("roof.pitch_deg=95"), ["roof.pitch_deg = 95", "less than 90"]
    ),
    "nx_0": Case(
        _sets("snowpack.nx=0"), ["snowpack.nx = 0", "greater than or equal to 1"]
    ),
    "radius_0": Case(
        _sets("snowpack.radius=0.0"), ["snowpack.radius = 0", "greater than 0"]
    ),
    "radius_negative": Case(
        _sets("snowpack.radius=-0.01"), ["snowpack.radius = -0.01", "greater than 0"]
    ),
    "moisture_above_1": Case(
        _sets("snowpack.moisture_max=1.5"),
        ["snowpack.moisture_max = 1.5", "less than or equal to 1"],
    ),
    "density_below_30": Case(
        _sets("snowpack.density_min=20"),
        ["snowpack.density_min = 20", "greater than or equal to 30"],
    ),
    "density_above_917": Case(
        _sets("snowpack.density_max=1000"),
        ["snowpack.density_max = 1000", "less than or equal to 917"],
    ),
    "range_in_file": Case(
        [], ["roof.pitch_deg = 95", "less than 90"], toml="[roof]\npitch_deg = 95\n"
    ),
    # min > max
    "density_min_above_max": Case(
        _sets("snowpack.density_min=400", "snowpack.density_max=300"),
        [
            "snowpack.density_min = 400",
            "snowpack.density_max = 300",
            "min must not exceed max",
        ],
    ),
    "moisture_min_above_max": Case(
        _sets("snowpack.moisture_min=0.5", "snowpack.moisture_max=0.2"),
        [
            "snowpack.moisture_min = 0.5",
            "snowpack.moisture_max = 0.2",
            "min must not exceed max",
        ],
    ),
    # files
    "missing_file": Case([], ["not found", "no_such_scenario.toml"], missing=True),
    "malformed_toml": Case(
        [], ["malformed toml", "scenario.toml", "line 1"], toml="[roof\npitch_deg = 3\n"
    ),
    # --set syntax
    "set_without_equals": Case(
        _sets("roof.pitch_deg"), ["'roof.pitch_deg'", "expected section.key=value"]
    ),
    "set_without_section": Case(
        _sets("pitch_deg=30"), ["'pitch_deg'", "expected section.key"]
    ),
    "set_too_many_dots": Case(
        _sets("roof.pitch.deg=30"), ["'roof.pitch.deg'", "expected section.key"]
    ),
    # consistency of the resolved scenario: the default pack reaches 0.38 m up
    # the slope from eave_gap = -0.4, so a 0.2 m roof cannot hold it
    "roof_too_short": Case(
        _sets("roof.length=0.2"),
        ["roof.length = 0.2", "snowpack.eave_gap = -0.4", "past the ridge"],
    ),
}


def _assert_one_line_error(proc, expect: list[str], status: int) -> str:
    return assert_one_error_line(proc, status, tuple(expect))


@pytest.mark.parametrize("case", CASES.values(), ids=CASES.keys())
def test_bad_input_is_one_line_usage_error(cli, tmp_path: Path, case: Case) -> None:
    out = tmp_path / "out"
    before: list[str | Path] = []
    if case.toml is not None:
        path = tmp_path / "scenario.toml"
        path.write_text(case.toml, encoding="utf-8")
        before.append(path)
    if case.missing:
        before.append(tmp_path / "no_such_scenario.toml")
    if not before:  # the cases are written against Table II's defaults
        before.append(TABLE2)
    proc = cli("run", *before, "--out", out, *case.args)
    _assert_one_line_error(proc, case.expect, EXIT_USAGE)
    assert not out.exists()  # refused before anything was written


def test_non_empty_out_is_refused_without_force(cli, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine", encoding="utf-8")
    proc = cli("run", "--out", out, "--quiet")
    _assert_one_line_error(proc, [str(out), "not empty", "--force"], EXIT_FAILED)
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert (out / "keep.txt").read_text(encoding="utf-8") == "mine"


def test_force_overwrites_a_previous_run(tiny_run: Path, tiny_rerun: Path) -> None:
    # tiny_rerun ran with --force into a copy of tiny_run plus a stale frame
    summary = load_summary(tiny_rerun)
    assert summary["complete"]
    frames = frame_paths(tiny_rerun)
    assert [p.name for p in frames] == [
        f"frame_{i:05d}.npz" for i in range(summary["frames"])
    ]  # the stale frame_00099.npz is gone
    first = load_frame(frames[0])
    np.testing.assert_array_equal(first["x"], load_frame(frame_paths(tiny_run)[0])["x"])


def test_info_on_a_folder_without_frames_is_one_line_error(cli, tmp_path: Path) -> None:
    missing = tmp_path / ("a_long_folder_name_" * 4) / "run"
    proc = cli("info", missing)
    _assert_one_line_error(proc, [str(missing), "no such run folder"], EXIT_USAGE)


# -- fuzzed input through the real CLI ------------------------------------

NASTY_SETS = {
    "unicode": "❄.ünïcødé=☃",
    "empty": "",
    "equals": "=",
    "three_parts": "a.b.c=1",
    "pitch_nan": "roof.pitch_deg=nan",
    "stiffness_inf": "roof.stiffness=inf",  # was a ZeroDivisionError traceback
    "nx_1e9": "snowpack.nx=1e9",
    "long_int": "roof.pitch_deg=" + "9" * 20_000,  # was a ValueError traceback
    "long_key": "roof." + "k" * 50_000 + "=1",
    "newline": "roof.pitch_deg=30\n[roof]\npitch_deg = 95",
}


def _cli_error(args: list[str], tmp_path: Path) -> str:
    out = tmp_path / "out"
    line = assert_one_error_line(run_cli("run", TABLE2, *args, "--out", out), 2)
    assert not out.exists()
    return line


@pytest.mark.parametrize("text", NASTY_SETS.values(), ids=NASTY_SETS.keys())
def test_nasty_set_through_the_cli_is_one_line_usage_error(
    tmp_path: Path, text: str
) -> None:
    _cli_error(["--set", text], tmp_path)


@pytest.mark.parametrize(
    "content",
    [b"\xff\xfe\x00garbage", b"v = " + b"1" * 5000],
    ids=["binary", "long_int"],
)
def test_nasty_file_through_the_cli_is_one_line_usage_error(
    tmp_path: Path, content: bytes
) -> None:
    path = tmp_path / "scenario.toml"
    path.write_bytes(content)
    _cli_error([str(path)], tmp_path)
