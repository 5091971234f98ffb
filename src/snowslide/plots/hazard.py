"""``DIR/hazard.json`` and ``DIR/hazard.png`` of a run: the figures of
:func:`snowslide.analysis.hazard.hazard_figures`, the plan view of the landing
zone and the throw histogram."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from snowslide.analysis.hazard import RoofInfo, hazard_figures
from snowslide.io.frames import write_atomic, write_json


def write_hazard(run_dir: str | Path, plot: bool = True) -> dict[str, Any]:
    """``DIR/hazard.json`` (and ``DIR/hazard.png``) of a run folder; the figures."""
    run_dir = Path(run_dir)
    roof = RoofInfo.from_run(run_dir)
    fig, detail = hazard_figures(run_dir, roof)
    write_json(run_dir / "hazard.json", fig)
    if plot:
        hazard_plot(run_dir / "hazard.png", fig, detail, roof)
    return fig


def hazard_plot(path: str | Path, fig_data: dict[str, Any], detail: dict, roof) -> Path:
    """Plan view (roof, eave, deposit depth, landings, distance bands) and a
    mass-weighted histogram of throw distance, side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    events, dep = detail["events"], detail["deposit"]
    fig, (ax, hx) = plt.subplots(
        1, 2, figsize=(13, 5.8), dpi=110, gridspec_kw={"width_ratios": [1.25, 1]}
    )
    _plan(ax, fig, events, dep, roof, fig_data)
    _histogram(hx, events, fig_data)
    fig.tight_layout()
    write_atomic(Path(path), lambda fh: fig.savefig(fh, format="png"))
    plt.close(fig)
    return Path(path)


def draw_walls(ax, walls) -> None:
    """The foot of each wall in plan ((W, 2, 2) [m]) as a thick line: the
    house's outline on the ground, where the snow meets it."""
    for k, foot in enumerate(np.asarray(walls if walls is not None else ())):
        ax.plot(*foot.T, color="tab:brown", lw=3, solid_capstyle="butt", zorder=3,
                label="wall" if k == 0 else None)  # fmt: skip


def _plan(ax, fig, events, dep, roof, data) -> None:
    for k, outline in enumerate(roof.outlines):
        ax.fill(
            *outline.T, color="0.82", zorder=0, label="roof (plan)" if k == 0 else None
        )
        ax.plot(*outline.T, color="0.35", lw=1, zorder=1)
    draw_walls(ax, roof.walls)
    eave_lines = getattr(roof, "eave_lines", None)
    edges = (
        [outline[:2] for outline in roof.outlines]
        if eave_lines is None
        else [np.stack([a, b]) for a, b in zip(eave_lines.a, eave_lines.b, strict=True)]
    )
    for k, edge in enumerate(edges):
        ax.plot(
            *edge.T,
            color="tab:red",
            lw=2.5,
            zorder=4,
            label="eave" if k == 0 else None,
        )
    if "grid" in dep:
        g = dep["grid"]
        depth = np.ma.masked_less_equal(g["depth"].T, 0.0)
        mesh = ax.pcolormesh(
            g["x_edges"],
            g["y_edges"],
            depth,
            cmap="Blues",
            vmin=0.0,
            zorder=2,
            shading="flat",
        )
        fig.colorbar(
            mesh,
            ax=ax,
            label="deposit depth [m] (snow volume per area)",
            fraction=0.04,
            pad=0.02,
        )
    n = len(events["t"])
    if n:
        size = 10 + 250 * np.sqrt(events["mass"] / events["mass"].max())
        ax.scatter(
            events["x_land"],
            events["y_land"],
            s=size,
            facecolors="none",
            edgecolors="tab:orange",
            linewidths=0.9,
            zorder=5,
            label="first ground contact (area ~ mass)",
        )
    x_lo, x_hi, y_lo, y_hi = _extent(roof, dep, events)
    reach = max(
        [1.0]
        + [
            v
            for v in (data.get("throw_max_m"), data.get("runout_max_m"))
            if v is not None
        ]
    )
    if eave_lines is not None:
        _mesh_bands(ax, eave_lines, reach, data, events)
    for y_eave, direction in roof.eaves:
        for d in range(1, int(np.ceil(reach)) + 1):
            y = y_eave + direction * d
            if not y_lo - 0.2 < y < y_hi + 0.1:
                continue  # only the bands inside the view
            ax.axhline(y, color="0.55", lw=0.6, ls=":", zorder=3)
            ax.text(
                x_lo - 0.15,
                y,
                f"{d} m",
                va="bottom",
                ha="left",
                fontsize=8,
                color="0.3",
            )
        for key, color in (("throw_p95_m", "tab:purple"), ("throw_max_m", "tab:red")):
            if data.get(key) is not None:
                ax.axhline(
                    y_eave + direction * data[key],
                    color=color,
                    lw=1.2,
                    ls="--",
                    zorder=3,
                    label=f"{key[6:9]} throw {data[key]:.2f} m"
                    if direction > 0
                    else None,
                )
    ax.set_xlim(x_lo - 0.2, x_hi + 0.6)
    ax.set_ylim(y_lo - 0.2, y_hi + 0.3)
    ax.set_xlabel("x along the eave [m]" if eave_lines is None else "x [m]")
    ax.set_ylabel(
        "y from the eave [m]  (face slopes toward +y)"
        if eave_lines is None
        else "y [m]  (distances beyond the nearest eave)"
    )
    ax.set_aspect("equal", adjustable="box")
    ax.set_title(
        f"{n} landings, {data['released_mass_kg']:.1f} kg of "
        f"{data['total_mass_kg']:.1f} kg; deposit width "
        + (
            f"{data['deposit_width_m']:.2f} m"
            if data["deposit_width_m"] is not None
            else "-"
        ),
        fontsize=10,
    )
    ax.legend(loc="lower left", fontsize=7, framealpha=0.85)


