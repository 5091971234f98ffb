"""Give freed arrays back to the system (glibc): a fixed mmap threshold.

glibc serves a large allocation by its own mmap and unmaps it when freed, but
it raises that threshold to the size of each such block freed (up to 32 MB),
after which arrays of that size come from the heap, and their memory stays in
the process when they are freed. Building a scene frees many arrays of a few
MB (the lattice, the bond search, the calibration), so a run held about a
quarter more memory than its arrays (48,000 particles: 1,210 bytes a particle
resident against 973 in its arrays). Setting the threshold fixes it (no more
raising): every array of a MB or more is mapped, and unmapped when freed.

Called by the command line (``snowslide.cli.main``) and the benchmark's
workers, not on import: it is a setting of the whole process. A threshold the
user set (``MALLOC_MMAP_THRESHOLD_``) wins; elsewhere than glibc it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

M_MMAP_THRESHOLD = -3  # mallopt's parameter number (glibc malloc.h)
THRESHOLD = 1 << 20  # [bytes] arrays this large or larger are mapped


def map_large_arrays(threshold: int = THRESHOLD) -> bool:
    """Fix glibc's mmap threshold at ``threshold`` bytes; True if it was set."""
    if not sys.platform.startswith("linux") or "MALLOC_MMAP_THRESHOLD_" in os.environ:
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return mallopt(M_MMAP_THRESHOLD, threshold) == 1
