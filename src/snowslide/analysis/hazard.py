"""Hazard figures of a run: where the snow lands, how hard, how much (DESIGN §12).

:func:`hazard_figures` reads a run's frames (any run: no frame field beyond
DESIGN §8's is needed) and computes the figures; ``snowslide hazard DIR``
writes them to ``DIR/hazard.json`` and draws ``DIR/hazard.png``
(:func:`snowslide.plots.hazard.write_hazard`).

Landings are :func:`snowslide.analysis.landing.first_contacts` (a fragment's first
frame with a particle off the roof and its centre below ``1.5 r``), refined
between frames: each touching particle's landing point and time are
interpolated linearly between the frame before and the frame of contact to
where its centre crossed ``1.5 r``, and the block's impact velocity is its
centre-of-mass velocity in the frame before plus gravity over the time to that
crossing (exact in free flight, where gravity is the only force). So a landing
is placed to within a few millimetres at the default 1/30 s frames, where the
frame of contact alone is up to ``v_y / 30`` (~0.15 m) past it.

Throw distance is the landing point's distance beyond the eave on its side of
the ridge (DESIGN §1: ``y`` for a shed roof, whose eave is at ``y = 0``); on a
mesh roof, beyond its nearest eave segment in plan, outward
(:mod:`snowslide.analysis.hazard_mesh`). Throw from the wall adds the distance
in plan from that eave to the wall under it (the house's overhang,
:func:`snowslide.roof.eaves.wall_setbacks`): where people walk and cars park.
The deposit is the snow of the last frame that has landed (members of landed
fragments, off the roof); its depth is the snow's own volume ``mass /
density`` (DESIGN §2: the packing volume of a particle) per area of ground.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.analysis.impacts import G, LandingPass, landings, weighted_quantile
from snowslide.io.geometry import load_geometry
from snowslide.roof.eaves import eaves as eave_lines
from snowslide.roof.eaves import wall_setbacks

BLOCK_MIN = 10  # particles in a block (as analysis.block_figures)
DEPOSIT_QUANTILES = (0.01, 0.99)  # deposit edges: 98 % of its mass between them
THROW_QUANTILE = 0.95  # throw_p95_m: 95 % of the landed mass lands nearer


@dataclass(frozen=True)
class RoofInfo:
    """What the hazard figures need of the roof (world frame, DESIGN §1).

    eaves        : ((y_eave [m], direction +1/-1 the face descends toward), ...)
    ridge_y      : y of the ridge line [m]
    width        : length of the eave line [m]
    eave_height  : z of the eave [m]
    pitch_deg    : tilt of the faces [deg]
    mu_kinetic   : snow-roof kinetic friction [-]
    outlines     : (5, 2) closed x-y outline of each face [m], for the plot
    geometry     : a mesh roof's RoofGeometry (None: a built-in roof)
    eave_lines   : a mesh roof's :class:`snowslide.roof.eaves.Eaves`; then
                   ``eaves`` is empty and distances are from these
                   (``eave_height``, ``pitch_deg``: of the main eave)
    walls        : (W, 2, 2) the foot of each wall in plan [m]
                   (RoofGeometry.wall_lines), for the plot
    setbacks     : per eave (of ``eaves``, or of ``eave_lines``), the
                   distance in plan from the eave in to the wall under it
                   [m], NaN where none stands (roof.eaves.wall_setbacks)
    """

    eaves: tuple[tuple[float, float], ...]
    ridge_y: float
    width: float
    eave_height: float
    pitch_deg: float
    mu_kinetic: float
    outlines: tuple[np.ndarray, ...] = ()
    geometry: Any = None
    eave_lines: Any = None
    setbacks: tuple[float, ...] = ()
    walls: Any = None

    @classmethod
    def from_run(cls, run_dir: str | Path) -> RoofInfo:
        """From the run's geometry (``geometry.npz``, io.geometry) and the
        roof friction of its resolved ``scenario.toml``."""
        roof = load_geometry(run_dir)
        if roof.is_mesh:
            from snowslide.analysis.hazard_mesh import mesh_roof_fields

            return cls(**mesh_roof_fields(run_dir, roof))
        eaves = [
            (float(roof.origin[f, 1]), 1.0 if roof.up[f, 1] < 0.0 else -1.0)
            for f in roof.roof_faces
        ]
        with open(Path(run_dir) / "scenario.toml", "rb") as fh:
            mu_kinetic = float(tomllib.load(fh)["roof"]["mu_kinetic"])
        return cls(
            eaves=tuple(eaves),
            ridge_y=float(roof.origin[0, 1] + roof.length[0] * roof.up[0, 1]),
            width=roof.eave_length,
            eave_height=roof.eave_height,
            pitch_deg=math.degrees(math.asin(float(roof.up[0, 2]))),
            mu_kinetic=mu_kinetic,
            outlines=tuple(roof.outlines()),
            setbacks=tuple(wall_setbacks(roof, eave_lines(roof)).tolist()),
            walls=roof.wall_lines(),
        )

    @property
    def is_mesh(self) -> bool:
        return self.eave_lines is not None

    def throw_xy(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Throw distance of plan points [m]: :meth:`throw` of ``y`` on a
        built-in roof; beyond the nearest eave segment, outward, on a mesh."""
        if not self.is_mesh:
            return self.throw(y)
        return self.eave_lines.throw(np.column_stack([x, y]))[0]

    def throw_from_wall_xy(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance of plan points beyond the wall under the eave their throw
        is measured from [m] (:meth:`throw_xy` plus that eave's setback);
        NaN where that eave has no wall under it."""
        if not self.setbacks:
            return np.full(np.shape(y), np.nan)
        back = np.asarray(self.setbacks, dtype=float)
        if self.is_mesh:
            throw, k = self.eave_lines.throw(np.column_stack([x, y]))
            return throw + back[k]
        return self.throw(y) + back[self._eave_of(y)]

    def throw(self, y: np.ndarray) -> np.ndarray:
        """Distance beyond the eave on the point's side of the ridge [m]."""
        y = np.asarray(y, dtype=float)
        k = self._eave_of(y)
        y_eave, direction = (np.array(v) for v in zip(*self.eaves, strict=True))
        return (y - y_eave[k]) * direction[k]

    def _eave_of(self, y: np.ndarray) -> np.ndarray:
        """Index into ``eaves`` of the eave on each point's side of the ridge
        (a built-in roof; the first eave's where no other's side holds it)."""
        y = np.asarray(y, dtype=float)
        k = np.zeros(y.shape, dtype=np.int64)
        for e, (_, direction) in enumerate(self.eaves[1:], start=1):
            k = np.where((y - self.ridge_y) * direction > 0.0, e, k)
        return k


def point_mass_reach(
    slope_length: float,
    pitch_deg: float,
    mu: float,
    eave_height: float,
    g: float = G,
) -> float:
    """Throw distance of a point mass: slides, then flies (NIED's calculator).

    From rest ``slope_length`` up the slope from the eave, it slides with
    Coulomb friction ``mu`` (acceleration ``g (sin t - mu cos t)``), leaves the
    eave along the slope with ``v0^2 = 2 a slope_length`` and flies without
    drag to the ground ``eave_height`` below. NIED's roof-snow throw
    calculator uses this model and advises ``mu = 0.08`` for new painted steel.

    slope_length : distance along the slope from the start to the eave [m]
    pitch_deg    : roof pitch [deg]
    mu           : kinetic friction [-]
    eave_height  : drop from the eave to the ground [m]
    Returns      : horizontal distance from the eave to the landing point [m];
                   0.0 when ``mu >= tan(pitch)`` (it does not slide)
    """
    th = math.radians(pitch_deg)
    a = g * (math.sin(th) - mu * math.cos(th))
    v0 = math.sqrt(2.0 * a * slope_length) if a > 0.0 and slope_length > 0 else 0.0
    vy, vz = v0 * math.cos(th), v0 * math.sin(th)  # vz: downward
    t = (-vz + math.sqrt(vz * vz + 2.0 * g * eave_height)) / g
    return vy * t


def nakamura_deposit_width(h0: float, l3: float) -> float:
    """Deposit width below a self-shedding roof, Nakamura 1978's fit [m].

    Nakamura, H. (1978) "Deposit shape of snow slid off roofs" (滑落した屋根雪の
    堆積形状), Seppyo 40(1), 37-41: 8 self-shedding roofs in Shinjo, Yamagata,
    winter 1974-75, eaves overhanging 0.5 m horizontally. The width ``l1`` is
    the positive root of ``0.28 l1^2 + (0.3 h0 + 0.35) l1 + (0.5 - 0.7 l3) h0 -
    0.15 = 0`` (the abstract prints it solved), maximum relative error 19 %.
    The fit is dimensional (metres); it holds for house roofs like those.

    h0      : natural snow depth on flat ground [m]
    l3      : horizontal length of the roof, ridge to eave [m]
    Returns : l1 [m], or nan where the quadratic has no positive root
    """
    b = 0.3 * h0 + 0.35
    c = (0.5 - 0.7 * l3) * h0 - 0.15
    disc = b * b - 1.12 * c
    if disc < 0.0:
        return math.nan
    root = (-b + math.sqrt(disc)) / 0.56
    return root if root > 0.0 else math.nan


def deposit(
    tracker: LandingPass,
    events: dict[str, np.ndarray],
    roof: RoofInfo,
    cell: float | None = None,
) -> dict[str, Any]:
    """Extent and depth of the landed snow in the last frame.

    cell    : side of the ground grid [m]; default ``max(0.05, 4 r)``
    Returns : ``mask`` (N,) of deposit particles, extents [m] (``near, far``
              across the eave as throw distances, ``x_min, x_max`` along it;
              mass quantiles :data:`DEPOSIT_QUANTILES`), the depth grid and
              its two profiles [m]
    """
    last = tracker.last
    mask = _landed(tracker, events) & ~last["on_roof"].astype(bool)
    out: dict[str, Any] = {"mask": mask}
    if not mask.any():
        return out
    x, y = last["x"][mask, 0], last["x"][mask, 1]
    m = last["mass"][mask]
    volume = m / last["density"][mask]
    throw = roof.throw_xy(x, y)
    lo, hi = DEPOSIT_QUANTILES
    out.update(
        near=weighted_quantile(throw, m, lo),
        far=weighted_quantile(throw, m, hi),
        x_min=weighted_quantile(x, m, lo),
        x_max=weighted_quantile(x, m, hi),
        runout=float(throw.max()),
    )
    out["length"] = out["x_max"] - out["x_min"]
    if roof.is_mesh:  # along each eave, of the snow nearest it (hazard_mesh)
        from snowslide.analysis.hazard_mesh import along_extent

        xy = np.column_stack([x, y])
        out["length"] = along_extent(
            roof.eave_lines, xy, roof.eave_lines.nearest(xy), m, lo, hi
        )
    cell = cell or max(0.05, 4.0 * float(last["radius"].max()))
    xe = np.arange(x.min() - cell, x.max() + 2 * cell, cell)
    ye = np.arange(y.min() - cell, y.max() + 2 * cell, cell)
    grid, _, _ = np.histogram2d(x, y, bins=(xe, ye), weights=volume)
    out["grid"] = {"x_edges": xe, "y_edges": ye, "depth": grid / cell**2}
    length = max(out["length"], cell)
    width = max(out["far"] - out["near"], cell)
    if roof.is_mesh:  # across the eaves by throw distance; no single "along"
        te = np.arange(throw.min() - cell, throw.max() + 2 * cell, cell)
        vol, _ = np.histogram(throw, bins=te, weights=volume)
        out["across"] = (0.5 * (te[1:] + te[:-1]), vol / (cell * length))
        out["across_axis"] = "throw_m"
        return out
    out["across"] = (0.5 * (ye[1:] + ye[:-1]), grid.sum(axis=0) / (cell * length))
    out["along"] = (0.5 * (xe[1:] + xe[:-1]), grid.sum(axis=1) / (cell * width))
    return out


def hazard_figures(frames: Any, roof: RoofInfo) -> tuple[dict[str, Any], dict]:
    """The ``hazard.json`` figures of a run (DESIGN §8), and the landings.

    frames : run folder, or an iterable of frame dicts
    roof   : the run's :class:`RoofInfo`
    """
    events, tracker = landings(frames)
    events["throw"] = roof.throw_xy(events["x_land"], events["y_land"])
    n = len(events["t"])
    wall = roof.throw_from_wall_xy(events["x_land"], events["y_land"])
    has_wall = n > 0 and bool(np.isfinite(wall).all())  # every eave has its wall
    dep = deposit(tracker, events, roof)
    first = tracker.first
    total = float(first["mass"].sum())
    throw, mass = events["throw"], events["mass"]
    blocks = events["particles"] >= BLOCK_MIN
    # the landed snow's own extent along the eave where it lay (its pack width)
    xs = first["x"][_landed(tracker, events), 0]
    loaded = float(xs.max() - xs.min() + 2 * first["radius"].mean()) if len(xs) else 0
    if roof.is_mesh and n:  # the eaves that shed it (hazard_mesh)
        loaded = _mesh_loaded(tracker, events, roof)
    per_m = (lambda v: v / loaded) if loaded > 0 else (lambda v: 0.0)
    energy = float(events["impact_energy"].sum())
    momentum = float(events["momentum"].sum())
    big = int(np.argmax(mass)) if n else -1
    speeds = events["impact_speed"][blocks] if blocks.any() else events["impact_speed"]
    top = _top_of_snow(first, roof)
    reach = (
        point_mass_reach(top, roof.pitch_deg, roof.mu_kinetic, roof.eave_height)
        if top is not None
        else None
    )
    nan = None  # JSON null where a figure does not exist (nothing landed)
    fig: dict[str, Any] = {
        "throw_max_m": float(throw.max()) if n else nan,
        "throw_p95_m": weighted_quantile(throw, mass, THROW_QUANTILE) if n else nan,
        "throw_p50_m": weighted_quantile(throw, mass, 0.5) if n else nan,
        "throw_min_m": float(throw.min()) if n else nan,
        # from the wall under the eave (null: no wall there, or nothing landed)
        "throw_from_wall_max_m": float(wall.max()) if has_wall else nan,
        "throw_from_wall_p95_m": weighted_quantile(wall, mass, THROW_QUANTILE)
        if has_wall
        else nan,
        "throw_from_wall_p50_m": weighted_quantile(wall, mass, 0.5)
        if has_wall
        else nan,
        "throw_from_wall_min_m": float(wall.min()) if has_wall else nan,
        "wall_setback_m": _main_setback(roof),
        "deposit_width_m": dep["far"] - dep["near"] if "far" in dep else nan,
        "deposit_near_m": dep.get("near"),
        "deposit_far_m": dep.get("far"),
        "deposit_length_m": dep["length"] if "far" in dep else nan,
        "deposit_depth_max_m": float(dep["grid"]["depth"].max())
        if "grid" in dep
        else nan,
        "runout_max_m": dep.get("runout"),
        "impact_energy_j": energy,
        "impact_energy_j_per_m": per_m(energy),
        "impact_momentum_n_s": momentum,
        "impact_momentum_n_s_per_m": per_m(momentum),
        "impact_momentum_z_n_s": float(events["momentum_z"].sum()),
        "largest_block_kg": float(mass[big]) if n else 0.0,
        "largest_block_particles": int(events["particles"][big]) if n else 0,
        "largest_block_speed_m_s": float(events["impact_speed"][big]) if n else nan,
        "largest_block_energy_j": float(events["impact_energy"][big]) if n else nan,
        "peak_block_speed_m_s": float(speeds.max()) if n else nan,
        "landings": n,
        "blocks_landed": int(blocks.sum()),
        "released_mass_kg": float(mass.sum()),
        "released_fraction": float(mass.sum()) / total if total > 0 else 0.0,
        "total_mass_kg": total,
        "loaded_eave_m": loaded,
        "first_landing_s": float(events["t_land"].min()) if n else nan,
        "point_mass_reach_m": reach,
        "point_mass_slope_length_m": top,
        "eave_height_m": roof.eave_height,
        "sim_time_s": float(tracker.last["t"]),
    }
    fig.update(_series(tracker, events, dep))
    return fig, {"events": events, "deposit": dep}


def _main_setback(roof: RoofInfo) -> float | None:
    """The main eave's distance in to its wall [m], None without one."""
    if not roof.setbacks:
        return None
    k = roof.eave_lines.main() if roof.is_mesh else 0
    value = float(roof.setbacks[k])
    return value if math.isfinite(value) else None


def _landed(tracker: LandingPass, events) -> np.ndarray:
    landed = np.zeros(len(tracker.first["x"]), dtype=bool)
    for k, label in zip(events["frame"], events["fragment"], strict=True):
        landed[tracker.candidates[(int(k), int(label))]["members"]] = True
    return landed


def _mesh_loaded(tracker: LandingPass, events, roof: RoofInfo) -> float:
    """Length of the mesh eaves that shed the landed snow [m] (hazard_mesh)."""
    from snowslide.analysis.hazard_mesh import loaded_eave

    lines, first = roof.eave_lines, tracker.first
    _, k_event = lines.throw(np.column_stack([events["x_land"], events["y_land"]]))
    members, k = [], []
    for frame, label, e in zip(events["frame"], events["fragment"], k_event,
                               strict=True):  # fmt: skip
        idx = tracker.candidates[(int(frame), int(label))]["members"]
        members.append(idx)
        k.append(np.full(len(idx), e))
    idx = np.concatenate(members)
    return loaded_eave(
        lines, first["x"][idx, :2], np.concatenate(k), 2 * first["radius"].mean()
    )


def _top_of_snow(first, roof: RoofInfo) -> float | None:
    """Slope distance from the eave of face 0 to the highest snow on it [m];
    a mesh roof: from its main eave, on that eave's face (hazard_mesh)."""
    if roof.is_mesh:
        from snowslide.analysis.hazard_mesh import top_of_snow

        on = first["on_roof"].astype(bool)
        return top_of_snow(roof.geometry, roof.eave_lines, first["x"][on])
    on = first["on_roof"].astype(bool) & (
        (first["x"][:, 1] - roof.ridge_y) * roof.eaves[0][1] > 0
    )
    if not on.any():
        return None
    th = math.radians(roof.pitch_deg)
    up = np.array([-math.cos(th), math.sin(th)])  # (y, z) up the slope, face 0
    rel = first["x"][on][:, 1:] - np.array([roof.eaves[0][0], roof.eave_height])
    return float((rel @ up).max())


def _series(tracker: LandingPass, events, dep) -> dict[str, Any]:
    t = [s[0] for s in tracker.series]
    order = np.argsort(events["t_land"])
    cum = np.concatenate([[0.0], np.cumsum(events["mass"][order])])
    landed = cum[np.searchsorted(events["t_land"][order], t, side="right")]
    out: dict[str, Any] = {
        "released_mass_over_time": {
            "t_s": t,
            "off_roof_kg": [s[1] for s in tracker.series],
            "landed_kg": landed.tolist(),
        },
        "blocks": [
            {
                "t_s": float(events["t_land"][i]),
                "x_m": float(events["x_land"][i]),
                "throw_m": float(events["throw"][i]),
                "mass_kg": float(events["mass"][i]),
                "particles": int(events["particles"][i]),
                "speed_m_s": float(events["impact_speed"][i]),
                "energy_j": float(events["impact_energy"][i]),
                "momentum_n_s": float(events["momentum"][i]),
            }
            for i in range(len(events["t"]))
        ],
    }
    for key in ("across", "along"):
        if key in dep:
            pos, depth = dep[key]
            name = dep.get("across_axis", "y_m") if key == "across" else "x_m"
            out[f"depth_{key}_eave"] = {name: pos.tolist(), "depth_m": depth.tolist()}
    return out
