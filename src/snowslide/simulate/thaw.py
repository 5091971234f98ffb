"""A run with the weather on: two clocks (DESIGN §7, §10).

While the snow rests, weather, heat, water, creep and glide advance in slow
steps (simulate.slow) of up to ``thermal.slow_step`` seconds, with a frame
every ``output.slow_frame_interval``. When a slow step sees an event (a bond
breaks, something moves), the run switches to dynamic steps in real time,
with a frame every ``output.frame_interval``, until the roof snow has been
slower than V_REST for REST_TIME (or MAX_EPISODE has passed); then it goes
back to the slow clock. Heat and water stand still during the seconds of a
dynamic episode. ``t`` in every frame is physical time.

``summary.json`` gains ``clock`` (physical seconds on each clock),
``releases`` (each block of >= RELEASE_PARTICLES particles that leaves the
roof: ``{t, particles, mass, air_c}``), ``slide_onset`` (``{t, air_c}`` when
1 % of the mass has left the roof) and per timeline entry ``air_c``,
``interface_water_kg``, ``released_kg`` and ``clock``. A checkpoint saves the
State, the clock and the loop's position, so a resumed run writes the same
frames bit for bit, from a checkpoint taken at a frame or between two (a stop
in the middle of a dynamic frame: the frame's last step is found again from
the episode's first, ``step_base``).

Before it steps, a thaw whose quiet start, slow clock or one dynamic episode
(up to MAX_EPISODE) would take more than ``simulation.max_steps`` steps is
refused with one line (simulate.safety); SIGINT/SIGTERM stop it within about a
second in every phase: settling, a slow step, a dynamic episode, whose frames
are stepped in calls of about a quarter of a second (simulate.calls).
"""

from __future__ import annotations

import math
import time
from concurrent.futures import Future, ThreadPoolExecutor
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.config import Scenario
from snowslide.config.weather import AirSeries
from snowslide.errors import Interrupted, RunError
from snowslide.io import checkpoint
from snowslide.io.frames import write_frame
from snowslide.physics.fracture import snap_back_note
from snowslide.progress import ProgressBar
from snowslide.scene import build_scene
from snowslide.simulate import folder, safety
from snowslide.simulate.calls import step_to
from snowslide.simulate.engine import Engine
from snowslide.simulate.settle import MAX_SETTLE, settle
from snowslide.simulate.signals import StopSignals
from snowslide.simulate.slow import (
    MAX_STEP,
    RELAX_STEPS,
    FragmentLabels,
    glide_step_limit,
    roof_motion,
    slow_step,
)
from snowslide.simulate.thermal import Thermal
from snowslide.simulate.threads import ThreadChoice
from snowslide.simulate.timestep import auto_dt

# at rest: the roof snow's bulk speed (slow.roof_motion: every block's centre
# of mass and 99 % of the mass, not the fastest grain: one grain dangling at
# the eave by a bond may swing for minutes) below V_REST for REST_TIME
V_REST = 0.005  # [m/s]
REST_TIME = 0.5  # [s]
MAX_EPISODE = 30.0  # [s] the longest dynamic episode before the slow clock resumes
RELEASE_PARTICLES = 10  # a released block: at least this many particles
ONSET_FRACTION = 0.01  # slide onset: this share of the mass off the roof


