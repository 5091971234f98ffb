"""A thaw is the same on every processor kind (DESIGN §10, issue 33 item 5).

numpy picks its exp, log and power at run time by the processor's SIMD
features (its AVX-512 routines round differently from its AVX2 ones), so a
thaw whose laws went through them repeated per processor kind only. The
thermal and creep laws are compiled (physics.thermal, physics.creep,
kernels.heat): the same short thaw run with every SIMD dispatch target numpy
found on this machine switched off (NPY_DISABLE_CPU_FEATURES: on an AVX-512
machine X86_V3, X86_V4, AVX512_ICL ...; on an AVX2 one X86_V3) writes the
same frames, bit for bit, as with them on. On a machine with no dispatch
target beyond numpy's baseline the two runs are one configuration and the
test says so (skip).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys

import numpy as np
import pytest

from cli_helpers import CLI_TIMEOUT, SHED, cli_argv
from snowslide.io import frame_paths, load_frame

pytestmark = pytest.mark.heavy  # two thaw runs of a small pack: a minute or two

# 72 particles for 3 h of the default thaw (air from -4 C up): the slow
# clock's heat, water, settlement and creep, the roof interfaces going wet
SETS = [
    "--set", "snowpack.nx=6", "--set", "snowpack.ny=6", "--set", "snowpack.nz=2",
    "--set", "roof.length=1.2", "--set", "roof.width=1.0",
    # the roof alone (no room for a house under 1 m), its cold eave as before
    "--set", "roof.walls=false", "--set", "roof.cold_eave=0.65",
    "--set", "simulation.duration=10800.0", "--set", "simulation.threads=1",
    "--set", "output.slow_frame_interval=600.0",
    # float64 frames: the State's bits (float32 frames could round away a
    # difference in the last bits)
    "--set", "output.precision=float64",
]  # fmt: skip


def _found_targets() -> list[str]:
    """numpy's SIMD dispatch targets that this processor has."""
    code = (
        "from numpy._core._multiarray_umath import __cpu_dispatch__ as d, "
        "__cpu_features__ as f; print(' '.join(x for x in d if f.get(x)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True,
                         text=True, check=True)  # fmt: skip
    return out.stdout.split()


def _digest(out) -> str:
    h = hashlib.sha256()
    paths = frame_paths(out)
    assert len(paths) >= 10
    for path in paths:
        frame = load_frame(path)
        for key in sorted(frame):
            h.update(key.encode())
            h.update(np.ascontiguousarray(frame[key]).tobytes())
    return h.hexdigest()


def test_a_thaw_is_the_same_with_numpys_simd_routines_off(tmp_path):
    targets = _found_targets()
    if not targets:
        pytest.skip("numpy found no SIMD dispatch target beyond its baseline here")
    digests = []
    for name, disable in (("on", None), ("off", " ".join(targets))):
        env = dict(os.environ)
        env.pop("NPY_DISABLE_CPU_FEATURES", None)
        if disable:
            env["NPY_DISABLE_CPU_FEATURES"] = disable
        out = tmp_path / name
        subprocess.run(cli_argv("run", SHED, "--out", out, "--quiet", *SETS), env=env,
                       check=True, timeout=CLI_TIMEOUT)  # fmt: skip
        digests.append(_digest(out))
    assert digests[0] == digests[1], f"NPY_DISABLE_CPU_FEATURES={' '.join(targets)}"
