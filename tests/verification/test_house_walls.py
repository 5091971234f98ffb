"""The built-in house's walls stop the snow (DESIGN §6): a particle thrown at
a wall stops at it, within the penalty's overlap, and falls down beside it
with no more friction than Coulomb's allows; a pack that slides off lands in
front of the house and never inside it."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from snowslide.config import Scenario
from snowslide.config.materials import WALL
from snowslide.constants import GRAVITY
from snowslide.io import frame_paths, load_frame
from snowslide.io.geometry import load_geometry
from snowslide.scene.custom import custom_scene
from snowslide.simulate import Engine, run

R = 0.05
OVERHANG = 0.5
HOUSE = {
    "roof.length": 3.0, "roof.width": 3.0, "roof.eave_height": 3.0,
    "roof.overhang": OVERHANG, "roof.adhesion": 0.0, "snowpack.radius": R,
}  # fmt: skip


def _thrown(speed: float, z0: float = 1.5, dt: float = 2.5e-5, t_end: float = 1.0):
    """One loose particle 0.3 m in front of the main eave's wall, ``z0`` [m]
    up, thrown at it; its positions and velocities every step."""
    sc = Scenario().with_overrides(HOUSE)
    scene = custom_scene(sc, [[0.0, -OVERHANG + 0.3, z0]], v=[[0.0, -speed, 0.0]],
                         bonded=False)  # fmt: skip
    eng = Engine(scene.model, scene.state, dt)
    xs, vs = [], []
    for _ in range(int(t_end / dt)):
        eng.advance(1)
        xs.append(eng.state.x[0].copy())
        vs.append(eng.state.v[0].copy())
    return scene, np.array(xs), np.array(vs), dt


def _restitution(zeta: float) -> float:
    """Coefficient of restitution of a linear spring-dashpot whose force is
    cut off where it would pull: the free response d(t) = v/w_d e^(-zeta w
    t) sin(w_d t) leaves when k d + c d' = 0, i.e. at tan(w_d t) =
    -2 zeta sqrt(1 - zeta^2) / (1 - 2 zeta^2), at the speed d'(t) there."""
    root = math.sqrt(1.0 - zeta * zeta)
    phase = math.atan2(-2.0 * zeta * root, 1.0 - 2.0 * zeta * zeta) % math.pi
    return math.exp(-zeta / root * phase) * abs(
        math.cos(phase) - zeta / root * math.sin(phase)
    )


@pytest.mark.parametrize("speed", [1.0, 4.0])
def test_a_particle_thrown_at_the_wall_stops_there_and_falls_beside_it(speed):
    """The wall's plane y = -overhang holds the centre to within the penalty
    spring's overlap v sqrt(m / k) (the largest compression of an undamped
    spring; damping only shortens it) plus 10 % for the step, and it never
    enters the house. It leaves the wall at the restitution of the roof's
    spring-dashpot law, whose force is never attractive (closed form,
    :func:`_restitution`; 2 %: the contact's ~300 steps of 25 us give it to
    0.3 %), and ends on the ground in front of the wall."""
    scene, x, v, _ = _thrown(speed)
    m, k = float(scene.model.mass[0]), scene.model.roof_law.k
    overlap = speed * math.sqrt(m / k)
    wall_y = -OVERHANG
    assert x[:, 1].min() >= wall_y + R - 1.1 * overlap
    assert not scene.model.roof.inside_house(x).any()
    last = np.flatnonzero(x[:, 1] < wall_y + R)[-1]  # the last step in contact
    e = _restitution(scene.model.roof_law.zeta)
    assert v[last + 1, 1] == pytest.approx(e * speed, rel=0.02)
    assert x[-1, 2] < 2.0 * R and x[-1, 1] > wall_y  # on the ground, outside


def test_the_walls_friction_is_coulombs():
    """A particle that meets the wall falling fast (0.5 m/s at the wall, 4.9
    m/s down) slides down it through the whole impact: the friction's
    impulse is mu_k times the normal one, dv_z = mu_k dv_y once gravity's
    g t is taken out (5 %: the stick spring's first loading, before it slips)."""
    _, x, v, dt = _thrown(0.5, z0=2.5)
    touching = x[:, 1] < -OVERHANG + R  # the steps in contact
    first, last = np.flatnonzero(touching)[[0, -1]]
    before, after = v[first - 1], v[last + 1]
    assert before[2] < -4.0  # falling fast: it slides the whole contact
    t = (last + 2 - first) * dt
    dv_y = after[1] - before[1]
    dv_z = after[2] - before[2] + GRAVITY * t  # what friction did
    assert dv_z == pytest.approx(WALL["mu_k"] * dv_y, rel=0.05)


def test_snow_that_slides_off_lands_in_front_of_the_house(tmp_path):
    """A warm shed roof's wet pack slides off (release regime (a)) and lands:
    in every frame no centre is inside the house, and hazard's throw from
    the wall is its throw from the eave plus the overhang."""
    from snowslide.analysis.hazard import RoofInfo, hazard_figures

    sets = {
        **HOUSE, "roof.length": 2.0, "roof.width": 2.0, "roof.adhesion": "paper",
        "snowpack.nx": 8, "snowpack.ny": 16, "snowpack.nz": 3,
        "snowpack.eave_gap": 0.1, "weather.model": "constant", "weather.air_c": 2.0,
        "thermal.snow_initial_c": -0.3, "thermal.roof_u_value": 2.5,
        "thermal.inside_c": 20.0, "simulation.duration": 100.0,
        "simulation.threads": 1, "output.frame_interval": 0.05,
        "output.slow_frame_interval": 20.0,
    }  # fmt: skip
    out = tmp_path / "run"
    run(Scenario().with_overrides(sets), out=out, progress=False)
    roof = load_geometry(out)
    assert len(roof.wall_faces) == 4
    for path in frame_paths(out):
        assert not roof.inside_house(load_frame(path)["x"]).any(), path.name
    fig, _ = hazard_figures(out, RoofInfo.from_run(out))
    assert fig["landings"] > 0 and fig["wall_setback_m"] == OVERHANG
    for q in ("min", "p50", "p95", "max"):
        assert fig[f"throw_from_wall_{q}_m"] == pytest.approx(
            fig[f"throw_{q}_m"] + OVERHANG, abs=1e-9
        )
    json.dumps(fig)  # JSON as hazard.json writes it
