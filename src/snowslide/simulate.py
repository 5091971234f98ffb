"""The S2-S4 loop: steps the compiled kernels, writes frames and the summary.

This is the only caller of :mod:`snowslide.kernels`. A run folder holds
``scenario.toml`` (resolved), ``bonds.npz`` (the bond list), ``frames/`` and
``summary.json`` (DESIGN §8).
"""

from __future__ import annotations

import logging
import math
import os
import signal
import threading
import time
import zipfile
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from snowslide import analysis
from snowslide.config import Scenario, ScenarioError
from snowslide.io import checkpoint
from snowslide.io.frames import write_atomic, write_frame, write_json
from snowslide.physics.contact import restitution_damping_ratio
from snowslide.scene import Scene, build_scene

GRAVITY = 9.81  # [m/s^2]


class RunError(RuntimeError):
    """A run that cannot go on; the message is for the user."""


def stable_dt(scene: Scene, safety: float) -> float:
    """``safety * sqrt(m_min / k_max)``: k over bonds, contacts, roof and ground."""
    sc = scene.scenario
    k_max = max(
        float(scene.bonds.k_n.max()) if scene.bonds.n else 0.0,
        sc.contact.stiffness,
        sc.roof.stiffness,
        sc.ground.stiffness,
    )
    return safety * math.sqrt(float(scene.particles.mass.min()) / k_max)


@dataclass
class Engine:
    """Arrays of a running simulation, in the order the kernels take them."""

    scene: Scene
    dt: float
    params: np.ndarray
    arrays: dict[str, np.ndarray]
    step: int = 0
    rebuilds: int = 0

    @classmethod
    def from_scene(cls, scene: Scene, dt: float) -> Engine:
        from snowslide.kernels import step as ks  # numba loads on first use only

        sc = scene.scenario
        p, b, roof = scene.particles, scene.bonds, scene.roof
        params = np.zeros(ks.N_PARAMS)
        params[ks.P_DT] = dt
        params[ks.P_GZ] = -GRAVITY
        params[ks.P_LAMBDA] = sc.bonds.friction
        params[ks.P_CK] = sc.contact.stiffness
        params[ks.P_CZETA] = restitution_damping_ratio(sc.contact.restitution)
        params[ks.P_CMU] = sc.contact.friction
        params[ks.P_CKT] = sc.contact.tangential_ratio
        params[ks.P_RK] = sc.roof.stiffness
        params[ks.P_RZETA] = sc.roof.damping_ratio
        params[ks.P_RKT] = sc.roof.tangential_ratio
        params[ks.P_MUS] = float(sc.roof.mu_static)
        params[ks.P_MUK] = float(sc.roof.mu_kinetic)
        params[ks.P_GK] = sc.ground.stiffness
        params[ks.P_GZETA] = restitution_damping_ratio(sc.ground.restitution)
        params[ks.P_GMU] = sc.ground.friction
        params[ks.P_SKIN] = sc.contact.skin * float(p.radius.max())
        params[ks.P_SHEAR_RATIO] = sc.bonds.shear_ratio
        n, nb = p.n, b.n
        bond_ptr, in_ptr, in_bond = ks.bond_layout(n, b.i, b.j)
        a: dict[str, np.ndarray] = dict(
            x=p.x,
            v=p.v,
            omega=p.omega,
            radius=p.radius,
            mass=p.mass,
            inertia=p.inertia,
            adhesion=p.adhesion,
            roof_spring=p.roof_spring,
            roof_stuck=p.roof_stuck,
            roof_face=p.roof_face,
            ground_spring=p.ground_spring,
            force=np.zeros((n, 3)),
            torque=np.zeros((n, 3)),
            x_ref=p.x.copy(),
            shift=np.zeros(3),  # kernels.step.finish_pass: the rebuild test's c
            bond_i=b.i,  # for the fragments; the passes use bond_ptr
            bond_ptr=bond_ptr,
            bond_j=b.j,
            rest_length=b.rest_length,
            k_n=b.k_n,
            eta_n=b.eta_n,
            limit=b.limit,
            cohesion=b.cohesion,
            shear=b.shear,
            intact=b.intact,
            force_j=np.zeros((nb, 3), dtype=np.float32),  # kernels.forces.pair_pass
            torque_j=np.zeros((nb, 3), dtype=np.float32),
            in_ptr=in_ptr,
            in_bond=in_bond,
            origin=roof.origin,
            up=roof.up,
            across=roof.across,
            normal=roof.normal,
            length=roof.length,
            width=roof.width,
        )
        empty_ptr = np.zeros(n + 1, dtype=np.int64)
        nl = ks.build_neighbours(
            a["x"],
            a["radius"],
            params[ks.P_SKIN],
            bond_ptr,
            b.j,
            empty_ptr,
            np.zeros(0, dtype=np.int32),
            np.zeros((0, 3)),
        )
        a["nl_ptr"], a["nl_j"], a["nl_hist"] = nl
        return cls(scene=scene, dt=dt, params=params, arrays=a)

    def advance(self, n_steps: int) -> int:
        """Run ``n_steps`` steps in compiled code; returns the kernel status."""
        from snowslide.kernels import step as ks

        a = self.arrays
        done, status, rebuilds, *nl = ks.advance(
            n_steps, self.params, *(a[k] for k in _ADVANCE_ARGS)
        )
        a["nl_ptr"], a["nl_j"], a["nl_hist"] = nl
        self.step += done
        self.rebuilds += rebuilds
        return status

    @property
    def t(self) -> float:
        return self.step * self.dt

    def mutable_arrays(self) -> dict[str, np.ndarray]:
        """The arrays a step changes: with the scene, the whole state."""
        return {k: self.arrays[k] for k in MUTABLE}

    def restore(self, arrays: dict[str, np.ndarray], step: int, rebuilds: int) -> None:
        """Put back a checkpoint's arrays (exact copies) and counters."""
        for k in MUTABLE:
            if k not in arrays:
                raise RunError(f"checkpoint lacks {k!r}: written by another version?")
            if k.startswith("nl_"):
                self.arrays[k] = np.ascontiguousarray(arrays[k])
            else:
                if arrays[k].shape != self.arrays[k].shape:
                    raise RunError(f"checkpoint's {k!r} does not fit this scenario")
                self.arrays[k][...] = arrays[k]
        self.step, self.rebuilds = step, rebuilds

    def kinetic_energy(self) -> float:
        a = self.arrays
        return analysis.kinetic_energy(a["mass"], a["v"], a["inertia"], a["omega"])


