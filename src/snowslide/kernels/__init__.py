"""Compiled loops over the containers of kernels.containers (STYLE §5); only
simulate.engine calls them.

Numba's threading layer is set to OpenMP where its library loads (the layer a
fresh machine has: TBB is usually missing), else the built-in workqueue.
OpenMP's waiting threads spin for a while, then sleep
(``GOMP_SPINCOUNT=300000``, libgomp's own default, unless the user set it or
``OMP_WAIT_POLICY``): a thread that sleeps at once wakes too late for the
short passes of a small scene (PASSIVE halved the default scene's speed on 2
threads), and at 30000 spins a thread that finished its share of a pass
early still slept: the Table II scene stepped 8-10 % slower than at 300000
(four runs each, alternating; 3,000,000 was slower again, spinning through
the runner's work between calls). A thread that spins long keeps its core
from a thread that still works when another process holds the other core (a
run on all cores of a 2-core machine beside a busy process was 30x slower
than on one): simulate.threads then steps on one core, and the contention
case of benchmarks/bench.py read 1.02 at 300000 (1.07 at 30000, run just
before). It must be set before libgomp loads.
"""

import os

import numba

from snowslide import _jitcache  # noqa: F401  (before any @njit)

if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "300000")


def _pick_threading_layer() -> str:
    try:
        import numba.np.ufunc.omppool  # noqa: F401  (loads libgomp)
    except ImportError:
        return "workqueue"
    return "omp"


if numba.config.THREADING_LAYER == "default":
    numba.config.THREADING_LAYER = _pick_threading_layer()
