"""Sweep files: a base scenario and a grid or a table of overrides (DESIGN §12).

A sweep file is TOML::

    base = "house.toml"        # optional, relative to this file; default Table II
    [set]                      # optional: overrides for every run
    "simulation.duration" = 2.0
    [grid]                     # every combination of these values ...
    "roof.pitch_deg" = [30, 35, 40, 45]
    "roof.material" = ["metal", "pvc"]
    # ... or instead of [grid], one run per row of a CSV file:
    # table = "runs.csv"       # header: dotted keys; cells: TOML values or text

Every run is validated (its resolved scenario built) before anything runs;
a bad file, key or value is a :class:`SweepError`, one line naming the sweep
file and key, or the CSV file and line, and what is allowed.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snowslide.config import Scenario, ScenarioError, parse_override
from snowslide.constants import FRAME_FIELDS

TOP_KEYS = ("base", "set", "grid", "table")
# keys that do not change a run's frames (bitwise equal at any thread count;
# checkpoints only allow resuming): left out of the run's hash
HASH_IGNORED = ("simulation.threads", "simulation.checkpoint_every")
# keys added with mesh roofs, at the values that leave a run as it was: a run
# that does not use them keeps the key it had before them
MESH_DEFAULTS = {
    "roof.mesh": "", "roof.mesh_scale": 1.0, "roof.mesh_up": "z",
    "snowpack.depth": "auto", "snowpack.overhang": 0.0,
    # how frames are written (issue 36): the same physics, the same figures
    # to float32's rounding; a run finished before them is found again
    "output.fields": list(FRAME_FIELDS), "output.precision": "float32",
    # the roof's restraints (issue 33) at the values that add none
    "roof.cold_eave": 0.0, "snowpack.faces": "first", "thermal.soffit_u_value": 10.0,
    # the bonds' fracture energy at the paper's brittle law
    "bonds.fracture_energy": "brittle",
}  # fmt: skip


class SweepError(ScenarioError):
    """A sweep file that cannot be used; the message is one line for the user."""


@dataclass(frozen=True)
class Run:
    """One run of a sweep: its overrides, resolved scenario and hash."""

    overrides: dict[str, Any]
    scenario: Scenario
    key: str
    where: str  # "grid roof.pitch_deg=30, ..." or "runs.csv line 3", for messages


@dataclass(frozen=True)
class Sweep:
    """A parsed and validated sweep file."""

    path: Path
    runs: list[Run]
    swept: list[str]  # the keys that vary, in the file's order
    base_overrides: dict[str, Any] = field(default_factory=dict)


def run_key(scenario: Scenario) -> str:
    """16 hex digits of the sha256 of the resolved scenario's TOML, less the keys
    of :data:`HASH_IGNORED`, with the laws' revision (physics.REVISION): the
    run folder's name."""
    from snowslide.physics import REVISION

    data = scenario.resolved().model_dump()
    for dotted in HASH_IGNORED:
        section, key = dotted.split(".")
        data[section].pop(key, None)
    if not data["guards"]:  # a run without guards keeps the key it had before them
        del data["guards"]
    if not data["materials"]:
        del data["materials"]
    for dotted, value in MESH_DEFAULTS.items():
        section, key = dotted.split(".")
        if data[section].get(key) == value:
            del data[section][key]
    # a house under a built-in roof (issue 34) changes where the snow lands;
    # a roof without one, or a mesh (its own walls), runs as before it came
    if data["roof"].get("walls") is False or data["roof"].get("shape") == "mesh":
        data["roof"].pop("walls", None)
        data["roof"].pop("overhang", None)
    # sleeping snow (issue 36): off, the run steps as before it came, and its
    # thresholds do nothing
    if data["simulation"].get("sleep") is False:
        for key in ("sleep", "sleep_speed", "sleep_force", "sleep_steps"):
            data["simulation"].pop(key, None)
    data["physics"] = {"revision": REVISION}
    import tomli_w

    return hashlib.sha256(tomli_w.dumps(data).encode()).hexdigest()[:16]


