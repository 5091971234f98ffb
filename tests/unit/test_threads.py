"""simulation.threads = 0 picks all cores or one, whichever steps faster now.

The stepping calls are fakes that take per_step[threads] seconds a step on a
virtual clock (simulate.threads reads time.perf_counter): a real sleep of a
few tens of microseconds overshoots by a millisecond on a loaded machine and
would time the wrong count."""

from __future__ import annotations

import os

import numba
import pytest

from snowslide.simulate import threads as th


class VirtualClock:
    """time.perf_counter for simulate.threads: advanced by the fake steps."""

    def __init__(self) -> None:
        self.now = 0.0

    def perf_counter(self) -> float:
        return self.now


CLOCK = VirtualClock()


def fake_step(per_step: dict[int, float], calls: list[int]):
    """A stepping call that takes per_step[threads] seconds a step."""

    def step(n: int) -> int:
        count = numba.get_num_threads()
        calls.append(count)
        CLOCK.now += per_step[count] * n
        return 0

    return step


@pytest.fixture
def restore_threads(monkeypatch):
    monkeypatch.setattr(th, "time", CLOCK)
    before = numba.get_num_threads()
    yield
    numba.set_num_threads(before)


needs_two = pytest.mark.skipif(
    min(os.cpu_count() or 1, numba.config.NUMBA_NUM_THREADS) < 2,
    reason="one core: nothing to choose",
)


@needs_two
def test_all_cores_are_kept_while_they_are_faster(restore_threads):
    choice = th.ThreadChoice(0, n_particles=10_000)
    top = choice.current
    calls: list[int] = []
    step = fake_step({top: 1e-4, 1: 3e-4}, calls)
    for _ in range(3 * th.PROBE_EVERY):
        choice.advance(step, 10)
    assert choice.current == top
    assert 1 in calls  # the other count was tried


@needs_two
def test_one_thread_is_taken_when_a_busy_core_slows_all_cores(restore_threads):
    choice = th.ThreadChoice(0, n_particles=10_000)
    calls: list[int] = []
    step = fake_step({choice.current: 5e-4, 1: 1e-4}, calls)
    for _ in range(2 * th.PROBE_EVERY):
        choice.advance(step, 10)
    assert choice.current == 1
    assert calls[-1] == 1


def test_a_fixed_count_or_a_small_scene_never_changes(restore_threads):
    for threads, n in ((1, 10_000), (0, th.SERIAL_BELOW - 1)):
        choice = th.ThreadChoice(threads, n_particles=n)
        calls: list[int] = []
        step = fake_step({1: 1e-5, 2: 1e-6}, calls)
        for _ in range(2 * th.PROBE_EVERY):
            choice.advance(step, 10)
        assert set(calls) == {1}


def counted_step(per_step: dict[int, float], steps: dict[int, int]):
    """fake_step that counts the steps taken at each thread count."""

    def step(n: int) -> int:
        count = numba.get_num_threads()
        steps[count] = steps.get(count, 0) + n
        CLOCK.now += per_step[count] * n
        return 0

    return step


@needs_two
def test_a_trial_steps_only_a_share_at_a_much_slower_count(restore_threads):
    # all cores 20x slower (a busy core): each trial call steps 1/PROBE_SHARE of
    # its steps there, not the whole call, and every step asked for is taken
    choice = th.ThreadChoice(0, n_particles=10_000)
    top = choice.current
    steps: dict[int, int] = {}
    n = 4 * th.PROBE_SHARE
    step = counted_step({top: 4e-4, 1: 2e-5}, steps)
    calls = 2 * th.PROBE_EVERY
    for _ in range(calls):
        assert choice.advance(step, n) == 0
    assert choice.current == 1  # switched in the first call
    assert sum(steps.values()) == calls * n
    trials = 2  # calls 0 and PROBE_EVERY
    assert steps[top] == trials * (n // th.PROBE_SHARE)


@needs_two
def test_a_trial_stops_at_a_failed_share(restore_threads):
    # a kernel status != 0 (an instability) ends the call: no more steps
    choice = th.ThreadChoice(0, n_particles=10_000)
    seen: list[int] = []

    def failing(n: int) -> int:
        seen.append(n)
        return 3

    assert choice.advance(failing, 4 * th.PROBE_SHARE) == 3
    assert seen == [4]


@needs_two
def test_a_short_first_call_does_not_put_off_the_first_trial(restore_threads):
    # the runner's first call is 8 steps (too few to share): the next call is
    # a trial, not the one PROBE_EVERY calls later
    choice = th.ThreadChoice(0, n_particles=10_000)
    top = choice.current
    steps: dict[int, int] = {}
    step = counted_step({top: 4e-4, 1: 2e-5}, steps)
    choice.advance(step, th.PROBE_SHARE // 2)
    n = 4 * th.PROBE_SHARE
    choice.advance(step, n)
    assert choice.current == 1
    assert steps[top] == th.PROBE_SHARE // 2 + n // th.PROBE_SHARE
