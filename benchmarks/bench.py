"""Benchmark of the stepping kernels: ``python benchmarks/bench.py --help``.

The same as ``snowslide bench``; the code is in ``snowslide.bench``.
"""

from __future__ import annotations

import sys

from snowslide.bench import main

if __name__ == "__main__":
    sys.exit(main())