# what a step changes (the rest follows from the scenario and its seed)
MUTABLE = (
    "x v omega roof_spring roof_stuck roof_face ground_spring x_ref shift shear "
    "intact nl_ptr nl_j nl_hist"
).split()

_ADVANCE_ARGS = (
    "x v omega radius mass inertia adhesion roof_spring roof_stuck roof_face "
    "ground_spring force torque x_ref shift bond_ptr bond_j rest_length k_n eta_n "
    "limit cohesion shear intact force_j torque_j in_ptr in_bond origin up across "
    "normal length width nl_ptr nl_j nl_hist"
).split()


def frame_arrays(engine: Engine) -> dict[str, np.ndarray]:
    """The DESIGN §8 frame arrays (copies) of the engine's current state."""
    a, scene = engine.arrays, engine.scene
    labels = analysis.fragments(len(a["x"]), a["bond_i"], a["bond_j"], a["intact"])
    return {
        "t": np.float64(engine.t),
        "x": a["x"].copy(),
        "v": a["v"].copy(),
        "omega": a["omega"].copy(),
        "radius": a["radius"].copy(),
        "mass": a["mass"].copy(),
        "density": scene.particles.density.copy(),
        "moisture": scene.particles.moisture.copy(),
        "fragment": labels,
        "on_roof": analysis.on_roof(a["x"], scene.roof),
        "intact": a["intact"].copy(),
    }


def timeline_entry(
    frame: dict[str, np.ndarray], kinetic_energy: float
) -> dict[str, Any]:
    n = len(frame["x"])
    return {
        "t": float(frame["t"]),
        "bonds": int(frame["intact"].sum()),
        "fragments": int(frame["fragment"].max() + 1) if n else 0,
        "off_roof": float(1.0 - frame["on_roof"].mean()) if n else 0.0,
        "kinetic_energy": kinetic_energy,
    }


