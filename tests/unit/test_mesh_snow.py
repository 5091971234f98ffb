"""S1 on mesh roofs: snow laid on roof facets (DESIGN §6, §11).

Checks are independent of the laying code: the compiled triangle law for
distances, a direct plane solve for "under a roof", a KD-tree for overlaps.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from snowslide.config import Scenario, ScenarioError
from snowslide.config.lattice import lattice_steps, pack_extent
from snowslide.physics.triangle import closest_on_triangle
from snowslide.scene.mesh import lay_snow, load_roof_mesh, roof_from_arrays
from snowslide.scene.mesh.roof import roof_from_geometry
from snowslide.scene.roof import build_roof
from snowslide.scene.snowpack import lattice_local

EXAMPLES = Path(__file__).parents[2] / "scenarios" / "meshes"
R = 0.1  # [m] coarse particles keep these tests fast
JITTER = 0.02


def gable(pitch=35.0, width=6.0, length=4.0, eave=3.0):
    c, s = math.cos(math.radians(pitch)), math.sin(math.radians(pitch))
    w, ry, rz = width / 2, -length * c, eave + length * s
    v = [(-w, 0, eave), (w, 0, eave), (w, ry, rz), (-w, ry, rz),
         (-w, 2 * ry, eave), (w, 2 * ry, eave)]  # fmt: skip
    return roof_from_arrays(v, [(0, 1, 2), (0, 2, 3), (3, 2, 5), (3, 5, 4)])


def min_distance_to(x, roof, tris) -> np.ndarray:
    """Distance of each centre to the nearest of the given triangles (law)."""
    best = np.full(len(x), np.inf)
    for t in tris:
        a, b, c = roof.vertices[roof.triangles[t]]
        for i, p in enumerate(x):
            best[i] = min(best[i], closest_on_triangle(*p, *a, *b, *c).d2)
    return np.sqrt(best)


def under_some_triangle(x, roof, skip_facet) -> np.ndarray:
    """Whether a triangle (not of the centre's own facet) lies straight above it."""
    hit = np.zeros(len(x), dtype=bool)
    for t, (ia, ib, ic) in enumerate(roof.triangles):
        a, b, c = roof.vertices[[ia, ib, ic]]
        m = np.array([[b[0] - a[0], c[0] - a[0]], [b[1] - a[1], c[1] - a[1]]])
        if abs(np.linalg.det(m)) < 1e-12:
            continue  # vertical: covers nothing
        uv = np.linalg.solve(m, (x[:, :2] - a[:2]).T).T
        inside = (uv >= 0).all(axis=1) & (uv.sum(axis=1) <= 1)
        z = a[2] + uv[:, 0] * (b[2] - a[2]) + uv[:, 1] * (c[2] - a[2])
        hit |= inside & (z > x[:, 2]) & (skip_facet != roof.tri_facet[t])
    return hit


@pytest.fixture(scope="module", params=["gable_dormer", "standing_seam", "porch"])
def laid(request):
    roof = load_roof_mesh(EXAMPLES / f"{request.param}.obj")
    snow = lay_snow(roof, 0.45, R, jitter=JITTER, rng=np.random.default_rng(1))
    return request.param, roof, snow


def test_examples_start_without_overlaps(laid):
    _, _, snow = laid
    d, _ = cKDTree(snow.x).query(snow.x, k=2)
    # a jittered lattice's own closest pair: each centre moves <= jitter r per axis
    assert d[:, 1].min() >= 2 * R * (1 - math.sqrt(3) * JITTER) - 1e-12


def test_examples_nothing_under_a_roof_or_in_a_wall(laid):
    name, roof, snow = laid
    assert roof.facet_is_roof[snow.facet].all()  # no snow laid on a wall
    assert not under_some_triangle(snow.x, roof, snow.facet).any()
    h = np.einsum(
        "ij,ij->i", snow.x - roof.facet_point[snow.facet], roof.facet_normal[snow.facet]
    )
    assert h.min() >= R * (1 - 1e-9)  # at least r off its own facet (round-off)
    walls = np.flatnonzero(~roof.facet_is_roof[roof.tri_facet])
    sub = snow.x[:: max(1, snow.n // 1500)]  # a sample keeps the law loop short
    assert min_distance_to(sub, roof, walls).min() >= R * (1 - 1e-9)
    for f in roof.roof_facets:
        assert (snow.facet == f).sum() > 0, f"{name}: facet {f} got no snow"


def test_examples_fields_in_range(laid):
    _, _, snow = laid
    for u in (snow.u_across, snow.u_slope, snow.u_depth):
        assert u.min() >= 0.0 and u.max() <= 1.0
    assert snow.free_distance.min() >= R - 1e-9  # outer centres sit r inside
    dz = 2 * math.sqrt(2 / 3) * R
    # deepest: a bottom centre (h = r) below the top of the highest layer
    assert snow.free_distance.max() <= R + dz * (snow.layers - 1) + 1e-9
    assert snow.layers == math.floor((0.45 - 2 * R) / (2 * math.sqrt(2 / 3) * R)) + 1


def test_porch_gets_no_snow_under_the_main_overhang():
    roof = load_roof_mesh(EXAMPLES / "porch.obj")
    snow = lay_snow(roof, 0.3, R, rng=np.random.default_rng(0), overhang={"porch": 0.3})
    porch = snow.group == roof.groups.index("porch")
    assert porch.sum() > 0
    assert snow.x[porch, 1].min() > 3.9  # the main eave at y = 3.9 shelters it
    assert snow.x[porch, 1].max() > 6.0  # the 0.3 m overhang past the porch eave
    assert snow.x[~porch, 1].max() < 3.9 + 0.1 + R  # main eave: no overhang asked


def test_gable_fields_measured_per_facet():
    """On a rectangle the chords are the whole facet: the fields are exact."""
    roof = gable()
    snow = lay_snow(roof, 0.5, R, jitter=0.0, rng=np.random.default_rng(0))
    assert set(snow.facet) == {0, 1}
    for f in (0, 1):
        on = snow.facet == f
        eave = roof.facet_eave_edges[f]
        rel = snow.local[on]
        # this facet's own eave is u_slope = 0 and its ridge 1, 4 m up the slope
        s_eave = (eave[0, 0] - roof.facet_point[f]) @ -roof.facet_downslope[f]
        assert np.allclose(snow.u_slope[on], (rel[:, 1] - s_eave) / 4.0, atol=1e-9)
        a_side = ((eave[0] - roof.facet_point[f]) @ roof.facet_across[f]).min()
        assert np.allclose(snow.u_across[on], (rel[:, 0] - a_side) / 6.0, atol=1e-9)
        layer = np.rint((rel[:, 2] - R) / (2 * math.sqrt(2 / 3) * R))
        assert np.allclose(snow.u_depth[on], layer / (snow.layers - 1))


def _top_row_middle(snow):
    """Bottom-layer centres of the row nearest the ridge, middle of the width."""
    bottom = snow.local[:, 2] < 1.5 * R
    top_row = snow.u_slope >= snow.u_slope[bottom].max() - 0.01
    return bottom & top_row & (np.abs(snow.u_across - 0.5) < 0.2)


def test_gable_ridge_is_no_free_surface_but_a_shed_ridge_is():
    depth = 0.8  # deep: the top is farther than the ridge from the bottom row
    roof = gable()
    snow = lay_snow(roof, depth, R, jitter=0.0, rng=np.random.default_rng(0))
    top = R + 2 * math.sqrt(2 / 3) * R * (snow.layers - 1) + R
    sel = _top_row_middle(snow)
    assert sel.sum() > 0
    assert np.allclose(snow.free_distance[sel], top - R)  # the seam is not free
    shed = roof_from_arrays(roof.vertices[:4], [(0, 1, 2), (0, 2, 3)])
    one = lay_snow(shed, depth, R, jitter=0.0, rng=np.random.default_rng(0))
    sel = _top_row_middle(one)
    ridge_gap = 4.0 * (1.0 - one.u_slope[sel])  # in-plane distance to the ridge
    assert (ridge_gap < top - R).all()
    assert np.allclose(one.free_distance[sel], ridge_gap)  # the open ridge is


@pytest.mark.parametrize("lattice", ["hcp", "cubic"])
def test_count_matches_area_depth_over_volume(lattice):
    width, length, depth = 8.0, 5.0, 0.55
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    v = [(0, 0, 3), (width, 0, 3), (width, -length * c, 3 + length * s),
         (0, -length * c, 3 + length * s)]  # fmt: skip
    roof = roof_from_arrays(v, [(0, 1, 2), (0, 2, 3)])
    snow = lay_snow(roof, depth, R, lattice=lattice, rng=np.random.default_rng(0))
    pack = Scenario().with_overrides(
        {"snowpack.lattice": lattice, "snowpack.radius": R}
    )
    dy, dz, vol = lattice_steps(pack.snowpack.lattice, pack.snowpack.radius)
    fl = lambda x: math.floor(x + 1e-9)  # noqa: E731  a row that fits exactly counts
    nz = fl((depth - 2 * R) / dz) + 1
    ny = fl((length - 2 * R - (R / math.sqrt(3) if lattice == "hcp" else 0)) / dy) + 1
    nx = fl((width - (R if lattice == "hcp" else 0)) / (2 * R))
    assert snow.n == nx * ny * nz  # the whole block fits a rectangle
    model = width * length * depth / vol
    # stated tolerance: the layers' quantisation (<= 2 r of the depth) and the
    # margins and last row/column (<= 4 r around the perimeter) are empty
    tol = 2 * R / depth + 4 * R * (width + length) / (width * length)
    assert abs(snow.n - model) <= tol * model
    assert snow.n <= model  # quantisation only ever loses snow


@pytest.mark.parametrize("lattice", ["hcp", "cubic"])
def test_shed_mesh_gives_the_built_in_pack(lattice):
    """The built-in shed as a mesh lays the built-in positions (to round-off)."""
    r, nx, ny, nz, gap = 0.03, 20, 12, 4, -0.4
    base = Scenario().with_overrides(
        {"snowpack.lattice": lattice, "snowpack.nx": nx, "snowpack.ny": ny,
         "snowpack.nz": nz, "snowpack.radius": r, "snowpack.eave_gap": gap}
    )  # fmt: skip
    dy, dz, _ = lattice_steps(base.snowpack.lattice, base.snowpack.radius)
    p = base.snowpack
    along, across = pack_extent(p.lattice, p.radius, p.nx, p.ny, p.nz)
    # a roof the block just fits: half a column, half a row, half a layer spare
    width, length = across + r, gap + along + 0.5 * dy
    sc = base.with_overrides(
        {"roof.width": width, "roof.length": length, "roof.walls": False}
    ).resolved()  # the roof alone: a 1 m roof leaves no room for a house
    geo = build_roof(sc.roof)
    local = lattice_local(sc.snowpack, np.random.default_rng(7))
    face = np.column_stack(
        [local[:, 0] + 0.5 * (width - across), local[:, 1] + gap, local[:, 2]]
    )
    built_in = geo.world(0, face)  # what build_scene does
    snow = lay_snow(
        roof_from_geometry(geo), 2 * r + dz * (nz - 1) + 0.5 * dz, r, lattice=lattice,
        jitter=sc.snowpack.jitter, rng=np.random.default_rng(7), overhang=-gap,
    )  # fmt: skip
    assert snow.n == len(built_in)
    assert np.abs(snow.x - built_in).max() < 1e-12  # same draws, same formulas


def test_built_in_gable_as_a_mesh():
    walls = {"roof.walls": False}  # the roof's faces alone
    sc = Scenario().with_overrides({"roof.shape": "gable", **walls}).resolved()
    roof = roof_from_geometry(build_roof(sc.roof))
    assert roof.n_facets == 2 and roof.facet_is_roof.all()
    assert len(roof.vertices) == 6  # the shared ridge is welded


def test_negative_overhang_leaves_a_gap_at_the_eave():
    roof = gable()
    snow = lay_snow(roof, 0.3, R, rng=np.random.default_rng(0), overhang=-0.5)
    for f in (0, 1):
        eave = roof.facet_eave_edges[f][0]
        d = (snow.x[snow.facet == f] - eave[0]) @ -roof.facet_downslope[f]
        assert d.min() >= 0.5 + R * (1 - JITTER) - 1e-9  # gap + r, jitter aside


def test_bad_arguments_are_one_line_errors():
    roof = gable()
    for kw, key in (
        ({"depth": 0.1}, "snowpack.depth"),
        ({"radius": -1.0}, "snowpack.radius"),
        ({"lattice": "fcc"}, "snowpack.lattice"),
        ({"jitter": 0.5}, "snowpack.jitter"),
        ({"overhang": {"porch": 0.2}}, "overhang for surface 'porch'"),
    ):
        args = {"depth": 0.5, "radius": R} | kw
        with pytest.raises(ScenarioError) as info:
            lay_snow(roof, **args)
        assert key in str(info.value) and "\n" not in str(info.value)


def test_a_mesh_in_the_wrong_unit_is_refused_before_laying():
    """A house modelled in millimetres read as metres: 1e12 particles."""
    roof = roof_from_arrays(gable().vertices * 1000.0, gable().triangles)
    with pytest.raises(ScenarioError, match="check roof.mesh_scale"):
        lay_snow(roof, 0.3, 0.04)


def test_a_chimney_through_an_uncut_roof_keeps_snow_out():
    """Artist meshes stick parts through faces without cutting them."""
    import trimesh

    roof = gable()
    chimney = trimesh.creation.box(extents=(0.8, 0.8, 3.0))
    chimney.apply_translation((0.5, -1.5, 5.0))  # through the first face
    v = np.concatenate([roof.vertices, chimney.vertices])
    t = np.concatenate([roof.triangles, chimney.faces + len(roof.vertices)])
    groups = np.array([0] * len(roof.triangles) + [1] * len(chimney.faces), np.int32)
    mesh = roof_from_arrays(v, t, ("roof", "chimney"), groups)
    snow = lay_snow(mesh, 0.4, R, rng=np.random.default_rng(2))
    lo, hi = chimney.bounds
    gap = np.linalg.norm(np.maximum(np.maximum(lo - snow.x, snow.x - hi), 0.0), axis=1)
    assert gap.min() >= R * (1 - 1e-9)  # none in the chimney or within r of it
    assert (snow.group == 1).sum() > 0 and (snow.group == 0).sum() > 0


def test_ridge_seam_fills_the_wedge_symmetrically():
    """The layers reach the vertical plane through the ridge from both sides."""
    roof = gable()
    snow = lay_snow(roof, 1.0, R, jitter=0.0, rng=np.random.default_rng(0))
    ridge_y = roof.vertices[2, 1]
    assert (snow.facet == 0).sum() == (snow.facet == 1).sum()  # mirror images
    top = snow.u_depth == 1.0
    for f in (0, 1):
        gap = np.abs(snow.x[top & (snow.facet == f), 1] - ridge_y)
        # r off the bisector, at most one lattice step more; parallel layers
        # alone would stop h sin(35 deg) = 0.43 m short of it
        assert R * (1 - 1e-9) <= gap.min() <= 3 * R
    pairs = cKDTree(snow.x).query_pairs(2 * R * (1 - 1e-9), output_type="ndarray")
    across = snow.facet[pairs]
    assert (across[:, 0] == across[:, 1]).all()  # no two facets' centres overlap
