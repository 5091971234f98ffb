"""The slow clock of a run with the weather on (DESIGN §7, §10): the part of
the run loop (simulate.job) that a thaw adds.

While the snow rests, weather, heat, water, creep and glide advance in slow
steps (simulate.slow) of up to ``thermal.slow_step`` seconds, with a frame
every ``output.slow_frame_interval``. When a slow step sees an event (a bond
breaks, something moves), the run switches to dynamic steps in real time,
with a frame every ``output.frame_interval``, until the roof snow has been
slower than V_REST for REST_TIME (or MAX_EPISODE has passed); then it goes
back to the slow clock. Heat and water stand still during the seconds of a
dynamic episode. ``t`` in every frame is physical time.

``summary.json`` gains ``clock`` (physical seconds on each clock),
``clock_wall`` (wall seconds stepping on each), ``releases`` (each block of
>= RELEASE_PARTICLES particles that leaves the roof: ``{t, particles, mass,
air_c}``), ``slide_onset`` (``{t, air_c}`` when 1 % of the mass has left the
roof) and per timeline entry ``air_c``, ``interface_water_kg``,
``released_kg`` and ``clock``. Its checkpoint part is the clock's mode, the
next slow frame's time, the episode and which particles have left; with the
State's ``time_base`` and ``step_base`` a resumed run takes the same next
step as the run it continues, from a checkpoint taken at a frame or between
two (a stop in the middle of a dynamic frame: the frame's last step is found
again from the episode's first, ``step_base``).
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any

import numpy as np

from snowslide.config import Scenario
from snowslide.config.weather import AirSeries
from snowslide.simulate import safety
from snowslide.simulate.slow import (
    MAX_STEP,
    RELAX_STEPS,
    FragmentLabels,
    glide_step_limit,
    roof_motion,
    slow_step,
)
from snowslide.simulate.thermal import Thermal

# at rest: the roof snow's bulk speed (slow.roof_motion: every block's centre
# of mass and 99 % of the mass, not the fastest grain: one grain dangling at
# the eave by a bond may swing for minutes) below V_REST for REST_TIME
V_REST = 0.005  # [m/s]
REST_TIME = 0.5  # [s]
MAX_EPISODE = 30.0  # [s] the longest dynamic episode before the slow clock resumes
RELEASE_PARTICLES = 10  # a released block: at least this many particles
ONSET_FRACTION = 0.01  # slide onset: this share of the mass off the roof


class SlowClock:
    """The weather's part of one run (module docstring): its air, heat and
    water, the slow step, the switch between clocks and the releases."""

    def __init__(self, scenario: Scenario, model) -> None:
        self.scenario = scenario
        self.air = AirSeries(scenario.weather)
        self.thermal = Thermal(
            model, scenario.thermal, self.air, scenario.roof.cold_eave
        )
        self.released = np.zeros(model.n, dtype=bool)
        self.mode = "slow"
        self.next_slow = 0.0  # [s] time of the next slow frame
        self.episode = (0.0, -1.0)  # (start, time at rest since; < 0: moving)
        self.labels: FragmentLabels | None = None
        self.engine: Any = None

    @staticmethod
    def refuse_runaway(scenario: Scenario, n: int, dt: float) -> None:
        """RunError before any step when one dynamic episode or the slow clock
        would take more than ``simulation.max_steps`` steps (an episode may
        last MAX_EPISODE)."""
        sim = scenario.simulation
        safety.check_phase(
            math.ceil(MAX_EPISODE / dt - 1e-9), n, dt, sim.max_steps,
            f"for one dynamic episode of the thaw, of up to {MAX_EPISODE:g} s",
        )  # fmt: skip
        longest = min(scenario.thermal.slow_step, MAX_STEP)
        slow_steps = math.ceil(sim.duration / longest - 1e-9)
        safety.check_slow_clock(slow_steps, RELAX_STEPS, n, sim.duration, sim.max_steps)

    def attach(self, engine) -> None:
        """Step ``engine`` from now on; its fragments are labelled again only
        when a bond breaks."""
        self.engine = engine
        self.labels = FragmentLabels(engine.model)

    def planned_frames(self) -> int:
        sim, out = self.scenario.simulation, self.scenario.output
        return math.ceil(sim.duration / out.slow_frame_interval) + 1

    def summary_keys(self) -> dict[str, Any]:
        return {
            "clock": {"slow_s": 0.0, "dynamic_s": 0.0},
            "clock_wall": {"slow_s": 0.0, "dynamic_s": 0.0},
            "releases": [],
            "slide_onset": None,
        }

    # -- the two clocks ----------------------------------------------------
    @property
    def dynamic(self) -> bool:
        return self.mode == "dynamic"

    def first_frame(self) -> None:
        self.next_slow = self.scenario.output.slow_frame_interval

    def step(self, threads, duration: float):
        """One slow step, up to the next slow frame or the end; returns
        (its result (simulate.slow.SlowResult), its physical seconds)."""
        engine = self.engine
        t = engine.t
        limit = glide_step_limit(
            engine.model, engine.state, engine.constants, self.labels(engine.state)
        )
        dt = min(self.scenario.thermal.slow_step, limit, self.next_slow - t,
                 duration - t)  # fmt: skip
        dt = max(dt, 1e-6)
        return threads.advance(partial(self._slow, dt), 1), dt

    def _slow(self, dt: float, _n: int):
        return slow_step(self.engine, dt, self.thermal, self.labels)

    def frame_due(self, res) -> bool:
        """Whether the slow step just taken ends with a frame: an event (which
        also switches to the dynamic clock), or the next slow frame's time."""
        engine = self.engine
        if res.event:
            self.mode = "dynamic"
            self.episode = (engine.t, -1.0)
            return True
        if engine.t >= self.next_slow - 1e-6:
            self.next_slow += self.scenario.output.slow_frame_interval
            return True
        return False

    def after_dynamic_frame(self, labels, log) -> None:
        """Back to the slow clock once the roof snow has rested REST_TIME, or
        after MAX_EPISODE."""
        engine = self.engine
        t = engine.t
        bulk = roof_motion(engine.model, engine.state, labels).bulk
        start, rest = self.episode
        if bulk < V_REST:
            rest = t if rest < 0 else rest
        else:
            rest = -1.0
        self.episode = (start, rest)
        done = rest >= 0 and t - rest >= REST_TIME - 1e-9
        if done or t - start >= MAX_EPISODE:
            if not done:
                log.warning("t = %.0f s: still moving after %.0f s; slow clock",
                            t, MAX_EPISODE)  # fmt: skip
            self.mode = "slow"
            slow_interval = self.scenario.output.slow_frame_interval
            self.next_slow = (math.floor(t / slow_interval) + 1) * slow_interval
            log.info("t = %.1f s: at rest after %.1f s: slow", t, t - start)

    # -- what the frames record -------------------------------------------
    def entry(self, frame) -> dict[str, Any]:
        """A timeline entry's thaw keys."""
        model, st = self.engine.model, self.engine.state
        off = ~frame["on_roof"]
        return {
            "air_c": self.air.air_c(float(frame["t"])),
            "interface_water_kg": float(st.roof_water.sum()),
            "released_kg": float(model.mass[off].sum()),
            "clock": self.mode,
        }

    def releases(self, frame, summary) -> None:
        """Record blocks that have left the roof since the last frame."""
        model = self.engine.model
        labels, on = frame["fragment"], frame["on_roof"]
        t = float(frame["t"])
        n_frag = int(labels.max()) + 1 if len(labels) else 0
        size = np.bincount(labels, minlength=n_frag)
        off = np.bincount(labels, weights=(~on).astype(float), minlength=n_frag)
        fresh = np.bincount(
            labels, weights=(~self.released).astype(float), minlength=n_frag
        )
        # a fragment has left once most of it is off the roof; it is a new
        # release if most of it had not left before (a block that breaks up
        # on the way down is one release)
        gone = off > 0.5 * size
        new = gone & (fresh > 0.5 * size)
        for f in np.nonzero(new & (size >= RELEASE_PARTICLES))[0]:
            members = labels == f
            summary["releases"].append({
                "t": t, "particles": int(size[f]),
                "mass": float(model.mass[members].sum()), "air_c": self.air.air_c(t),
            })  # fmt: skip
        self.released |= gone[labels]
        total = float(model.mass.sum())
        gone = float(model.mass[~on].sum())
        if summary["slide_onset"] is None and gone >= ONSET_FRACTION * total:
            summary["slide_onset"] = {"t": t, "air_c": self.air.air_c(t)}

    # -- checkpoints ---------------------------------------------------------
    def meta(self) -> dict[str, Any]:
        return {"mode": self.mode, "next_slow": self.next_slow,
                "episode": list(self.episode)}  # fmt: skip

    def arrays(self) -> dict[str, np.ndarray]:
        return {"released": self.released}

    def restore(self, arrays, meta) -> None:
        self.released[:] = arrays["released"]
        self.mode, self.next_slow = meta["mode"], meta["next_slow"]
        self.episode = tuple(meta["episode"])
        self.engine.refresh_constants()
