"""A run folder's snow surfaces: ``DIR/meshes/frame_NNNNN.ply``, one a frame.

The meshing itself (particles -> closed triangle mesh) is
:func:`snowslide.surface.extract`; this module reads the frames, meshes them
in worker processes and writes the PLY files.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from snowslide.io.frames import frame_paths, load_frame
from snowslide.io.meshes import write_ply
from snowslide.surface import Mesh, extract

MESH_DIR = "meshes"


def mesh_path(run_dir: str | Path, frame: str | Path) -> Path:
    """``DIR/meshes/frame_NNNNN.ply`` for the frame file ``frame``."""
    return Path(run_dir) / MESH_DIR / (Path(frame).stem + ".ply")


def mesh_frame_file(
    frame_file: str | Path, out: str | Path, voxel_size: float | None, smooth: int
) -> Mesh:
    """Load one frame, mesh it, write the PLY; returns the mesh."""
    mesh = extract(load_frame(frame_file), voxel_size=voxel_size, smooth=smooth,
                   chunks=True)  # as the render draws it  # fmt: skip
    write_ply(mesh, out)
    return mesh


def _mesh_job(args: tuple[str, str, float | None, int]) -> str:
    mesh_frame_file(*args)
    return args[1]


def mesh_run(
    run_dir: str | Path,
    stride: int = 1,
    *,
    voxel_size: float | None = None,
    smooth: int = 0,
    workers: int | None = None,
    on_done: Callable[[Path], None] | None = None,
) -> list[Path]:
    """Mesh every ``stride``-th frame of a run into ``DIR/meshes/frame_NNNNN.ply``.

    workers : processes (default: all cores; 1 meshes in this process)
    on_done : called with each written path (progress bars)
    Returns : the written paths, in frame order
    """
    if stride < 1:
        raise ValueError(f"stride = {stride!r}: must be >= 1")
    frames = frame_paths(run_dir)[::stride]
    jobs = [(str(p), str(mesh_path(run_dir, p)), voxel_size, smooth) for p in frames]
    workers = min(workers or os.cpu_count() or 1, max(1, len(jobs)))
    if workers == 1:
        done: Iterator[str] = map(_mesh_job, jobs)
        return [_report(Path(p), on_done) for p in done]
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        return [_report(Path(p), on_done) for p in pool.map(_mesh_job, jobs)]


def _report(path: Path, on_done: Callable[[Path], None] | None) -> Path:
    if on_done is not None:
        on_done(path)
    return path
