"""Sleeping snow: particles at rest on their support are not stepped.

A particle falls asleep after ``sleep_steps`` steps in a row in which it
passed the sleep test (:func:`quiet_now`): its speed and its spin's rim speed
below ``sleep_speed`` and the net force on it below ``sleep_force`` times its
weight. Asleep, pass 1 evaluates only the bonds it owns whose far end is
awake (that end needs their force) and pass 2 neither gathers, contacts nor
integrates it: it stands still with v = omega = 0, its springs, roof and
ground state as they were, and a guard keeps its last push.

It wakes at the next step when a particle near it fails the test (moves,
spins, or is out of balance): :func:`wake_neighbours` marks the bond
partners (intact, or broken and within reach), the Verlet row and, of a guard
that fails, the particles it held; :func:`apply_wakes` wakes them at the end
of the step, so no mark waits outside the State between calls (a checkpoint
holds all of it). The marks are stores of one value from any thread, read
only after the pass, so the result does not depend on the thread count. A neighbour
that fails the test also resets an awake particle's count: nothing falls
asleep beside snow that moves. What the kernels cannot see, the constants
changing with the thaw, the slow clock's creep and glide, the engine checks
(simulate.engine.Engine.check_sleepers): every sleeper is woken one step
short of its count, so one step tests its balance under the new laws and it
sleeps again or stays awake.

With ``sleep_speed`` 0 (the default) nothing sleeps and the passes take the
same arithmetic as without this module, bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from snowslide._jitcache import JIT, JIT_INLINE


@njit(**JIT_INLINE)
def quiet_now(v, omega, f, i, radius, weight, speed, force):
    """Whether particle i passes the sleep test after its step: |v| and
    |omega| r below ``speed`` [m/s] and |f| (the net force on it this step
    [N], 3-tuple) below ``force`` times its ``weight`` [N]."""
    s2 = speed * speed
    v2 = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1] + v[i, 2] * v[i, 2]
    w2 = (omega[i, 0] * omega[i, 0] + omega[i, 1] * omega[i, 1]
          + omega[i, 2] * omega[i, 2]) * radius[i] * radius[i]  # fmt: skip
    f2 = f[0] * f[0] + f[1] * f[1] + f[2] * f[2]
    fmax = force * weight
    return v2 < s2 and w2 < s2 and f2 < fmax * fmax


@njit(**JIT_INLINE)
def wake_neighbours(i, x, radius, skin, bond_ptr, bond_j, bond_i, in_ptr, in_bond,
                    intact, nl_ptr, nl_j, wake):  # fmt: skip
    """Mark for waking every particle that particle i, which failed the sleep
    test, can push: its bond partners (a broken bond's only while the pair is
    within contact reach plus the skin) and its Verlet row."""
    for q in range(bond_ptr[i], bond_ptr[i + 1]):
        b = np.uint64(q)
        j = np.uint64(bond_j[b])
        if intact[b] or _near(x, radius, skin, i, j):
            wake[j] = 1
    for q in range(in_ptr[i], in_ptr[i + 1]):
        b = np.uint64(in_bond[np.uint64(q)])
        j = np.uint64(bond_i[b])
        if intact[b] or _near(x, radius, skin, i, j):
            wake[j] = 1
    for q in range(nl_ptr[i], nl_ptr[i + 1]):
        wake[np.uint64(nl_j[np.uint64(q)])] = 1


@njit(**JIT_INLINE)
def _near(x, radius, skin, i, j):
    """Whether particles i and j are within contact reach plus ``skin``."""
    reach = radius[i] + radius[j] + skin
    d2 = (x[j, 0] - x[i, 0]) ** 2 + (x[j, 1] - x[i, 1]) ** 2 + (x[j, 2] - x[i, 2]) ** 2
    return d2 < reach * reach


@njit(**JIT, parallel=True)
def apply_wakes(state, work):
    """After a step: wake every marked particle (its count starts again) and
    clear the marks. Returns the number awake for the next step."""
    awake = state.awake
    quiet = state.quiet
    wake = work.wake
    n_awake = 0
    for i in prange(awake.shape[0]):
        if wake[i] != 0:
            wake[i] = 0
            quiet[i] = 0
            awake[i] = 1
        n_awake += np.int64(awake[i])
    return n_awake


@njit(**JIT, parallel=True)
def count_awake(state):
    """The number of particles awake."""
    awake = state.awake
    n_awake = 0
    for i in prange(awake.shape[0]):
        n_awake += np.int64(awake[i])
    return n_awake
