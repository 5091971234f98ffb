"""The example houses of scenarios/ (DESIGN §11) run end to end from the CLI.

Each runs tiny (coarse particles, two slow steps of its thaw), and must start
as the physics could hold it: all snow on the roof, on roof surfaces only,
nothing moving; its run folder holds the mesh for render and export. The
porch roof catches snow that falls on it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.io import frame_paths, load_frame, load_summary
from snowslide.io.geometry import load_geometry
from snowslide.scene.build import build_scene
from snowslide.scene.custom import custom_scene
from snowslide.scene.meshscene import with_mesh_roof
from snowslide.simulate import Engine

SCENARIOS = Path(__file__).parents[2] / "scenarios"
EXAMPLES = ("gable_dormer", "standing_seam", "porch")
# ~1,200-1,400 particles of 15 cm in one layer; 120 s of the thaw's slow clock
TINY = ("snowpack.radius=0.15", "snowpack.depth=0.3", "simulation.duration=120")


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_house_runs_from_the_cli(name, cli, tmp_path):
    out = tmp_path / name
    sets = [a for s in TINY for a in ("--set", s)]
    proc = cli("run", SCENARIOS / f"{name}.toml", "--out", out, "--quiet", *sets)
    assert proc.returncode == 0, proc.stderr
    summary = load_summary(out)
    assert summary["particles"] > 500
    assert summary["fraction_off_roof"] == 0.0  # frozen on at -1 C: it holds
    geo = load_geometry(out)
    assert geo.is_mesh and geo.face_is_roof.any() and not geo.face_is_roof.all()
    frames = frame_paths(out)
    first, last = load_frame(frames[0]), load_frame(frames[-1])
    assert first["on_roof"].all()  # nothing laid past an eave or under a roof
    assert np.abs(last["v"]).max() < 0.05  # [m/s] at rest on the slow clock
    assert np.abs(last["x"] - first["x"]).max() < 0.02  # settled, not slid
    if name == "standing_seam":  # its rail: one guard on each face, holding
        guards = summary["guards"]
        assert len(guards) == 2 and not any(g["failed"] for g in guards)


def test_the_porch_roof_catches_snow_falling_on_it():
    """A bonded lump dropped 0.5 m onto the porch's bitumen roof (15.6 deg,
    sliding angle 57 deg) comes to rest on it: the lower roof of a mesh is a
    roof like any other, found through the triangle grid."""
    sc = Scenario.from_toml(SCENARIOS / "porch.toml").with_overrides(
        {"snowpack.radius": 0.15, "snowpack.depth": 0.3}
    )
    house = build_scene(sc).model
    geo = house.roof
    porch = int(np.flatnonzero(geo.groups == "porch")[0])
    face = int(np.flatnonzero(geo.face_group == porch)[0])
    centre = geo.origin[face] + 0.5 * (
        geo.width[face] * geo.across[face] + geo.length[face] * geo.up[face]
    )
    r = 0.06
    grid = np.stack(np.meshgrid(*[np.arange(3)] * 3, indexing="ij"), -1).reshape(-1, 3)
    x = centre + np.array([0.0, 0.0, 0.5]) + 2 * r * (grid - 1.0)
    lump = custom_scene(Scenario().with_overrides({"snowpack.radius": r}), x)
    model = with_mesh_roof(lump.model, _roof_of(sc), surfaces=house.surfaces)
    eng = Engine(model, lump.state, 2e-4)
    assert eng.advance(15_000) == 0  # 3 s
    st = lump.state
    assert model.roof.covers(st.x).all()  # on a roof ...
    assert (st.roof_face[st.roof_face >= 0] == face).all()  # ... the porch's
    speed = np.linalg.norm(st.v, axis=1)
    # at rest there: the lump as a whole, and all but a loose grain or two
    # knocked off by the impact (they slide on, not roll: DESIGN §4)
    assert np.linalg.norm(st.v.mean(axis=0)) < 0.01
    assert np.mean(speed < 0.02) >= 0.9
    height = (st.x - geo.origin[face]) @ geo.normal[face]
    assert height.min() > 0.5 * r  # above its plane, not through it


def _roof_of(sc: Scenario):
    from snowslide.scene.meshscene import mesh_roof

    return mesh_roof(sc.resolved())
