"""Compiled loops over plain arrays (STYLE §5); only simulate.py calls them.

Numba's threading layer is set to OpenMP where its library loads (the layer a
fresh machine has: TBB is usually missing), else the built-in workqueue.
"""

import numba

from snowslide import _jitcache  # noqa: F401  (before any @njit)


def _pick_threading_layer() -> str:
    try:
        import numba.np.ufunc.omppool  # noqa: F401  (loads libgomp)
    except ImportError:
        return "workqueue"
    return "omp"


if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER = _pick_threading_layer()
