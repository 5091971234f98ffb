"""``snowslide export``: one pass over a run's frames feeding every requested format.

=========  ============================================  ==========================
format     writes (under the run folder DIR)             for
=========  ============================================  ==========================
vtk        vtk/particles_NNNNN.vtu, vtk/snow_NNNNN.vtu,  ParaView
           snow.pvd (+ vtk/particles.pvd, surface.pvd),
           roof/roof.vtu
usd        snow.usdc (snow, house, ground, looks)        Blender, Houdini, usdview
ply        ply/snow_0001.ply ... + sequence.json,        Blender, Houdini ($F4)
           roof/roof.ply
obj        obj/snow_0001.obj ... + sequence.json,        Blender, Houdini ($F4)
           roof/roof.obj + roof.mtl
csv        fragments.csv                                 pandas, spreadsheets
parquet    fragments.parquet                             pandas, polars, DuckDB
=========  ============================================  ==========================

Each frame is read once and its surface mesh extracted once
(``snowslide.surface.extract``), however many formats use it. Which frames:
``frames`` ("A:B", the run's frame numbers A to B - 1, either end open), then
``clock`` ("all", or "dynamic": only the dynamic clock's frames, the
releases, which are ``output.frame_interval`` apart), then every
``stride``-th. With ``clock = "dynamic"`` the USD's time codes count the kept
frames at a uniform rate (``stride`` codes apart at 1 / frame_interval
codes a second: real time, the slow clock's hours between releases cut out);
otherwise a frame's code is its frame number. Each frame's simulated time is
in the USD as data either way. The roof (a
mesh roof: the whole house) is written once per format from the run's
geometry, in the snow's world frame (``io.roof_mesh``). The USD's ground
shows the snow cover's dents when the caller passes ``ground_dents``
(analysis.dents.ground_meshes, as ``snowslide export`` does: io reads and
writes, analysis computes, and analysis reads through io).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.constants import EXPORT_FORMATS as FORMATS
from snowslide.constants import MESH_FORMATS
from snowslide.io.frames import load_frame, load_summary
from snowslide.io.runfolder import RunFolderError, frame_clocks, frame_interval
from snowslide.io.runfolder import check_run_dir as _check_run_dir
from snowslide.progress import ProgressBar

Mesher = Callable[[dict[str, np.ndarray]], Any]
CLOCKS = ("all", "dynamic")


class ExportError(Exception):
    """A one-line reason an export cannot start (bad folder, format, package)."""


def parse_formats(values: Iterable[str]) -> list[str]:
    """``["vtk,usd", "csv"]`` -> ``["vtk", "usd", "csv"]``; ``all`` = every format."""
    out: list[str] = []
    for value in values:
        for name in value.split(","):
            name = name.strip().lower()
            if not name:
                continue
            names = FORMATS if name == "all" else (name,)
            for n in names:
                if n not in FORMATS:
                    raise ExportError(
                        f"unknown format {name!r}: allowed {', '.join(FORMATS)}, all"
                    )
                if n not in out:
                    out.append(n)
    if not out:
        raise ExportError(f"no --format given: allowed {', '.join(FORMATS)}, all")
    return out


def check_run_dir(run_dir: str | Path) -> list[Path]:
    """The frame files of ``run_dir``; :class:`ExportError` if it is no run folder."""
    try:
        return _check_run_dir(run_dir)
    except RunFolderError as exc:
        raise ExportError(str(exc)) from None


def default_mesher(voxel_size: float | None = None, smooth: int = 0) -> Mesher:
    """``snowslide.surface.extract`` with these settings, debris as rough
    chunks (as the render draws it)."""
    from snowslide.surface import extract

    return lambda frame: extract(frame, voxel_size=voxel_size, smooth=smooth,
                                 chunks=True)  # fmt: skip


def export(
    run_dir: str | Path,
    formats: Sequence[str],
    *,
    stride: int = 1,
    frames: str | None = None,
    clock: str = "all",
    mesher: Mesher | None | str = "default",
    voxel_size: float | None = None,
    smooth: int = 0,
    progress: bool = False,
    ground_dents: Callable[[Path, list[int]], list[Any]] | None = None,
) -> dict[str, Any]:
    """Export every ``stride``-th frame of a run (of ``frames`` "A:B" and
    ``clock`` "all" or "dynamic": module docstring) into ``formats``.

    mesher : ``frame -> Mesh`` (vertices, faces, normals) for the snow surface;
             ``"default"`` uses ``snowslide.surface.extract(frame, voxel_size,
             smooth, chunks=True)``; ``None`` writes no surfaces (vtk and usd then hold
             particles only; ply and obj refuse).
    ground_dents : ``(run_dir, frame numbers) -> [Mesh or None]``, the snow
             cover's dented surface after each frame, for the USD's ground
             (analysis.dents.ground_meshes); None: a flat ground.
    Returns: ``{"frames": n, "outputs": {fmt: [paths]}, "seconds": {...}}``
             with the wall time of each format, of reading and of meshing [s].
    """
    run_dir = Path(run_dir)
    formats = parse_formats(formats)
    if stride < 1:
        raise ExportError(f"--stride {stride}: allowed an integer >= 1")
    paths = check_run_dir(run_dir)
    selected = select_frames(run_dir, paths, frames, clock)[::stride]
    interval = frame_interval(run_dir, paths)
    codes = None
    if clock == "dynamic":  # uniform codes: real time with the slow hours cut
        codes = {index: float(k * stride) for k, index in enumerate(selected)}
    if mesher == "default":
        mesher = default_mesher(voxel_size, smooth)
    if mesher is None and set(formats) & set(MESH_FORMATS):
        wanted = ", ".join(f for f in formats if f in MESH_FORMATS)
        raise ExportError(f"--format {wanted} needs surface meshes (not --no-surface)")
    writers = _writers(run_dir, formats, stride, interval, _roof(run_dir, formats),
                       codes, ground_dents)  # fmt: skip
    seconds = {name: 0.0 for name in writers} | {"read": 0.0, "surface": 0.0}
    needs_mesh = mesher is not None and any(w.needs_mesh for w in writers.values())
    with ProgressBar("exporting", "frames", enabled=progress) as bar:
        for k, index in enumerate(selected):
            t0 = time.perf_counter()
            frame = load_frame(paths[index])
            t1 = time.perf_counter()
            mesh = mesher(frame) if needs_mesh else None
            t2 = time.perf_counter()
            seconds["read"] += t1 - t0
            seconds["surface"] += t2 - t1
            for name, writer in writers.items():
                t0 = time.perf_counter()
                writer.add(index, frame, mesh)
                seconds[name] += time.perf_counter() - t0
            bar.update(k + 1, len(selected))
    outputs: dict[str, list[Path]] = {}
    for name, writer in writers.items():
        t0 = time.perf_counter()
        outputs[name] = writer.close()
        seconds[name] += time.perf_counter() - t0
    return {
        "frames": len(selected),
        "stride": stride,
        "clock": clock,
        "outputs": {k: [str(p) for p in v] for k, v in outputs.items()},
        "seconds": seconds,
    }


def select_frames(
    run_dir: Path, paths: Sequence[Path], frames: str | None, clock: str
) -> list[int]:
    """The positions in ``paths`` of the frames ``frames`` ("A:B") and
    ``clock`` ("all", "dynamic") keep (module docstring); ExportError where
    the value is malformed or keeps none."""
    if clock not in CLOCKS:
        raise ExportError(f"--clock {clock!r}: allowed {', '.join(CLOCKS)}")
    kept = list(range(len(paths)))
    if frames is not None:
        kept = kept[_frame_range(frames)]
    if clock == "dynamic":
        dynamic = _dynamic_frames(run_dir, paths)
        kept = [k for k in kept if dynamic[k]]
    if not kept:
        what = f"--frames {frames}" if frames is not None else ""
        what += (" and " if what else "") + ("--clock dynamic" if clock == "dynamic"
                                             else "")  # fmt: skip
        raise ExportError(f"{what}: no frame of {run_dir}'s {len(paths)} is left")
    return kept


def _frame_range(text: str) -> slice:
    """``"A:B"`` (A, B integers >= 0, either may be empty) as a slice."""
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        lo, hi = (int(v) if v.strip() else None for v in parts)
    except ValueError:
        raise ExportError(
            f"--frames {text!r}: allowed A:B, frame numbers A to B - 1 "
            "(either may be left out: 120:, :50)"
        ) from None
    if (lo is not None and lo < 0) or (hi is not None and hi < 0):
        raise ExportError(f"--frames {text!r}: frame numbers are >= 0")
    return slice(lo, hi)


def _dynamic_frames(run_dir: Path, paths: Sequence[Path]) -> list[bool]:
    """Per frame: written by the dynamic clock (io.runfolder.frame_clocks; a
    run without the two clocks, isothermal, has only that one)."""
    try:
        summary = load_summary(run_dir)
    except (OSError, ValueError):
        summary = {}
    clocks = frame_clocks(paths, summary)
    if clocks is None:
        return [True] * len(paths)
    return [c == "dynamic" for c in clocks]


def _roof(run_dir: Path, formats: Sequence[str]) -> Any:
    """The run's roof as a RoofMesh if a format writes it, else None."""
    if not set(formats) & {"vtk", "usd", *MESH_FORMATS}:
        return None
    from snowslide.io.geometry import load_geometry
    from snowslide.io.roof_mesh import roof_mesh

    try:
        return roof_mesh(load_geometry(run_dir))
    except RunFolderError as exc:
        raise ExportError(str(exc)) from None