def _mesh_bands(ax, lines, reach: float, data, events) -> None:
    """A mesh roof's distance bands: the main eave and each eave that a
    landing is nearest, offset outward by 1, 2, ... m and by the p95 and max
    throw."""
    near = lines.nearest(np.column_stack([events["x_land"], events["y_land"]]))
    for k in sorted({lines.main(), *near.tolist()}):
        a, b, n = lines.a[k], lines.b[k], lines.outward[k]
        for d in range(1, int(np.ceil(reach)) + 1):
            ax.plot(*np.stack([a + d * n, b + d * n]).T, color="0.55", lw=0.6,
                    ls=":", zorder=3)  # fmt: skip
            if d == 1 or d == int(np.ceil(reach)):
                ax.text(*(a + d * n), f"{d} m", fontsize=7, color="0.3")
        for key, color in (("throw_p95_m", "tab:purple"), ("throw_max_m", "tab:red")):
            if data.get(key) is not None:
                off = data[key] * n
                ax.plot(*np.stack([a + off, b + off]).T, color=color, lw=1.2,
                        ls="--", zorder=3,
                        label=f"{key[6:9]} throw {data[key]:.2f} m" if k == 0
                        else None)  # fmt: skip


def _histogram(ax, events, data) -> None:
    n = len(events["t"])
    if n:
        throw = events["throw"]
        lo, hi = float(throw.min()), float(throw.max())
        bins = np.linspace(min(lo, 0.0), hi + 1e-9 + 0.05, 30)
        ax.hist(
            throw,
            bins=bins,
            weights=events["mass"],
            color="tab:blue",
            edgecolor="white",
        )
    for key, color, label in (
        ("throw_p95_m", "tab:purple", "p95"),
        ("throw_max_m", "tab:red", "max"),
        ("point_mass_reach_m", "k", "point mass (NIED-style)"),
    ):
        if data.get(key) is not None:
            ax.axvline(
                data[key],
                color=color,
                ls="--",
                lw=1.2,
                label=f"{label} {data[key]:.2f} m",
            )
    ax.set_xlabel("throw distance beyond the eave [m]")
    ax.set_ylabel("landed mass [kg]")
    speed = data.get("largest_block_speed_m_s")
    ax.set_title(
        f"largest block {data['largest_block_kg']:.1f} kg"
        + (f" at {speed:.1f} m/s" if speed is not None else "")
        + f"; impact {data['impact_energy_j_per_m']:.0f} J per m of eave",
        fontsize=10,
    )
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)


def _extent(roof, dep, events) -> tuple[float, float, float, float]:
    """x-y box around the roof, the deposit and the landings [m]."""
    pts = [o for o in roof.outlines]
    if "grid" in dep:
        g = dep["grid"]
        pts.append(
            np.array(
                [
                    [g["x_edges"][0], g["y_edges"][0]],
                    [g["x_edges"][-1], g["y_edges"][-1]],
                ]
            )
        )
    if len(events["t"]):
        pts.append(np.column_stack([events["x_land"], events["y_land"]]))
    if not pts:
        return -1.0, 1.0, -1.0, 1.0
    allp = np.concatenate(pts)
    return (
        float(allp[:, 0].min()),
        float(allp[:, 0].max()),
        float(allp[:, 1].min()),
        float(allp[:, 1].max()),
    )
