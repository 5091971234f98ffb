"""Where numba caches compiled kernels: a folder keyed by the kernels' source.

Numba invalidates a cached function only when its own file changes, not when a
law it calls (in another file) does; a stale kernel would then run old physics.
Keying the cache folder on a hash of every compiled module's source makes any
change recompile everything. Imported first by ``physics`` and ``kernels``.
A user's own ``NUMBA_CACHE_DIR`` wins.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_HERE = Path(__file__).parent


def _source_hash() -> str:
    h = hashlib.sha256(Path(__file__).read_bytes())  # the JIT options below
    for sub in ("physics", "kernels"):
        for path in sorted((_HERE / sub).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "snowslide" / f"numba-{_source_hash()}"


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = str(cache_dir())

# Options of every compiled function. numpy's error model drops the
# zero-division branch Python semantics put on each division; the laws divide
# only by quantities that are positive by construction or checked first.
JIT = {"cache": True, "error_model": "numpy"}
# the small laws called once per bond, contact or particle: inlined into the
# passes at numba's IR level (a call per bond returning a tuple cost ~30 %)
JIT_INLINE = {**JIT, "inline": "always"}
