"""A run's one loop: the scenario's scene stepped frame by frame into its
folder (DESIGN §7).

Every run steps dynamic frames of ``output.frame_interval``; with the weather
on, its slow clock (simulate.thaw.SlowClock) takes slow steps between them
while the snow rests, and the loop switches between the two. Failure, stop,
checkpoint and finish exist once, here, for both:

- before it steps, a run whose dynamic frames, quiet start, slow clock or one
  dynamic episode would take more than ``simulation.max_steps`` steps is
  refused with one line (simulate.safety);
- SIGINT/SIGTERM stop it within about a second in every phase: settling, a
  slow step, a dynamic frame, whose steps go in calls of about a quarter of a
  second (simulate.calls); the checkpoint it saves is the state at the stop,
  so that ``snowslide resume`` writes the same frames bit for bit;
- an unstable step (kernel status, kinetic energy past the energy budget, a
  fragment whose velocity flips every step) stops the run with a message that
  names a stable step; the frames written so far are kept.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

from snowslide.config import Scenario
from snowslide.errors import Interrupted, RunError
from snowslide.io import checkpoint
from snowslide.io.frames import write_frame
from snowslide.physics.fracture import snap_back_note
from snowslide.progress import ProgressBar
from snowslide.scene import build_scene
from snowslide.simulate import folder, safety
from snowslide.simulate.calls import step_to
from snowslide.simulate.engine import Engine, SleepRule
from snowslide.simulate.settle import MAX_SETTLE, settle
from snowslide.simulate.signals import StopSignals
from snowslide.simulate.thaw import SlowClock
from snowslide.simulate.threads import ThreadChoice
from snowslide.simulate.timestep import auto_dt


class Job:
    """One run: engine, clocks, frame count, summary, log (module docstring)."""

    def __init__(
        self, scenario: Scenario, out: Path, settle_first: bool, stop: StopSignals
    ) -> None:
        """The engine at the first frame: ``settle_first``, from the pack's
        static equilibrium (simulate.settle)."""
        self.scenario, self.out, self.stop = scenario, out, stop
        scene = build_scene(scenario)
        sim = scenario.simulation
        model = scene.model
        self.threads = ThreadChoice(sim.threads, model.n)
        self.auto_dt = auto_dt(scene, sim.dt_safety)
        dt = self.auto_dt if sim.dt == "auto" else float(sim.dt)
        self.steps_per_frame = max(1, round(scenario.output.frame_interval / dt))
        # the isothermal run's frames; a thaw ends at simulation.duration
        self.n_frames = max(
            1, math.ceil(sim.duration / (self.steps_per_frame * dt) - 1e-9)
        )
        self.slow = SlowClock(scenario, model) if scenario.weather.on else None
        self._refuse_runaway(model.n, dt, settle_first)
        if self.slow is not None:
            self.slow.thermal.start(scene.state)
        self.log = folder.run_log(out)
        settled = None
        if settle_first:
            self.log.info("settling (up to %g s of settling time)", MAX_SETTLE)
            stop.phase, stop.polled = "while settling", True
            settled = settle(model, scene.state, dt, stop)
        stop.phase, stop.polled = "while compiling the kernels", False
        stop.check()
        rule = None
        if sim.sleep:
            rule = SleepRule(sim.sleep_speed, sim.sleep_force, sim.sleep_steps)
        self.engine = Engine(model, scene.state, dt, thaw=self.slow is not None,
                             sleep=rule)  # fmt: skip
        # particle-steps awake and in all (kernels.sleep) before this process
        self.particle_steps0 = (0, 0)
        self.engine.advance(0)  # compile (or load from cache) outside the timed loop
        if self.slow is not None:
            self.slow.attach(self.engine)
        stop.phase = "before stepping"
        if settled is not None:
            self.log.info("settled: %s", settled)
        self._log_start(model, dt)
        note = snap_back_note(model, self.engine.constants)
        if note is not None:  # bonds.fracture_energy not met: those break brittle
            self.log.warning(note)
        planned = self.n_frames + 1 if self.slow is None else self.slow.planned_frames()
        self.summary = folder.new_summary(model, dt, planned)
        if settled is not None:
            self.summary["settle"] = {
                "steps": settled.steps, "still": settled.still,
                "slid": settled.slid, "moved_m": settled.moved,
            }  # fmt: skip
        if self.slow is not None:
            self.summary.update(self.slow.summary_keys())
        self.frame_index = 0  # frames written
        self.stepping = 0.0  # wall seconds stepping
        # steps of the next dynamic call (simulate.calls), carried from frame
        # to frame: starting each frame at 8 again costs a scene of many
        # frames a second an extra short call a frame
        self.chunk = 8

    def _refuse_runaway(self, n: int, dt: float, settle_first: bool) -> None:
        """RunError before any step when the run's dynamic frames (isothermal),
        its slow clock or one dynamic episode (thaw), or its quiet start would
        take more than ``simulation.max_steps`` steps."""
        sim = self.scenario.simulation
        if self.slow is None:
            safety.check_step_count(
                self.n_frames * self.steps_per_frame, n, dt, sim.duration,
                sim.max_steps,
            )  # fmt: skip
        else:
            self.slow.refuse_runaway(self.scenario, n, dt)
        if settle_first:
            safety.check_quiet_start(n, dt, MAX_SETTLE, sim.max_steps)

    def _log_start(self, model, dt: float) -> None:
        sc, sim = self.scenario, self.scenario.simulation
        if self.slow is None:
            self.log.info(
                "%d particles, %d bonds, dt = %.4g s (%s), %d frames of %d steps",
                model.n, model.bonds.n, dt, sim.dt, self.n_frames + 1,
                self.steps_per_frame,
            )  # fmt: skip
        else:
            self.log.info(
                "%d particles, %d bonds, dt = %.4g s, weather %s, %.1f h",
                model.n, model.bonds.n, dt, sc.weather.model, sim.duration / 3600,
            )  # fmt: skip

    # -- checkpoints ---------------------------------------------------------
    def _meta(self) -> dict[str, Any]:
        st = self.engine.state
        meta = {
            "frame": self.frame_index - 1, "step": st.step, "rebuilds": st.rebuilds,
            "summary": self.summary, "time_base": st.time_base,
            "step_base": st.step_base,
        }  # fmt: skip
        if self.slow is not None:
            meta.update(self.slow.meta())
        return meta

    def restore(self, arrays, meta) -> None:
        """Put back a checkpoint's state and the loop's position (KeyError or
        ValueError when it does not fit this scenario)."""
        st = self.engine.state
        st.restore(arrays)
        st.step, st.rebuilds = meta["step"], meta["rebuilds"]
        st.time_base, st.step_base = meta["time_base"], meta["step_base"]
        self.summary = meta["summary"]
        self.stepping = self.summary["stepping_time"]
        steps = self.summary.get("particle_steps", {})
        self.particle_steps0 = (steps.get("awake", 0), steps.get("all", 0))
        self.frame_index = meta["frame"] + 1
        if self.slow is not None:
            self.slow.restore(arrays, meta)

    def save_checkpoint(self, frame, wall0: float) -> None:
        """Checkpoint the State now (at a frame, or mid-frame at a stop)."""
        self.finish(frame, wall0, complete=False)
        arrays = self.engine.state.arrays()
        if self.slow is not None:
            arrays = dict(arrays, **self.slow.arrays())
        try:
            checkpoint.save(self.out, arrays, self._meta())
        except OSError as exc:
            raise RunError(
                f"cannot write the checkpoint in {self.out}: {exc}"
            ) from None
        self.log.info(
            "checkpoint after frame %d (t = %.4f s)", self.frame_index - 1,
            self.engine.t,
        )  # fmt: skip

    def finish(self, frame, wall0: float, complete: bool) -> None:
        st = self.engine.state
        awake0, all0 = self.particle_steps0
        self.summary["particle_steps"] = {
            "awake": awake0 + self.engine.awake_steps,
            "all": all0 + self.engine.particle_steps,
        }
        folder.finish_summary(
            self.summary, frame, self.engine.model.n, st.step, self.engine.t,
            st.rebuilds, self.stepping, wall0, self.out, complete,
        )  # fmt: skip

    # -- the loop ------------------------------------------------------------
    def _done(self) -> bool:
        if self.slow is None:
            return self.frame_index > self.n_frames
        return self.engine.t >= self.scenario.simulation.duration - 1e-9

    def loop(self, wall0: float, progress: bool) -> dict[str, Any]:
        engine, out, slow = self.engine, self.out, self.slow
        every = self.scenario.simulation.checkpoint_every
        duration = self.scenario.simulation.duration
        budget = safety.energy_budget(engine.model, engine.state)
        timeline = self.summary["timeline"]
        what, unit = ("simulating", "frames") if slow is None else ("thawing", "h")
        with (
            ThreadPoolExecutor(max_workers=1) as writer,
            ProgressBar(what, unit, enabled=progress) as bar,
        ):
            stop = self.stop
            stop.defer()  # from here a signal stops the loop at its next check
            pending: list[Future] = []

            def emit(frame):
                nonlocal pending
                ke = engine.kinetic_energy()
                pending.append(writer.submit(write_frame, out, self.frame_index, frame))
                entry = folder.timeline_entry(frame, ke)
                if slow is not None:
                    slow.releases(frame, self.summary)
                    entry.update(slow.entry(frame))
                timeline.append(entry)
                self.frame_index += 1
                pending = folder.drain_writes(pending, keep=2)

            def fail(msg: str, last=None):
                """RunError(msg); the summary from ``last`` (the state just
                stepped) or the last frame written."""
                folder.drain_writes(pending)
                self.finish(frame if last is None else last, wall0, complete=False)
                self.log.error(msg)
                raise RunError(msg)

            frame = engine.frame()
            if self.frame_index == 0:
                emit(frame)
                if slow is not None:
                    slow.first_frame()
            checkpointed = self.frame_index
            while not self._done():
                if stop.requested:
                    self._stop(frame, wall0, pending, stop.requested)
                t0 = time.perf_counter()
                if slow is not None and not slow.dynamic:
                    res, dt = slow.step(self.threads, duration)
                    took = time.perf_counter() - t0
                    self.summary["clock"]["slow_s"] += dt
                    self.summary["clock_wall"]["slow_s"] += took
                    self.stepping += took
                    self._check_energy(fail, 0, budget)
                    if slow.frame_due(res):
                        if slow.dynamic:
                            self.log.info(
                                "t = %.0f s (air %.2f C): %d bonds broke, speed "
                                "%.3f m/s: dynamic", engine.t,
                                slow.air.air_c(engine.t), res.broken, res.speed,
                            )  # fmt: skip
                        frame = engine.frame()
                        emit(frame)
                else:
                    frame = self._dynamic_frame(frame, wall0, pending, fail, budget)
                    emit(frame)
                    if slow is not None:
                        slow.after_dynamic_frame(frame["fragment"], self.log)
                if slow is None:
                    bar.update(self.frame_index - 1, self.n_frames)
                else:
                    bar.update(engine.t / 3600.0, duration / 3600.0)
                # checkpoint here, after the loop's own state has moved on
                # with the frame (the slow clock's next frame, the episode): a
                # resume from it takes the same next step as the run it continues
                due = every and self.frame_index % every == 0
                if due and self.frame_index != checkpointed and not self._done():
                    checkpointed = self.frame_index
                    folder.drain_writes(pending)
                    self.save_checkpoint(frame, wall0)
            folder.drain_writes(pending)
        self.finish(frame, wall0, complete=True)
        checkpoint.remove(out)
        self.log.info("finished: %s", folder.one_line(self.summary))
        return self.summary

    def _dynamic_frame(self, frame, wall0, pending, fail, budget):
        """Step to the end of the dynamic frame (counted from the last
        set_time, ``step_base``: a run resumed mid-frame ends the frame where
        it would have) and check it; returns the new frame."""
        engine, st = self.engine, self.engine.state
        spf = self.steps_per_frame
        step0 = st.step
        target = step0 + spf - (step0 - st.step_base) % spf
        t0 = time.perf_counter()
        # the last step alone: the self-excitation check sees its change
        status = self._step_to(target - 1)
        v0, w0 = st.v.copy(), st.omega.copy()
        if status == 0 and not self.stop.requested:
            status = self._step_to(target)
        if self.slow is not None:
            self.summary["clock"]["dynamic_s"] += (st.step - step0) * engine.dt
            self.summary["clock_wall"]["dynamic_s"] += time.perf_counter() - t0
        if status == 0 and self.stop.requested:  # mid-frame: the state now
            self._stop(frame, wall0, pending, self.stop.requested)
        self._check_energy(fail, status, budget)
        frame = engine.frame()
        excited = safety.self_excited(
            engine.model, st, frame["fragment"], st.v - v0, st.omega - w0, engine.dt
        )
        if excited:
            fail(safety.self_excitation_message(
                engine.t, engine.dt, self.auto_dt, *excited), frame)  # fmt: skip
        return frame

    def _step_to(self, target: int) -> int:
        """Step until the state's step count is ``target`` or a stop is asked
        (simulate.calls.step_to). Returns the kernel status."""
        status, self.chunk, seconds = step_to(
            self.engine, self.threads, target, self.stop, self.chunk
        )
        self.stepping += seconds
        return status

    def _check_energy(self, fail, status: int, budget: float) -> None:
        e = self.engine
        ke = e.kinetic_energy()
        if status != 0 or not math.isfinite(ke) or ke > budget:
            fail(safety.instability_message(e.t, e.dt, self.auto_dt, status, ke,
                                            budget))  # fmt: skip

    def _stop(self, frame, wall0: float, pending, signum: int) -> None:
        """Save a checkpoint of the state now (at a frame or mid-frame) and
        raise Interrupted."""
        folder.drain_writes(pending)
        self.save_checkpoint(frame, wall0)
        of = f" of {self.n_frames}" if self.slow is None else ""
        msg = (
            f"interrupted (signal {signum}) at t = {self.engine.t:.3f} s, after "
            f"frame {self.frame_index - 1}{of}; checkpoint saved. "
            f"Continue with: snowslide resume {self.out}"
        )
        self.log.warning(msg)
        raise Interrupted(msg)
