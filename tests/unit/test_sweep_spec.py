"""Sweep files: expansion, hashing, one-line errors; results table; sweep-plot."""

from __future__ import annotations

from pathlib import Path

import pytest

from snowslide.config import Scenario
from snowslide.sweep import SweepError, load_sweep, read_results, run_key, write_results


def write(tmp_path, text: str, name: str = "sweep.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_grid_is_every_combination_over_the_base(tmp_path):
    write(tmp_path, "[roof]\neave_height = 2.0\n", "base.toml")
    sweep = load_sweep(
        write(
            tmp_path,
            (
                'base = "base.toml"\n[set]\n"simulation.duration" = 0.5\n'
                '[grid]\n"roof.pitch_deg" = [30, 35, 40]\n'
                '"roof.material" = ["metal", "pvc"]\n'
            ),
        )
    )
    assert len(sweep.runs) == 6
    assert sweep.swept == ["roof.pitch_deg", "roof.material"]
    first = sweep.runs[0]
    assert first.overrides == {"roof.pitch_deg": 30, "roof.material": "metal"}
    assert first.scenario.roof.eave_height == 2.0
    assert first.scenario.simulation.duration == 0.5
    assert len({r.key for r in sweep.runs}) == 6


def test_table_rows_and_blank_cells(tmp_path):
    write(tmp_path, "roof.pitch_deg,roof.material\n30,pvc\n45,\n", "runs.csv")
    sweep = load_sweep(write(tmp_path, 'table = "runs.csv"\n'))
    assert [r.overrides for r in sweep.runs] == [
        {"roof.pitch_deg": 30, "roof.material": "pvc"},
        {"roof.pitch_deg": 45},
    ]
    assert sweep.runs[1].scenario.roof.material == "metal"  # the base's


def test_hash_ignores_threads_and_checkpoints_only():
    base = Scenario()
    key = run_key(base)
    assert run_key(base.with_overrides({"simulation.threads": 7})) == key
    assert run_key(base.with_overrides({"simulation.checkpoint_every": 3})) == key
    assert run_key(base.with_overrides({"roof.pitch_deg": 41})) != key
    assert run_key(base.with_overrides({"simulation.seed": 1})) != key
    # "auto" and the value it resolves to are the same run
    assert run_key(base.resolved()) == key


@pytest.mark.parametrize(
    ("sweep", "csv", "message"),
    [
        ("grd = 1\n", None, "sweep.toml: unknown key 'grd' (allowed: base, set"),
        ("[grid]\n", None, "sweep.toml: [grid] is empty"),
        (
            '[grid]\n"roof.pitch_deg" = 30\n',
            None,
            "sweep.toml: grid 'roof.pitch_deg' = 30: expected a non-empty list",
        ),
        (
            '[grid]\n"roof.pich_deg" = [30]\n',
            None,
            "sweep.toml: [grid]: unknown key 'roof.pich_deg'; did you mean",
        ),
        (
            '[grid]\n"roof.pitch_deg" = [30, 95]\n',
            None,
            "sweep.toml: grid roof.pitch_deg=95: roof.pitch_deg = 95",
        ),
        (
            '[grid]\n"roof.pitch_deg" = [30, 30]\n',
            None,
            "sweep.toml: grid roof.pitch_deg=30: same scenario as sweep.toml: grid",
        ),
        (
            'table = "runs.csv"\n[grid]\n"roof.pitch_deg" = [30]\n',
            "roof.pitch_deg\n1\n",
            "sweep.toml: has both [grid] and table",
        ),
        ("", None, "sweep.toml: needs a [grid] of values or table"),
        (
            'base = "nope.toml"\n[grid]\n"roof.pitch_deg" = [30]\n',
            None,
            "sweep.toml: base = 'nope.toml': scenario file not found",
        ),
        (
            'table = "gone.csv"\n',
            None,
            "sweep.toml: table = 'gone.csv': file not found",
        ),
        (
            'table = "runs.csv"\n',
            "roof.pitch_deg,roof.material\n30,metal\n35,tin\n",
            "runs.csv line 3: roof.material = 'tin'",
        ),
        (
            'table = "runs.csv"\n',
            "roof.pitch_deg\n30\nsteep\n",
            "runs.csv line 3: roof.pitch_deg = 'steep'",
        ),
        (
            'table = "runs.csv"\n',
            "roof.pitch_deg,roof.length\n30\n",
            "runs.csv line 2: 1 cells for 2 keys",
        ),
        ('table = "runs.csv"\n', "roof.pitch_deg\n", "runs.csv: no runs"),
        ('table = "runs.csv"\n', "roofpitch\n30\n", "runs.csv line 1: override key"),
    ],
)
def test_bad_sweep_files_are_one_line_errors(tmp_path, sweep, csv, message):
    if csv is not None:
        write(tmp_path, csv, "runs.csv")
    with pytest.raises(SweepError) as err:
        load_sweep(write(tmp_path, sweep))
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(message), text


def test_results_table_types_and_nulls(tmp_path):
    rows = [
        {
            "run": "a",
            "status": "ok",
            "error": "",
            "wall_time_s": 1.0,
            "roof.pitch_deg": 30,
            "throw_max_m": 1.5,
            "landings": 3,
        },
        {
            "run": "b",
            "status": "failed",
            "error": "boom",
            "wall_time_s": None,
            "roof.pitch_deg": 35.5,
        },
    ]
    path = write_results(tmp_path / "results.parquet", rows, ["roof.pitch_deg"])
    back = read_results(path)
    assert [r["run"] for r in back] == ["a", "b"]
    assert back[1]["roof.pitch_deg"] == 35.5 and back[0]["roof.pitch_deg"] == 30.0
    assert back[1]["throw_max_m"] is None and back[0]["landings"] == 3
    assert list(back[0])[:5] == [
        "run",
        "status",
        "error",
        "wall_time_s",
        "roof.pitch_deg",
    ]


def test_sweep_plot_draws_weather_panel_when_air_varies(tmp_path):
    from snowslide.sweep.plot import sweep_plot

    rows = [
        {
            "run": f"r{k}",
            "status": "ok",
            "error": "",
            "wall_time_s": 1.0,
            "roof.pitch_deg": p,
            "roof.material": m,
            "weather.air_c": air,
            "throw_p95_m": 1.0 + 0.01 * p,
            "throw_max_m": 1.2 + 0.01 * p,
            "released_mass_kg": 2.0 * air,
        }
        for k, (p, m, air) in enumerate(
            [(30, "metal", 1.0), (40, "metal", 2.0), (30, "pvc", 3.0), (40, "pvc", 4.0)]
        )
    ]
    swept = ["roof.pitch_deg", "roof.material", "weather.air_c"]
    write_results(tmp_path / "results.parquet", rows, swept)
    path = sweep_plot(tmp_path)
    from PIL import Image

    with Image.open(path) as im:
        wide = im.size
    write_results(
        tmp_path / "results.parquet",
        [{k: v for k, v in r.items() if k != "weather.air_c"} for r in rows],
        swept[:2],
    )
    with Image.open(sweep_plot(tmp_path)) as im:
        narrow = im.size
    assert wide[0] > 1.8 * narrow[0]  # two panels against one
    with pytest.raises(SweepError, match="--x 'roof.width': not a column"):
        sweep_plot(tmp_path, x="roof.width")


def test_runs_that_use_no_mesh_keep_their_hash():
    """A sweep's finished runs are found by hash: keys added later at values
    that change nothing (mesh roofs, guards, frame formats, the roof's
    restraints, sleeping snow off) must leave the hash as it was. These were
    computed at the laws' revision 5 (physics.REVISION: drained water's heat
    leaves the slabs that held it; a change of the laws, so runs made before
    it are run again), with the default snow at
    the night's -4 C and the default scene the gable house. A house under the roof
    (roof.walls) changes where the snow lands, so it changes the hash; the
    roof without one keeps the hash it had."""
    from snowslide.config import Scenario
    from snowslide.sweep.spec import run_key

    bare = {"roof.walls": False}
    assert run_key(Scenario().with_overrides(bare)) == "1669d56018704c1e"
    shed = Path(__file__).resolve().parents[2] / "scenarios" / "shed.toml"
    old_default = Scenario.from_toml(shed).with_overrides(
        {**bare, "roof.cold_eave": 0.65}
    )
    assert run_key(old_default) == "d8ec306d90d27d1d"
    assert run_key(Scenario()) == "072d6b0e0717edaa"
    assert run_key(Scenario.default()) == "18bce8fc127d4957"
    mesh = Scenario().with_overrides({"snowpack.depth": 0.2})
    assert run_key(mesh) != run_key(Scenario())
    # sleeping snow changes the run (not bit for bit); its thresholds count
    # only with it on
    asleep = Scenario().with_overrides({"simulation.sleep": True})
    assert run_key(asleep) != run_key(Scenario())
    tighter = asleep.with_overrides({"simulation.sleep_force": 0.001})
    assert run_key(tighter) != run_key(asleep)
    loose = {"simulation.sleep_force": 0.001}
    assert run_key(Scenario().with_overrides(loose)) == run_key(Scenario())