class ThawJob:
    """One weather run's loop (module docstring)."""

    def __init__(
        self, scenario: Scenario, out: Path, settle_first: bool, stop: StopSignals
    ) -> None:
        self.scenario, self.out, self.stop = scenario, out, stop
        scene = build_scene(scenario)
        sim = scenario.simulation
        model = scene.model
        self.threads = ThreadChoice(sim.threads, model.n)
        self.auto_dt = auto_dt(scene, sim.dt_safety)
        dt = self.auto_dt if sim.dt == "auto" else float(sim.dt)
        self._refuse_runaway(model.n, dt, settle_first)
        self.air = AirSeries(scenario.weather)
        self.thermal = Thermal(
            model, scenario.thermal, self.air, scenario.roof.cold_eave
        )
        self.thermal.start(scene.state)
        self.log = folder.run_log(out)
        settled = None
        if settle_first:
            self.log.info("settling (up to %g s of settling time)", MAX_SETTLE)
            stop.phase, stop.polled = "while settling", True
            settled = settle(model, scene.state, dt, stop)
        stop.phase, stop.polled = "while compiling the kernels", False
        stop.check()
        self.engine = Engine(model, scene.state, dt, thaw=True)
        self.engine.advance(0)  # compile outside the timed loop
        # the slow clock's fragments, labelled again only when a bond breaks
        self.labels = FragmentLabels(model)
        stop.phase = "before stepping"
        self.steps_per_frame = max(1, round(scenario.output.frame_interval / dt))
        self.chunk = 8  # steps of the next dynamic call (simulate.calls)
        if settled is not None:
            self.log.info("settled: %s", settled)
        self.log.info(
            "%d particles, %d bonds, dt = %.4g s, weather %s, %.1f h",
            model.n, model.bonds.n, dt, scenario.weather.model, sim.duration / 3600,
        )  # fmt: skip
        note = snap_back_note(model, self.engine.constants)
        if note is not None:  # bonds.fracture_energy not met: those break brittle
            self.log.warning(note)
        planned = math.ceil(sim.duration / scenario.output.slow_frame_interval) + 1
        self.summary = folder.new_summary(model, dt, planned)
        self.summary.update(clock={"slow_s": 0.0, "dynamic_s": 0.0}, releases=[])
        # wall seconds of stepping on each clock (the benchmark's split)
        self.summary["clock_wall"] = {"slow_s": 0.0, "dynamic_s": 0.0}
        self.summary["slide_onset"] = None
        self.released = np.zeros(model.n, dtype=bool)
        self.mode = "slow"
        self.frame_index = 0
        self.next_slow = 0.0  # [s] time of the next slow frame
        self.episode = (0.0, -1.0)  # (start, time at rest since; < 0: moving)
        self.stepping = 0.0

    def _refuse_runaway(self, n: int, dt: float, settle_first: bool) -> None:
        """RunError before any step when one dynamic episode, the slow clock
        or the quiet start would take more than ``simulation.max_steps``
        steps (an episode may last MAX_EPISODE, a quiet start less: a step
        too small for the one is too small for the other)."""
        sim = self.scenario.simulation
        safety.check_phase(
            math.ceil(MAX_EPISODE / dt - 1e-9), n, dt, sim.max_steps,
            f"for one dynamic episode of the thaw, of up to {MAX_EPISODE:g} s",
        )  # fmt: skip
        longest = min(self.scenario.thermal.slow_step, MAX_STEP)
        slow_steps = math.ceil(sim.duration / longest - 1e-9)
        safety.check_slow_clock(slow_steps, RELAX_STEPS, n, sim.duration, sim.max_steps)
        if settle_first:
            safety.check_quiet_start(n, dt, MAX_SETTLE, sim.max_steps)

    # -- bookkeeping -----------------------------------------------------
    def _meta(self) -> dict[str, Any]:
        st = self.engine.state
        return {
            "frame": self.frame_index - 1, "step": st.step, "rebuilds": st.rebuilds,
            "summary": self.summary, "time_base": st.time_base,
            "step_base": st.step_base, "mode": self.mode,
            "next_slow": self.next_slow, "episode": list(self.episode),
        }  # fmt: skip

    def restore(self, arrays, meta) -> None:
        st = self.engine.state
        st.restore(arrays)
        self.released[:] = arrays["released"]
        st.step, st.rebuilds = meta["step"], meta["rebuilds"]
        st.time_base, st.step_base = meta["time_base"], meta["step_base"]
        self.summary = meta["summary"]
        self.stepping = self.summary["stepping_time"]
        self.mode, self.next_slow = meta["mode"], meta["next_slow"]
        self.episode = tuple(meta["episode"])
        self.frame_index = meta["frame"] + 1
        self.engine.refresh_constants()

    def save_checkpoint(self, frame, wall0: float) -> None:
        self.finish(frame, wall0, complete=False)
        arrays = dict(self.engine.state.arrays(), released=self.released)
        try:
            checkpoint.save(self.out, arrays, self._meta())
        except OSError as exc:
            raise RunError(
                f"cannot write the checkpoint in {self.out}: {exc}"
            ) from None

    def finish(self, frame, wall0: float, complete: bool) -> None:
        st = self.engine.state
        folder.finish_summary(
            self.summary, frame, self.engine.model.n, st.step, self.engine.t,
            st.rebuilds, self.stepping, wall0, self.out, complete,
        )  # fmt: skip

    def _entry(self, frame, ke: float) -> dict[str, Any]:
        entry = folder.timeline_entry(frame, ke)
        model, st = self.engine.model, self.engine.state
        t = float(frame["t"])
        off = ~frame["on_roof"]
        entry.update(
            air_c=self.air.air_c(t),
            interface_water_kg=float(st.roof_water.sum()),
            released_kg=float(model.mass[off].sum()),
            clock=self.mode,
        )
        return entry

    def _releases(self, frame) -> None:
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
            self.summary["releases"].append({
                "t": t, "particles": int(size[f]),
                "mass": float(model.mass[members].sum()), "air_c": self.air.air_c(t),
            })  # fmt: skip
        self.released |= gone[labels]
        total = float(model.mass.sum())
        gone = float(model.mass[~on].sum())
        if self.summary["slide_onset"] is None and gone >= ONSET_FRACTION * total:
            self.summary["slide_onset"] = {"t": t, "air_c": self.air.air_c(t)}

    # -- the loop ----------------------------------------------------------
    def loop(self, wall0: float, progress: bool) -> dict[str, Any]:
        engine, out, sim = self.engine, self.out, self.scenario.simulation
        duration = sim.duration
        budget = safety.energy_budget(engine.model, engine.state)
        timeline = self.summary["timeline"]
        clock = self.summary["clock"]
        wall = self.summary["clock_wall"]
        slow_interval = self.scenario.output.slow_frame_interval
        dyn_steps = self.steps_per_frame
        with (
            ThreadPoolExecutor(max_workers=1) as writer,
            ProgressBar("thawing", "h", enabled=progress) as bar,
        ):
            stop = self.stop
            stop.defer()  # from here a signal stops the loop at its next check
            pending: list[Future] = []
            frame = engine.frame()

            def emit(frame):
                nonlocal pending
                ke = engine.kinetic_energy()
                pending.append(writer.submit(write_frame, out, self.frame_index, frame))
                self._releases(frame)
                timeline.append(self._entry(frame, ke))
                self.frame_index += 1
                pending = folder.drain_writes(pending, keep=2)

            checkpointed = self.frame_index
            if self.frame_index == 0:
                emit(frame)
                self.next_slow = slow_interval
            while engine.t < duration - 1e-9:
                if stop.requested:
                    self._stop(frame, wall0, pending, stop.requested)
                t = engine.t
                t0 = time.perf_counter()
                if self.mode == "slow":
                    limit = glide_step_limit(
                        engine.model, engine.state, engine.constants,
                        self.labels(engine.state),
                    )  # fmt: skip
                    dt = min(self.scenario.thermal.slow_step, limit,
                             self.next_slow - t, duration - t)  # fmt: skip
                    dt = max(dt, 1e-6)
                    res = self.threads.advance(partial(self._slow, dt), 1)
                    clock["slow_s"] += dt
                    self.stepping += time.perf_counter() - t0
                    wall["slow_s"] += time.perf_counter() - t0
                    self._check(frame, wall0, pending, budget)
                    if res.event:
                        self.mode = "dynamic"
                        self.episode = (engine.t, -1.0)
                        self.log.info(
                            "t = %.0f s (air %.2f C): %d bonds broke, speed %.3f m/s: "
                            "dynamic", engine.t, self.air.air_c(engine.t), res.broken,
                            res.speed,
                        )  # fmt: skip
                        frame = engine.frame()
                        emit(frame)
                    elif engine.t >= self.next_slow - 1e-6:
                        frame = engine.frame()
                        emit(frame)
                        self.next_slow += slow_interval
                else:
                    # the frame ends dyn_steps after the last one, counted
                    # from the episode's first step (the last set_time): a
                    # run resumed mid-frame ends the frame where it would have
                    st = engine.state
                    step0 = st.step
                    target = step0 + dyn_steps - (step0 - st.step_base) % dyn_steps
                    status, self.chunk, _ = step_to(
                        engine, self.threads, target, stop, self.chunk
                    )
                    clock["dynamic_s"] += (st.step - step0) * engine.dt
                    self.stepping += time.perf_counter() - t0
                    wall["dynamic_s"] += time.perf_counter() - t0
                    if status == 0 and stop.requested:  # mid-frame: the state now
                        self._stop(frame, wall0, pending, stop.requested)
                    if status != 0:
                        self._fail(frame, wall0, pending, safety.instability_message(
                            engine.t, engine.dt, self.auto_dt, status,
                            engine.kinetic_energy(), budget))  # fmt: skip
                    self._check(frame, wall0, pending, budget)
                    frame = engine.frame()
                    emit(frame)
                    self._after_dynamic_frame(frame["fragment"])
                bar.update(engine.t / 3600.0, duration / 3600.0)
                # checkpoint here, after the loop's own state has moved on
                # with the frame (next_slow, the episode): a resume from it
                # takes the same next step as the run it continues
                every = sim.checkpoint_every
                due = every and self.frame_index % every == 0
                if due and self.frame_index != checkpointed:
                    checkpointed = self.frame_index
                    folder.drain_writes(pending)
                    self.save_checkpoint(frame, wall0)
            folder.drain_writes(pending)
        self.finish(frame, wall0, complete=True)
        checkpoint.remove(out)
        self.log.info("finished: %s", folder.one_line(self.summary))
        return self.summary

    def _slow(self, dt: float, _n: int):
        return slow_step(self.engine, dt, self.thermal, self.labels)

    def _after_dynamic_frame(self, labels) -> None:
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
                self.log.warning("t = %.0f s: still moving after %.0f s; slow clock",
                                 t, MAX_EPISODE)  # fmt: skip
            self.mode = "slow"
            slow_interval = self.scenario.output.slow_frame_interval
            self.next_slow = (math.floor(t / slow_interval) + 1) * slow_interval
            self.log.info("t = %.1f s: at rest after %.1f s: slow", t, t - start)

    def _check(self, frame, wall0, pending, budget) -> None:
        ke = self.engine.kinetic_energy()
        if not math.isfinite(ke) or ke > budget:
            e = self.engine
            msg = safety.instability_message(e.t, e.dt, self.auto_dt, 0, ke, budget)
            self._fail(frame, wall0, pending, msg)

    def _fail(self, frame, wall0: float, pending, msg: str) -> None:
        folder.drain_writes(pending)
        self.finish(frame, wall0, complete=False)
        self.log.error(msg)
        raise RunError(msg)

    def _stop(self, frame, wall0: float, pending, signum: int) -> None:
        """Checkpoint at the last frame written and raise Interrupted. The
        state is taken back to that frame by resuming from it, so the
        checkpoint is the one of the last due frame, or the state now."""
        folder.drain_writes(pending)
        self.save_checkpoint(frame, wall0)
        msg = (
            f"interrupted (signal {signum}) at t = {self.engine.t:.1f} s, after "
            f"frame {self.frame_index - 1}; checkpoint saved. "
            f"Continue with: snowslide resume {self.out}"
        )
        self.log.warning(msg)
        raise Interrupted(msg)