def prepare_out(out: str | Path, force: bool) -> Path:
    """Create the run folder; refuse a non-empty one unless ``force``."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise RunError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise RunError(
            f"--out {out}: folder is not empty; pass --force to overwrite it"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write_test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise RunError(
            f"--out {out}: cannot write there ({exc.strerror or exc})"
        ) from None
    if force:
        for old in [
            *(out / "frames").glob("*.npz"),
            out / "checkpoint.npz",
            out / "summary.json",
            out / "run.log",
        ]:
            old.unlink(missing_ok=True)
    return out


def run(
    scenario: Scenario | None = None,
    out: str | Path = "out",
    *,
    force: bool = False,
    progress: bool = False,
) -> dict[str, Any]:
    """Simulate a scenario into the run folder ``out``; returns the summary."""
    wall0 = time.perf_counter()
    scenario = (scenario or Scenario()).resolved()
    out = prepare_out(out, force)
    write_atomic(
        out / "scenario.toml", lambda fh: fh.write(scenario.to_toml()), binary=False
    )
    job = _Job.start(scenario, out)
    b = job.engine.scene.bonds
    write_atomic(
        out / "bonds.npz",
        lambda fh: np.savez(fh, bond_i=b.i, bond_j=b.j, rest_length=b.rest_length),
    )
    return job.loop(first_frame=0, wall0=wall0, progress=progress)


def resume(out: str | Path, *, progress: bool = False) -> dict[str, Any]:
    """Continue an interrupted run from its last checkpoint (bit for bit)."""
    wall0 = time.perf_counter()
    out = Path(out)
    try:
        scenario = Scenario.from_toml(out / "scenario.toml").resolved()
    except ScenarioError as exc:
        raise RunError(f"{out}: not a resumable run folder ({exc})") from None
    try:
        state = checkpoint.load(out)
    except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
        raise RunError(
            f"{out}: checkpoint.npz is unreadable ({exc}); start the run again "
            f"with snowslide run"
        ) from None
    if state is None:
        raise RunError(
            f"{out}: no checkpoint to resume from (the run was stopped before its "
            f"first checkpoint); start it again with snowslide run"
        )
    arrays, meta = state
    job = _Job.start(scenario, out)
    job.engine.restore(arrays, meta["step"], meta["rebuilds"])
    job.summary = meta["summary"]
    job.stepping = meta["summary"]["stepping_time"]
    job.log.info("resumed at frame %d, t = %.4f s", meta["frame"], job.engine.t)
    return job.loop(first_frame=meta["frame"] + 1, wall0=wall0, progress=progress)


class Interrupted(RunError):
    """The run was stopped by SIGINT/SIGTERM after saving a checkpoint."""


@dataclass
class _Job:
    """One run's loop state: engine, frame counts, summary, log."""

    engine: Engine
    out: Path
    steps_per_frame: int
    n_frames: int
    auto_dt: float
    checkpoint_every: int
    summary: dict[str, Any]
    log: logging.Logger
    stepping: float = 0.0

    @classmethod
    def start(cls, scenario: Scenario, out: Path) -> _Job:
        scene = build_scene(scenario)
        sim = scenario.simulation
        _set_threads(sim.threads, scene.particles.n)
        auto_dt = stable_dt(scene, sim.dt_safety)
        dt = auto_dt if sim.dt == "auto" else float(sim.dt)
        steps_per_frame = max(1, round(scenario.output.frame_interval / dt))
        n_frames = max(1, math.ceil(sim.duration / (steps_per_frame * dt) - 1e-9))
        engine = Engine.from_scene(scene, dt)
        engine.advance(0)  # compile (or load from cache) outside the timed loop
        summary: dict[str, Any] = {
            "particles": scene.particles.n,
            "bonds_initial": scene.bonds.n,
            "bonds_final": scene.bonds.n,
            "steps": 0,
            "dt": dt,
            "sim_time": 0.0,
            "wall_time": 0.0,
            "stepping_time": 0.0,
            "fragments_final": 1,
            "fraction_off_roof": 0.0,
            "complete": False,
            "frames": 0,
            "frames_planned": n_frames + 1,
            "timeline": [],
        }
        log = _run_log(out)
        log.info(
            "%d particles, %d bonds, dt = %.4g s (%s), %d frames of %d steps",
            scene.particles.n,
            scene.bonds.n,
            dt,
            sim.dt,
            n_frames + 1,
            steps_per_frame,
        )
        return cls(
            engine,
            out,
            steps_per_frame,
            n_frames,
            auto_dt,
            sim.checkpoint_every,
            summary,
            log,
        )

    def loop(self, first_frame: int, wall0: float, progress: bool) -> dict[str, Any]:
        engine, out = self.engine, self.out
        budget = _energy_budget(engine.scene)
        stop = _StopSignals()
        timeline = self.summary["timeline"]
        with (
            ThreadPoolExecutor(max_workers=1) as writer,
            _progress(progress, self.n_frames) as bar,
            stop,
        ):
            pending: list[Future] = []
            frame = frame_arrays(engine)
            if first_frame == 0:
                pending.append(writer.submit(write_frame, out, 0, frame))
                timeline.append(timeline_entry(frame, engine.kinetic_energy()))
                first_frame = 1
            bar(first_frame - 1)
            for index in range(first_frame, self.n_frames + 1):
                t0 = time.perf_counter()
                status = engine.advance(self.steps_per_frame)
                self.stepping += time.perf_counter() - t0
                ke = engine.kinetic_energy()
                if status != 0 or not math.isfinite(ke) or ke > budget:
                    _drain(pending)
                    self.finish(frame, wall0, complete=False)
                    msg = _instability_message(engine, self.auto_dt, status, ke, budget)
                    self.log.error(msg)
                    raise RunError(msg)
                frame = frame_arrays(engine)
                pending.append(writer.submit(write_frame, out, index, frame))
                timeline.append(timeline_entry(frame, ke))
                bar(index)
                pending = _drain(pending, keep=2)
                last = index == self.n_frames
                due = self.checkpoint_every and index % self.checkpoint_every == 0
                if stop.requested or (due and not last):
                    _drain(pending)
                    self.save_checkpoint(index, frame, wall0)
                if stop.requested:
                    msg = (
                        f"interrupted (signal {stop.requested}) at "
                        f"t = {engine.t:.3f} s, "
                        f"frame {index} of {self.n_frames}; checkpoint saved. "
                        f"Continue with: snowslide resume {out}"
                    )
                    self.log.warning(msg)
                    raise Interrupted(msg)
            _drain(pending)
        self.finish(frame, wall0, complete=True)
        checkpoint.remove(out)
        self.log.info("finished: %s", _one_line(self.summary))
        return self.summary

    def save_checkpoint(self, index: int, frame, wall0: float) -> None:
        self.finish(frame, wall0, complete=False)
        try:
            self._save(index)
        except OSError as exc:
            msg = f"cannot write the checkpoint in {self.out}: {exc}"
            raise RunError(msg) from None
        self.log.info("checkpoint at frame %d (t = %.4f s)", index, self.engine.t)

    def _save(self, index: int) -> None:
        checkpoint.save(
            self.out,
            self.engine.mutable_arrays(),
            {
                "frame": index,
                "step": self.engine.step,
                "rebuilds": self.engine.rebuilds,
                "summary": self.summary,
            },
        )

    def finish(self, frame, wall0: float, complete: bool) -> None:
        _finish(
            self.summary, self.engine, frame, self.stepping, wall0, self.out, complete
        )


