"""snowslide._malloc: freed arrays go back to the system (glibc).

Each case runs in a fresh interpreter: the setting is the whole process's.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc")

SCRIPT = """
import sys, numpy as np
from snowslide._malloc import map_large_arrays
def rss():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
mapped = map_large_arrays() if sys.argv[1] == "map" else False
# glibc raises its threshold to the size of a mapped block freed: after this
# 16 MB block, arrays up to 16 MB come from the heap
np.ones(2 << 20).sum()
before = rss()
kept = []  # as a scene is built: temporaries of growing size, each leaving a
for k in range(12):  # smaller result that stays, after it on the heap
    tmp = np.ones((1 << 20) + k * (1 << 16))  # 8 MB and up, touched
    kept.append(tmp[::4].copy())
    del tmp
print(mapped, rss() - before - sum(a.nbytes for a in kept))
"""


def run(mode: str, env=None) -> list[str]:
    proc = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True,
                          text=True, check=True, env=env)  # fmt: skip
    return proc.stdout.split()


def test_freed_temporaries_leave_the_process():
    mapped, left = run("map")
    assert mapped == "True"
    # resident beyond the arrays kept: under one temporary (8 MB); pages of
    # the interpreter's own small objects, not a freed array
    assert int(left) < 4 << 20


def test_without_it_glibc_keeps_them():
    """The case the setting is for: by default the same temporaries stay
    resident (they came from the heap, below the results that stay): more
    than two of them (19 MB seen)."""
    mapped, left = run("no")
    assert mapped == "False"
    assert int(left) > 16 << 20


def test_a_threshold_the_user_set_wins(monkeypatch):
    import os

    env = dict(os.environ, MALLOC_MMAP_THRESHOLD_="65536")
    mapped, _ = run("map", env=env)
    assert mapped == "False"
