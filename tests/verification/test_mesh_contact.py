"""Contact with a triangle-mesh roof behaves as the plane it is (DESIGN §11).

One flat surface made of many triangles must be one plane to the snow: the
same slide, the same Coulomb threshold, the stick spring kept across its
internal edges. Where surfaces meet, a valley pushes once from each side and
a ridge once in all (no double push), and a particle slides over a convex
kink without a snag (energy conserved).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import Delaunay

from snowslide.config import Scenario
from snowslide.constants import GRAVITY
from snowslide.scene.custom import custom_scene
from snowslide.scene.mesh import roof_from_arrays
from snowslide.scene.meshscene import with_mesh_roof
from snowslide.simulate import Engine

PITCH = 30.0
R = 0.05
DT = 2.0e-4


def slope_scenario(mu_s: float, mu_k: float | None = None) -> Scenario:
    """A 30-degree shed, 3 x 3 m, dry friction only (no adhesion, no weather)."""
    return Scenario().with_overrides(
        {
            "roof.pitch_deg": PITCH,
            "roof.length": 3.0,
            "roof.width": 3.0,
            "roof.mu_static": mu_s,
            "roof.mu_kinetic": mu_s if mu_k is None else mu_k,
            "roof.adhesion": 0.0,
            "snowpack.radius": R,
        }
    )


def block_on_face(scenario: Scenario, nx=4, ny=4, nz=2):
    """A bonded cubic block resting on face 0, centred, 1.2 m up the slope."""
    sc = scenario.resolved()
    from snowslide.scene.roof import build_roof

    geo = build_roof(sc.roof)
    a, s, h = np.meshgrid(
        np.arange(nx) * 2 * R, np.arange(ny) * 2 * R, np.arange(nz) * 2 * R,
        indexing="ij",
    )  # fmt: skip
    local = np.stack([a.ravel(), s.ravel(), h.ravel()], axis=1)
    local += [1.5 - (nx - 1) * R, 1.2, R]
    return custom_scene(sc, geo.world(0, local))


def random_triangulation(scenario: Scenario, n_triangles: int, seed: int = 1):
    """Face 0 of the scenario's shed as ``n_triangles`` random triangles
    (a Delaunay triangulation of the corners and n/2 - 1 random points)."""
    from snowslide.scene.roof import build_roof

    geo = build_roof(scenario.resolved().roof)
    rng = np.random.default_rng(seed)
    w, length = float(geo.width[0]), float(geo.length[0])
    corners = np.array([[0, 0], [w, 0], [w, length], [0, length]], dtype=float)
    inner = rng.uniform([0, 0], [w, length], size=(n_triangles // 2 - 1, 2))
    ab = np.vstack([corners, inner])
    tri = Delaunay(ab).simplices
    assert len(tri) == n_triangles  # 2 k + 2 for k inner points in a convex hull
    v = geo.world(0, np.column_stack([ab, np.zeros(len(ab))]))
    return roof_from_arrays(v, tri, source=f"{n_triangles} random triangles")


def com_after(model, state, seconds: float) -> np.ndarray:
    eng = Engine(model, state, DT)
    x0 = state.x.mean(axis=0).copy()
    assert eng.advance(round(seconds / DT)) == 0
    return state.x.mean(axis=0) - x0


@pytest.mark.parametrize("n_triangles", [2, 200, 2000])
def test_a_block_slides_on_many_triangles_as_on_the_plane(n_triangles):
    """Distance slid in 1 s within 1 % of the built-in face's (the issue's
    tolerance); the block crosses hundreds of internal edges on the finer
    meshes, where a reset stick spring or a second push would show."""
    sc = slope_scenario(0.3, 0.25)  # tan 30 = 0.577: it slides
    plane = block_on_face(sc)
    ref = com_after(plane.model, plane.state, 1.0)
    mesh = block_on_face(sc)
    model = with_mesh_roof(mesh.model, random_triangulation(sc, n_triangles))
    assert model.roof.n_faces == 1  # one flat surface
    got = com_after(model, mesh.state, 1.0)
    slid = np.linalg.norm(ref)
    # closed form for a rigid block: a = g (sin - mu_k cos) -> 1/2 a t^2
    th = math.radians(PITCH)
    expect = 0.5 * GRAVITY * (math.sin(th) - 0.25 * math.cos(th))
    assert slid == pytest.approx(expect, rel=0.05)  # start-up of the springs
    assert np.linalg.norm(got - ref) <= 0.01 * slid


@pytest.mark.parametrize("n_triangles", [2, 200])
@pytest.mark.parametrize(("margin", "slides"), [(1.03, False), (0.97, True)])
def test_the_coulomb_threshold_is_the_planes(n_triangles, margin, slides):
    """A block holds with mu_s 3 % above tan(pitch) and slides 3 % below, on
    the plane and on its triangles alike (3 %: well outside the stick
    spring's start-up creep, well inside any engineering use). mu_k = mu_s:
    the block starts a radius above the roof, so its first steps slip before
    the normal force builds; with equal coefficients it stops again."""
    mu = margin * math.tan(math.radians(PITCH))
    sc = slope_scenario(mu, mu)
    moved = []
    for mesh in (False, True):
        scene = block_on_face(sc)
        model = scene.model
        if mesh:
            model = with_mesh_roof(model, random_triangulation(sc, n_triangles))
        eng = Engine(model, scene.state, DT)
        assert eng.advance(round(0.3 / DT)) == 0  # the start-up slip (~6 mm)
        x0 = scene.state.x.mean(axis=0).copy()
        assert eng.advance(round(0.3 / DT)) == 0
        moved.append(float(np.linalg.norm(scene.state.x.mean(axis=0) - x0)))
    # sliding at 0.97: a = 0.03 g sin(30) gives >= 2 cm in [0.3, 0.6] s;
    # holding, the stuck block creeps by the stick springs' rounding only
    for d in moved:
        assert (d > 1e-3) == slides, moved
        assert slides or d < 1e-5, moved
    assert moved[0] == pytest.approx(moved[1], rel=1e-6, abs=1e-9)


def one_particle(roof_vertices, triangles, x, mu=2.0, v=(0.0, 0.0, 0.0)):
    """One unbonded particle at x over a roof made of the given triangles."""
    sc = slope_scenario(mu).with_overrides(
        {"roof.mu_kinetic": mu, "roof.damping_ratio": 0.7}
    )
    scene = custom_scene(sc, [x], v=[v], bonded=False)
    roof = roof_from_arrays(roof_vertices, triangles)
    return with_mesh_roof(scene.model, roof), scene.state


def rest_overlap(model, state, seconds=1.0):
    eng = Engine(model, state, DT)
    assert eng.advance(round(seconds / DT)) == 0
    assert np.abs(state.v).max() < 1e-4  # at rest
    return state


@pytest.mark.parametrize("half_angle", [30.0, 45.0])
def test_a_valley_pushes_once_from_each_side(half_angle):
    """A particle in a V valley rests with overlap m g / (2 k cos a) on each
    side: both sides push, each once (an edge point counted again would
    halve it; a side missed would double it)."""
    a = math.radians(half_angle)
    c, s = math.cos(a), math.sin(a)
    # two planes rising at +-a from the valley line (along x) at z = 3
    v = [(-1, 0, 3), (1, 0, 3), (1, c, 3 + s), (-1, c, 3 + s), (1, -c, 3 + s),
         (-1, -c, 3 + s)]  # fmt: skip
    tri = [(0, 1, 2), (0, 2, 3), (1, 0, 5), (1, 5, 4)]
    # frictionless: with friction the share of each side depends on history
    model, state = one_particle(v, tri, (0.0, 0.0, 3.0 + R / c + 0.002), mu=0.0)
    assert model.roof.n_faces == 2
    state = rest_overlap(model, state)
    height = state.x[0, 2] - 3.0
    overlap = R - height * c  # each plane is at distance height * cos(a)
    k, m = model.roof_law.k, model.mass[0]
    assert overlap == pytest.approx(m * GRAVITY / (2 * k * c), rel=1e-3)


@pytest.mark.parametrize("half_angle", [10.0, 30.0])
def test_a_ridge_pushes_once(half_angle):
    """A particle balanced on a ridge line (both sides' nearest point is the
    shared edge) rests with overlap m g / k: one push, not two."""
    a = math.radians(half_angle)
    c, s = math.cos(a), math.sin(a)
    v = [(-1, 0, 3), (1, 0, 3), (1, c, 3 - s), (-1, c, 3 - s), (1, -c, 3 - s),
         (-1, -c, 3 - s)]  # fmt: skip
    tri = [(0, 2, 1), (0, 3, 2), (1, 5, 0), (1, 4, 5)]
    model, state = one_particle(v, tri, (0.0, 0.0, 3.0 + R + 0.001), mu=0.0)
    assert model.roof.n_faces == 2
    state = rest_overlap(model, state)
    overlap = R - (state.x[0, 2] - 3.0)
    k, m = model.roof_law.k, model.mass[0]
    assert abs(state.x[0, 1]) < 1e-9  # balanced: nothing pushed it sideways
    assert overlap == pytest.approx(m * GRAVITY / k, rel=1e-3)


def test_no_snag_sliding_over_a_convex_kink():
    """A frictionless particle slides from a 10-degree plane onto a 25-degree
    one below it: its energy is the same after the kink as before (within
    0.5 %: the penalty spring's elastic energy and its dashpot's loss as the
    overlap changes, both ~ m g delta), and it never stops or jumps."""
    t1, t2 = math.radians(10.0), math.radians(25.0)
    # upper plane from y = -1.5 down to the kink at y = 0, z = 3, then steeper
    kink = np.array([0.0, 0.0, 3.0])
    p_top = kink + [0, -1.5 * math.cos(t1), 1.5 * math.sin(t1)]
    p_low = kink + [0, 1.5 * math.cos(t2), -1.5 * math.sin(t2)]
    v = [(-1, *p_top[1:]), (1, *p_top[1:]), (1, *kink[1:]), (-1, *kink[1:]),
         (1, *p_low[1:]), (-1, *p_low[1:])]  # fmt: skip
    tri = [(0, 3, 2), (0, 2, 1), (3, 5, 4), (3, 4, 2)]
    start = p_top + 0.8 * (kink - p_top) + [0, R * math.sin(t1), R * math.cos(t1)]
    model, state = one_particle(v, tri, tuple(start), mu=0.0)
    assert model.roof.n_faces == 2
    eng = Engine(model, state, DT)
    m = model.mass[0]

    def energy():
        return 0.5 * m * float(state.v[0] @ state.v[0]) + m * GRAVITY * state.x[0, 2]

    e0 = energy()
    speeds, heights = [], []
    for _ in range(100):  # 1 s
        assert eng.advance(50) == 0
        speeds.append(float(np.linalg.norm(state.v[0])))
        heights.append(state.x[0, 2])
    assert state.x[0, 1] > 0.2  # it went over the kink
    assert np.all(np.diff(speeds) > -1e-3)  # downhill and frictionless: no snag
    assert energy() == pytest.approx(e0, rel=5e-3, abs=m * GRAVITY * 5e-3)


def test_the_built_in_gable_as_a_mesh_gives_the_same_run():
    """The built-in gable and the same two faces as a four-triangle mesh
    (scene.mesh.roof_from_geometry) move a pack that slides toward the eave
    the same to 1e-9 m in 0.4 s: on a face the mesh contact uses the face's
    own normal and |(p - q) . n|, so only the rounding of a different origin
    point differs."""
    from snowslide.scene.build import build_scene
    from snowslide.scene.mesh.roof import roof_from_geometry

    sc = Scenario().with_overrides(
        {"roof.shape": "gable", "roof.walls": False, "snowpack.nx": 8, "snowpack.ny": 6,
         "snowpack.nz": 2, "roof.adhesion": 0.0, "snowpack.eave_gap": 0.2}
    )  # fmt: skip
    runs = []
    for mesh in (False, True):
        scene = build_scene(sc)
        model = scene.model
        if mesh:
            model = with_mesh_roof(model, roof_from_geometry(model.roof))
            assert model.roof.is_mesh and model.roof.n_faces == 2
        eng = Engine(model, scene.state, 1.0e-4)
        assert eng.advance(4000) == 0
        assert (scene.state.roof_face >= 0).sum() > 10  # on the roof
        runs.append((scene.state.x.copy(), int(scene.state.intact.sum())))
    (xa, bonds_a), (xb, bonds_b) = runs
    assert bonds_a == bonds_b
    assert np.abs(xa - xb).max() < 1e-9
