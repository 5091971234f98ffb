"""The one CLI runner and the one one-line-error check that every test uses."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

CLI_TIMEOUT = 600  # [s] a cold numba compile of the kernels takes ~40-60 s
# the shed roof on a narrow house (2,184 particles: the default scene before
# the gable house), for the runs whose tests size their phases by it
SHED = Path(__file__).resolve().parents[1] / "scenarios" / "shed.toml"


def cli_argv(*args: str | Path) -> list[str]:
    """The command line of ``snowslide ARGS...`` in this interpreter."""
    return [sys.executable, "-m", "snowslide.cli", *map(str, args)]


def run_cli(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``snowslide ARGS...`` in a fresh interpreter; text output captured."""
    return subprocess.run(
        cli_argv(*args),
        capture_output=True,
        text=True,
        timeout=CLI_TIMEOUT,
        cwd=cwd,
        check=False,
    )


def assert_one_error_line(
    proc, status: int, expect: tuple[str, ...] = (), prefix: str = "snowslide"
) -> str:
    """``proc`` (returncode, stdout, stderr) failed with ``status`` and printed
    exactly one ``<prefix>...: error: ...`` line on stderr, no traceback, with
    every text of ``expect`` in it (case-insensitive); returns the line."""
    out = (proc.stdout or "") + proc.stderr
    assert "Traceback" not in out, out[-2000:]
    assert proc.returncode == status, out[-2000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    line = lines[0]
    assert line.startswith(prefix) and ": error: " in line, line
    for text in expect:
        assert text.lower() in line.lower(), f"{text!r} not in {line!r}"
    return line


# the paper's Table II scene (isothermal, 1,500 particles, seconds): what the
# CLI ran with no scenario before the default became the thaw on a house
TABLE2 = Path(__file__).resolve().parents[1] / "scenarios" / "paper_table2.toml"
