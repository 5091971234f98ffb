"""Where snow lands: first ground contacts of fragments, and the landing map.

A fragment *first touches the ground* in the first frame where one of its
particles is off the roof with its centre below ``1.5 r`` (a resting particle
sits at ``z ~ r``), provided none of its particles belonged to a fragment that
had touched the ground before: a block that lands and later crumbles counts
once, two pieces that split in the air and land apart count twice. Fragments
are the frame's bond-graph components (DESIGN §8).

For each event: ``x, y`` = mass-weighted mean of the touching particles (the
impact point; ``y`` is the throw distance from the eave, DESIGN §1), ``mass``
and ``particles`` of the fragment, and ``speed`` = its centre-of-mass speed in
the frame before contact (the impact speed, low by at most ``g * frame
interval`` ~ 0.33 m/s at 1/30 s), ``kinetic_energy`` = ``sum m v^2 / 2`` then.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from snowslide.io.frames import frame_paths, load_frame, write_atomic

GROUND_CONTACT = 1.5  # touching the ground: centre below 1.5 r
EVENT_COLUMNS = "fragment frame t x y mass particles speed kinetic_energy".split()
COLOR_BY = ("mass", "speed")


def first_contacts(
    frames: Any, contact: float = GROUND_CONTACT
) -> dict[str, np.ndarray]:
    """First ground contact of every fragment; columns of :data:`EVENT_COLUMNS`.

    frames  : run folder, or an iterable of ``(index, frame)`` / frame dicts
    contact : touching when ``z < contact * r`` [-]
    Returns : column -> (E,) array, events in time order
    """
    rows: list[tuple] = []
    grounded: np.ndarray | None = None
    prev: dict[str, np.ndarray] | None = None
    for index, frame in _iter_frames(frames):
        x, labels = frame["x"], frame["fragment"]
        touch = (x[:, 2] < contact * frame["radius"]) & ~frame["on_roof"].astype(bool)
        if grounded is None:
            grounded = np.zeros(len(x), dtype=bool)
        n_frag = int(labels.max()) + 1 if len(labels) else 0
        seen = np.bincount(labels, grounded.astype(float), n_frag) > 0
        for label in np.unique(labels[touch]):
            members = labels == label
            if not seen[label]:
                rows.append(_event(frame, prev, index, label, members, touch))
            grounded |= members
        prev = frame
    cols = list(zip(*rows, strict=True)) if rows else [()] * len(EVENT_COLUMNS)
    dtypes = (int, int, float, float, float, float, int, float, float)
    return {
        name: np.array(col, dtype=dt)
        for name, col, dt in zip(EVENT_COLUMNS, cols, dtypes, strict=True)
    }


def _event(frame, prev, index, label, members, touch) -> tuple:
    m = frame["mass"]
    hit = members & touch
    xy = (m[hit, None] * frame["x"][hit, :2]).sum(axis=0) / m[hit].sum()
    before = prev if prev is not None else frame
    v = before["v"][members]
    mass = float(m[members].sum())
    speed = float(np.linalg.norm((m[members, None] * v).sum(axis=0)) / mass)
    energy = float(0.5 * np.sum(m[members] * np.einsum("ij,ij->i", v, v)))
    return (
        int(label),
        int(index),
        float(frame["t"]),
        float(xy[0]),
        float(xy[1]),
        mass,
        int(members.sum()),
        speed,
        energy,
    )


def _iter_frames(frames: Any):
    if isinstance(frames, str | Path):
        for index, path in enumerate(frame_paths(frames)):
            yield index, load_frame(path)
        return
    for k, item in enumerate(frames):
        yield item if isinstance(item, tuple) else (k, item)


def write_events_csv(events: dict[str, np.ndarray], path: str | Path) -> Path:
    """The events as CSV (header row, one event per line)."""
    lines = [",".join(EVENT_COLUMNS)]
    for row in zip(*(events[c].tolist() for c in EVENT_COLUMNS), strict=True):
        lines.append(
            ",".join(f"{v:.10g}" if isinstance(v, float) else str(v) for v in row)
        )
    text = "\n".join(lines) + "\n"
    write_atomic(path, lambda fh: fh.write(text), binary=False)
    return Path(path)


def roof_outlines(run_dir: str | Path) -> list[np.ndarray]:
    """(5, 2) closed x-y outline of each roof face of the run, from scenario.toml."""
    from snowslide.config import Scenario
    from snowslide.scene.roof import build_roof

    scenario = Scenario.from_toml(Path(run_dir) / "scenario.toml").resolved()
    roof = build_roof(scenario.roof)
    outlines = []
    for f in range(roof.n_faces):
        o, a, u = roof.origin[f], roof.across[f], roof.up[f]
        w, length = roof.width[f], roof.length[f]
        corners = [o, o + w * a, o + w * a + length * u, o + length * u, o]
        outlines.append(np.array(corners)[:, :2])
    return outlines


def landing_map(
    run_dir: str | Path,
    path: str | Path | None = None,
    color: str = "mass",
    events: dict[str, np.ndarray] | None = None,
) -> Path:
    """Top-down map of first ground contacts: ``DIR/landing_map.png``.

    Points at the impact ``x, y``, area by mass, colour by ``mass`` [kg] (log
    scale) or ``speed`` [m/s]; roof faces outlined, the eave line (y = 0) bold.
    """
    if color not in COLOR_BY:
        raise ValueError(f"color {color!r}: allowed {', '.join(COLOR_BY)}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    run_dir = Path(run_dir)
    path = Path(path) if path else run_dir / "landing_map.png"
    if events is None:
        events = first_contacts(run_dir)
    outlines = roof_outlines(run_dir)
    fig, ax = plt.subplots(figsize=(7, 6), dpi=120)
    for k, outline in enumerate(outlines):
        ax.fill(*outline.T, color="0.85", zorder=0, label="roof" if k == 0 else None)
        ax.plot(*outline.T, color="0.4", lw=1, zorder=1)
    eave = outlines[0][:2]  # the first face's eave edge, y = 0
    ax.plot(*eave.T, color="tab:red", lw=2.5, zorder=2, label="eave")
    n = len(events["t"])
    if n:
        value = events[color]
        norm = None
        if color == "mass" and value.min() > 0 and value.max() > 10 * value.min():
            norm = LogNorm(value.min(), value.max())
        size = 12 + 300 * np.sqrt(events["mass"] / events["mass"].max())
        sc = ax.scatter(
            events["x"],
            events["y"],
            c=value,
            s=size,
            cmap="viridis",
            norm=norm,
            edgecolors="k",
            linewidths=0.3,
            zorder=3,
        )
        label = "fragment mass [kg]" if color == "mass" else "impact speed [m/s]"
        fig.colorbar(sc, ax=ax, label=label)
        far = float(events["y"].max())
        ax.set_title(f"{n} first ground contacts; farthest {far:.2f} m from the eave")
    else:
        ax.set_title("no fragment reached the ground")
    ax.set_xlabel("x along the eave [m]")
    ax.set_ylabel("y from the eave [m]  (snow slides toward +y)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper right", fontsize=8)
    _save(fig, path)
    plt.close(fig)
    return path


def timeline_plot_fallback(run_dir: str | Path, path: str | Path | None = None) -> Path:
    """``DIR/timeline.png`` from ``summary.json``'s timeline, when
    :func:`snowslide.plots.timeline_plot` is not available."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snowslide.io.frames import load_summary

    run_dir = Path(run_dir)
    path = Path(path) if path else run_dir / "timeline.png"
    timeline = load_summary(run_dir)["timeline"]
    t = np.array([e["t"] for e in timeline])
    panels = [
        ("bonds", "intact bonds"),
        ("fragments", "fragments"),
        ("off_roof", "fraction off the roof"),
        ("kinetic_energy", "kinetic energy [J]"),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 8), dpi=120, sharex=True)
    for ax, (key, label) in zip(axes, panels, strict=True):
        ax.plot(t, [e[key] for e in timeline], lw=1.2)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(run_dir.name)
    _save(fig, path)
    plt.close(fig)
    return path


def _save(fig: Any, path: Path) -> None:
    fig.tight_layout()
    write_atomic(path, lambda fh: fig.savefig(fh, format="png"))