def _one_line(summary: dict[str, Any]) -> str:
    keys = (
        "steps",
        "sim_time",
        "stepping_time",
        "fraction_off_roof",
        "fragments_final",
        "blocks_final",
    )
    return ", ".join(f"{k} = {summary.get(k)}" for k in keys)


def _run_log(out: Path) -> logging.Logger:
    """A logger writing to ``DIR/run.log`` (appending: a resumed run adds to it)."""
    log = logging.getLogger(f"snowslide.run.{out.resolve()}")
    log.setLevel(logging.INFO)
    log.propagate = False
    for h in list(log.handlers):
        log.removeHandler(h)
        h.close()
    handler = logging.FileHandler(out / "run.log", encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(handler)
    return log


class _StopSignals:
    """Turns SIGINT/SIGTERM into a flag the loop checks after each frame."""

    def __init__(self) -> None:
        self.requested = 0
        self._old: dict[int, Any] = {}

    def _handle(self, signum, _frame) -> None:
        if self.requested:  # a second Ctrl-C: stop now (frames are atomic)
            raise KeyboardInterrupt
        self.requested = signum

    def __enter__(self) -> _StopSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)


def _finish(summary, engine, frame, stepping, wall0, out, complete) -> None:
    figures = analysis.block_figures(frame["fragment"])
    summary.update(
        steps=engine.step,
        sim_time=engine.t,
        stepping_time=stepping,
        bonds_final=int(frame["intact"].sum()),
        fragments_final=figures["fragments"],
        fraction_off_roof=float(1.0 - frame["on_roof"].mean()),
        complete=complete,
        frames=len(summary["timeline"]),
        blocks_final=figures["blocks"],
        block_sizes_final=figures["block_sizes"],
        single_particles_final=figures["single_particles"],
        neighbour_rebuilds=engine.rebuilds,
        particle_steps_per_second=(
            engine.scene.particles.n * engine.step / stepping if stepping > 0 else 0.0
        ),
    )
    summary["wall_time"] = time.perf_counter() - wall0
    try:
        write_json(Path(out) / "summary.json", summary)
    except OSError as exc:
        raise RunError(f"cannot write {Path(out) / 'summary.json'}: {exc}") from None