def _writers(
    run_dir: Path, formats: Sequence[str], stride: int, interval: float,
    roof: Any = None, codes: dict[int, float] | None = None,
    ground_dents: Callable[[Path, list[int]], list[Any]] | None = None,
) -> dict[str, Any]:  # fmt: skip
    """One writer per output (csv and parquet share one), in ``formats`` order."""
    writers: dict[str, Any] = {}
    bond_i = bond_j = None
    if "vtk" in formats and (run_dir / "bonds.npz").exists():
        with np.load(run_dir / "bonds.npz", allow_pickle=False) as bonds:
            bond_i, bond_j = bonds["bond_i"], bonds["bond_j"]
    tables = tuple(f for f in formats if f in ("csv", "parquet"))
    try:
        for name in formats:
            if name == "vtk":
                from snowslide.io.vtk import VtkWriter

                writers[name] = VtkWriter(run_dir, bond_i, bond_j, roof=roof)
            elif name == "usd":
                from snowslide.io.geometry import load_ground_kind
                from snowslide.io.usd import UsdWriter

                writers[name] = UsdWriter(run_dir, fps=1.0 / interval, roof=roof,
                                          ground=load_ground_kind(run_dir),
                                          codes=codes,
                                          ground_dents=ground_dents)  # fmt: skip
            elif name in MESH_FORMATS:
                from snowslide.io.meshes import MeshSequenceWriter

                fps = 1.0 / (stride * interval)
                writers[name] = MeshSequenceWriter(run_dir, name, fps, roof=roof)
            elif name in tables and "+".join(tables) not in writers:
                from snowslide.io.tables import FragmentTableWriter

                writers["+".join(tables)] = FragmentTableWriter(run_dir, tables)
    except ImportError as exc:
        raise ExportError(str(exc)) from None
    return writers


def describe(result: dict[str, Any]) -> str:
    """One line per output with its time, for the CLI."""
    secs = result["seconds"]
    lines = [
        f"{result['frames']} frames (stride {result['stride']}, clock "
        f"{result.get('clock', 'all')}): read "
        f"{secs['read']:.1f} s, surfaces {secs['surface']:.1f} s"
    ]
    for name, paths in result["outputs"].items():
        shown = ", ".join(paths[:2]) + (", ..." if len(paths) > 2 else "")
        lines.append(f"  {name:<11} {secs[name]:6.1f} s  -> {shown}")
    return "\n".join(lines)


__all__ = ["FORMATS", "ExportError", "describe", "export", "parse_formats"]
