"""Reading and writing run folders (DESIGN §8): frames, summary, geometry,
checkpoints, and the exports. The frame functions load on first use, so the
CLI's ``--help`` does not import numpy."""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "FRAME_KEYS",
    "frame_path",
    "frame_paths",
    "load_arrays",
    "load_frame",
    "load_frames",
    "load_summary",
    "write_atomic",
    "write_frame",
    "write_json",
]


def __getattr__(name: str) -> Any:
    if name in __all__:
        return getattr(importlib.import_module("snowslide.io.frames"), name)
    raise AttributeError(f"module 'snowslide.io' has no attribute {name!r}")
