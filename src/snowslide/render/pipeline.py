"""``snowslide render``: a finished run -> meshes, frames, video, contact sheet,
timeline.

Every frame is one job (load, mesh, write PLY, write the POV-Ray scene, run
POV-Ray single-threaded); jobs run in a process pool over all cores. The snow
cover's dents (analysis.dents) are read from the frames once, before the
jobs, and each job takes its frame's.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import partial
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from snowslide.analysis.dents import DentField, run_dents
from snowslide.io.frames import load_frame
from snowslide.io.geometry import load_geometry, load_ground_kind
from snowslide.io.guards import load_guards
from snowslide.io.runfolder import (
    RunFolderError,
    check_run_dir,
    frame_clocks,
    frame_interval,
)
from snowslide.render import select
from snowslide.render.camera import Camera, default_camera
from snowslide.render.colour import (
    COLORS,
    SCALES,
    frame_field,
    legend_image,
    vertex_values,
)
from snowslide.render.video import contact_sheet, time_label, write_video
from snowslide.roof.faces import RoofGeometry

RENDER_DIR = "render"
VIDEO = "snow.mp4"
CONTACT_SHEET = "contact_sheet.png"
SMOOTH = 4  # Taubin iterations for rendered meshes
WIDTH, HEIGHT = 1280, 720  # [px] default image size (720p HD, 16:9)


class RenderError(RuntimeError):
    """A run folder that cannot be rendered; the message is for the user."""


@dataclass
class RunFolder:
    path: Path
    roof: RoofGeometry
    frames: list[Path]
    frame_interval: float  # [s]
    ground: str = "snow"  # the ground's kind: "snow" or "rigid"


def open_run(run_dir: str | Path) -> RunFolder:
    """A finished run folder (DESIGN §8) with its geometry."""
    try:
        frames = check_run_dir(run_dir, finished=True)
        roof = load_geometry(run_dir)
    except RunFolderError as exc:
        raise RenderError(str(exc)) from None
    return RunFolder(
        Path(run_dir), roof, frames, frame_interval(Path(run_dir), frames),
        load_ground_kind(run_dir),
    )  # fmt: skip


@dataclass(frozen=True)
class FrameJob:
    frame: str  # frames/frame_NNNNN.npz
    mesh: str  # meshes/frame_NNNNN.ply
    png: str  # render/frame_NNNNN.png
    width: int
    height: int
    camera: Camera
    roof: RoofGeometry
    smooth: int
    voxel_size: float | None
    povray: str | None  # None: matplotlib preview
    threads: int = 1
    color: str = "snow"  # "snow", or a field of render.colour.SCALES
    ground: str | None = None  # the ground's kind where the frame draws it
    dents: DentField | None = None  # its snow cover's dents (with ground)


@dataclass
class FrameDone:
    png: Path
    t: float
    mesh_s: float
    render_s: float


def render_job(job: FrameJob) -> FrameDone:
    """One frame: mesh it, write its PLY, render its PNG."""
    from snowslide.io.meshes import write_ply
    from snowslide.render import povray
    from snowslide.surface import extract

    t0 = time.perf_counter()
    frame = load_frame(job.frame)
    coloured = None
    if job.color != "snow":
        scale = SCALES[job.color]
        try:
            field_values = frame_field(frame, scale, job.frame)
        except KeyError as exc:
            raise RenderError(exc.args[0]) from None
    mesh = extract(frame, voxel_size=job.voxel_size, smooth=job.smooth, chunks=True)
    write_ply(mesh, job.mesh)
    if job.color != "snow":
        coloured = (scale, vertex_values(mesh.vertices, frame["x"], field_values))
    t1 = time.perf_counter()
    png = Path(job.png)
    if job.povray is None:
        from snowslide.render.preview import render_preview

        rgb = None if coloured is None else coloured[0].colours(coloured[1])
        render_preview(mesh, job.roof, job.camera, png, job.width, job.height, rgb)
    else:
        ground = "" if job.ground is None else povray.ground_text(job.ground, job.dents)
        text = povray.frame_text(mesh, coloured, ground)
        povray.render_pov(text, png, job.width, job.height, job.povray, job.threads)
    return FrameDone(png, float(frame["t"]), t1 - t0, time.perf_counter() - t1)


@dataclass
class RenderResult:
    frames: list[Path]
    times: list[float]
    video: Path
    contact_sheet: Path
    timeline: Path
    mesh_s: list[float] = field(default_factory=list)
    render_s: list[float] = field(default_factory=list)


def render_run(
    run_dir: str | Path,
    width: int = WIDTH,
    height: int = HEIGHT,
    stride: int = 1,
    preview: bool = False,
    smooth: int = SMOOTH,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    color: str = "snow",
    max_frames: int = select.MAX_FRAMES,
) -> RenderResult:
    """Render a finished run; see the module docstring.

    progress   : called as ``progress(done, total)`` after each frame
    color      : ``snow`` (white snow), or ``moisture`` / ``temperature``: the
                 snow coloured by that frame field (render.colour)
    max_frames : render at most this many frames (0: all), chosen by
                 :func:`select.select_frames` after ``stride``
    """
    from snowslide.plots import timeline_plot
    from snowslide.render import povray
    from snowslide.render.meshes import mesh_path

    if width < 16 or height < 16:
        raise RenderError(f"image size {width}x{height}: at least 16x16 pixels")
    if stride < 1:
        raise RenderError(f"--stride {stride}: must be >= 1")
    if max_frames < 0:
        raise RenderError(f"--max-frames {max_frames}: must be >= 0 (0: all)")
    if color not in COLORS:
        raise RenderError(f"--color {color!r}: allowed {', '.join(COLORS)}")
    run = open_run(run_dir)
    summary = _summary(run.path)
    releases = select.releases(summary)
    all_times = select.frame_times(run.frames, summary)
    clocks = frame_clocks(run.frames, summary)
    release_t = [float(r["t"]) for r in releases]
    picked = select.select_frames(
        all_times, release_t, max_frames, stride,
        release_mass=[float(r.get("mass", 0.0)) for r in releases], clocks=clocks,
    )  # fmt: skip
    frames = [run.frames[k] for k in picked]
    if color != "snow":
        try:
            frame_field(load_frame(frames[0]), SCALES[color], str(frames[0]))
        except KeyError as exc:
            raise RenderError(exc.args[0]) from None
    exe = None if preview else povray.find_povray()
    out = run.path / RENDER_DIR
    out.mkdir(exist_ok=True)
    camera = default_camera(run.roof, aspect=width / height)
    # the ground moves into each frame only where a frame has dents
    dents = [None] * len(picked) if preview else run_dents(run.path, picked,
                                                           run.ground)  # fmt: skip
    dented = any(d is not None for d in dents)
    povray.write_scene(out, run.roof, camera, width / height, run.ground,
                       guards=load_guards(run.path),
                       ground_in_scene=not dented)  # fmt: skip
    # a coarse mesh for previews: one voxel a particle radius
    preview_voxel = (
        float(np.median(load_frame(frames[0])["radius"])) if preview else None
    )
    for stale in set(out.glob("frame_[0-9]*.png")) - {
        out / f"{p.stem}.png" for p in frames
    }:
        stale.unlink()
    workers = max(1, min(workers or os.cpu_count() or 1, len(frames)))
    threads = max(1, (os.cpu_count() or 1) // workers)
    jobs = [
        FrameJob(
            str(p),
            str(mesh_path(run.path, p)),
            str(out / f"{p.stem}.png"),
            width,
            height,
            camera,
            run.roof,
            smooth,
            preview_voxel,
            exe,
            threads,
            color,
            run.ground if dented else None,
            d,
        )
        for p, d in zip(frames, dents, strict=True)
    ]
    results = _run_jobs(jobs, workers, progress)
    pngs, times = [r.png for r in results], [r.t for r in results]
    thaw = select.is_thaw(summary)
    # 30 frames/s; each frame held for its real duration, at most a tenth of
    # a second in a thaw run (a time-lapse of its slow frames), a second else
    fps = select.VIDEO_FPS
    longest = fps / select.TIMELAPSE_FPS if thaw else fps * select.REALTIME_HOLD_S
    holds = select.video_holds(times, fps, round(longest))
    air = select.air_at(summary, times)
    captions = [
        select.caption(t, a) if thaw else time_label(t)
        for t, a in zip(times, air, strict=True)
    ]
    panels = None
    if releases:
        picked_clocks = None if clocks is None else [clocks[k] for k in picked]
        panels = select.sheet_panels(
            times, release_t, picked_clocks,
            release_mass=[float(r.get("mass", 0.0)) for r in releases],
        )  # fmt: skip
    legend = None if color == "snow" else partial(legend_image, SCALES[color])
    sheet = contact_sheet(
        pngs, times, run.path / CONTACT_SHEET,
        chosen=panels, labels=captions, legend=legend,
    )  # fmt: skip
    return RenderResult(
        frames=pngs,
        times=times,
        video=write_video(pngs, run.path / VIDEO, fps, captions, holds),
        contact_sheet=sheet,
        timeline=timeline_plot(run.path),
        mesh_s=[r.mesh_s for r in results],
        render_s=[r.render_s for r in results],
    )


def _summary(run_dir: Path) -> dict:
    """``summary.json``; :class:`RenderError` if it is not readable JSON."""
    from snowslide.io.frames import load_summary

    try:
        summary = load_summary(run_dir)
    except (OSError, ValueError) as exc:
        raise RenderError(f"{run_dir / 'summary.json'}: unreadable: {exc}") from None
    if not isinstance(summary, dict):
        raise RenderError(f"{run_dir / 'summary.json'}: not a JSON object")
    return summary


def _run_jobs(
    jobs: list[FrameJob], workers: int, progress: Callable[[int, int], None] | None
) -> list[FrameDone]:
    """Every job, in a process pool of ``workers`` (1: in this process)."""
    done: dict[str, FrameDone] = {}
    if progress:
        progress(0, len(jobs))
    if workers == 1:
        for job in jobs:
            done[job.png] = render_job(job)
            if progress:
                progress(len(done), len(jobs))
    else:
        ctx = get_context("spawn")  # no fork of a threaded parent (progress bars)
        with ProcessPoolExecutor(workers, mp_context=ctx) as pool:
            futures = {pool.submit(render_job, job): job for job in jobs}
            try:
                for fut in as_completed(futures):
                    done[futures[fut].png] = fut.result()
                    if progress:
                        progress(len(done), len(jobs))
            except BaseException:
                for fut in futures:  # fail fast: drop the frames not started
                    fut.cancel()
                raise
    return [done[job.png] for job in jobs]
