"""Reading and writing run folders (DESIGN §8)."""

from snowslide.io.frames import (
    FRAME_KEYS,
    frame_path,
    frame_paths,
    load_frame,
    load_frames,
    load_summary,
    write_atomic,
    write_frame,
    write_json,
)

__all__ = [
    "FRAME_KEYS",
    "frame_path",
    "frame_paths",
    "load_frame",
    "load_frames",
    "load_summary",
    "write_atomic",
    "write_frame",
    "write_json",
]