def load_sweep(path: str | Path) -> Sweep:
    """Parse, expand and validate a sweep file; raises :class:`SweepError`."""
    path = Path(path)
    name = path.name
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SweepError(f"sweep file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"cannot read sweep file {path}: {exc}") from None
    except ValueError as exc:
        raise SweepError(f"malformed TOML in {path}: {exc}") from None
    for key in doc:
        if key not in TOP_KEYS:
            raise SweepError(
                f"{name}: unknown key {key!r} (allowed: {', '.join(TOP_KEYS)})"
            )
    base = _base(path, doc)
    fixed = _table_of(doc, "set", name)
    try:
        base = base.with_overrides(fixed) if fixed else base
    except ScenarioError as exc:
        raise SweepError(f"{name}: [set]: {exc}") from None
    if "grid" in doc and "table" in doc:
        raise SweepError(f"{name}: has both [grid] and table; a sweep uses one")
    if "grid" in doc:
        swept, rows = _grid(doc, name)
    elif "table" in doc:
        swept, rows = _table(path, doc["table"])
    else:
        raise SweepError(f"{name}: needs a [grid] of values or table = 'runs.csv'")
    runs: list[Run] = []
    seen: dict[str, str] = {}
    for where, overrides in rows:
        try:
            scenario = base.with_overrides(overrides).resolved()
        except ScenarioError as exc:
            raise SweepError(f"{where}: {exc}") from None
        key = run_key(scenario)
        if key in seen:
            raise SweepError(f"{where}: same scenario as {seen[key]}")
        seen[key] = where
        runs.append(Run(overrides, scenario, key, where))
    return Sweep(path=path, runs=runs, swept=swept, base_overrides=fixed)


def _base(path: Path, doc: dict[str, Any]) -> Scenario:
    if "base" not in doc:
        return Scenario()
    base = doc["base"]
    if not isinstance(base, str):
        raise SweepError(f"{path.name}: base = {base!r}: expected a scenario file name")
    target = path.parent / base
    if not target.is_file():
        raise SweepError(f"{path.name}: base = {base!r}: scenario file not found")
    try:
        return Scenario.from_toml(target)
    except ScenarioError as exc:
        raise SweepError(f"{path.name}: base = {base!r}: {exc}") from None


def _table_of(doc: dict[str, Any], section: str, name: str) -> dict[str, Any]:
    body = doc.get(section, {})
    if not isinstance(body, dict):
        raise SweepError(f"{name}: [{section}] must be a table of dotted keys")
    for key in body:
        _check_dotted(key, f"{name}: [{section}]")
    return dict(body)


def _check_dotted(key: str, where: str) -> None:
    try:
        Scenario().with_overrides({key: _probe(key)})
    except ScenarioError as exc:
        if "unknown" in str(exc) or "override key" in str(exc):
            raise SweepError(f"{where}: {exc}") from None


def _probe(key: str) -> Any:
    """The default value of a dotted key (so only the key's name is tested)."""
    section, _, name = key.partition(".")
    return getattr(getattr(Scenario(), section, None), name, None)


def _grid(doc: dict[str, Any], name: str):
    grid = _table_of(doc, "grid", name)
    if not grid:
        raise SweepError(f"{name}: [grid] is empty; give at least one key = [values]")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise SweepError(
                f"{name}: grid {key!r} = {values!r}: expected a non-empty list"
            )
    keys = list(grid)
    rows = []
    for combo in itertools.product(*(grid[k] for k in keys)):
        overrides = dict(zip(keys, combo, strict=True))
        where = f"{name}: grid " + ", ".join(f"{k}={v!r}" for k, v in overrides.items())
        rows.append((where, overrides))
    return keys, rows


def _table(path: Path, table: Any):
    if not isinstance(table, str):
        raise SweepError(f"{path.name}: table = {table!r}: expected a CSV file name")
    target = path.parent / table
    try:
        text = target.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise SweepError(f"{path.name}: table = {table!r}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{path.name}: table = {table!r}: {exc}") from None
    reader = csv.reader(text.splitlines())
    header = next(reader, None)
    if not header or not any(h.strip() for h in header):
        raise SweepError(f"{table}: empty; the first line names the keys")
    keys = [h.strip() for h in header]
    for key in keys:
        _check_dotted(key, f"{table} line 1")
    if len(set(keys)) != len(keys):
        raise SweepError(f"{table} line 1: a key is named twice: {', '.join(keys)}")
    rows = []
    for line, cells in enumerate(reader, start=2):
        if not cells or not any(c.strip() for c in cells):
            continue
        if len(cells) != len(keys):
            raise SweepError(
                f"{table} line {line}: {len(cells)} cells for {len(keys)} keys"
            )
        overrides = {}
        for key, cell in zip(keys, cells, strict=True):
            if cell.strip():
                overrides[key] = parse_override(f"{key}={cell}")[1]
        rows.append((f"{table} line {line}", overrides))
    if not rows:
        raise SweepError(f"{table}: no runs (only a header line)")
    return keys, rows