def _drain(pending: list[Future], keep: int = 0) -> list[Future]:
    """Wait for all but the last ``keep`` frame writes; re-raise their errors."""
    while len(pending) > keep:
        fut = pending.pop(0)
        try:
            fut.result()
        except OSError as exc:
            raise RunError(f"cannot write frame: {exc}") from None
    return pending


def _energy_budget(scene: Scene) -> float:
    """Kinetic energy no stable run can exceed: 2x the potential energy to the ground.

    All energy comes from gravity (bonds start at rest length), so kinetic
    energy above the pack's whole drop to z = 0 means the integrator made it.
    """
    p = scene.particles
    return (
        2.0 * float(np.sum(p.mass * GRAVITY * np.maximum(p.x[:, 2], p.radius))) + 1e-9
    )


def _instability_message(
    engine: Engine, auto_dt: float, status: int, ke: float, budget: float
) -> str:
    what = (
        "went non-finite"
        if status != 0 or not math.isfinite(ke)
        else (
            f"gained kinetic energy {ke:.3g} J > {budget:.3g} J that gravity can supply"
        )
    )
    suggestion = min(0.5 * engine.dt, auto_dt)
    return (
        f"simulation {what} at t = {engine.t:.4f} s with simulation.dt = "
        f"{engine.dt:.3g} s: the step is unstable for these stiffnesses and masses; "
        f"a stable step is simulation.dt = {suggestion:.3g} (or 'auto'). "
        f"Frames written so far are kept."
    )


SERIAL_BELOW = 1_000  # particles: below this, starting threads costs more than it gains


def _set_threads(threads: int, n_particles: int) -> None:
    """``simulation.threads``; 0 means all cores, or one for a small scene."""
    import numba

    from snowslide import kernels  # noqa: F401  (sets the threading layer)

    if threads:
        n = threads
    else:
        n = 1 if n_particles < SERIAL_BELOW else (os.cpu_count() or 1)
    numba.set_num_threads(max(1, min(n, numba.config.NUMBA_NUM_THREADS)))


class _progress:
    """A rich progress bar over frames, or nothing."""

    def __init__(self, enabled: bool, total: int) -> None:
        self.enabled, self.total = enabled, total

    def __enter__(self):
        if not self.enabled:
            return lambda i: None
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._p = Progress(
            "[bold]simulating",
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            transient=False,
        )
        self._p.__enter__()
        task = self._p.add_task("frames", total=self.total)
        return lambda i: self._p.update(task, completed=i)

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self._p.__exit__(*exc)
