"""The engine: a Model, its State and a step, stepped by the compiled kernels.

This is the only caller of :mod:`snowslide.kernels`. The material constants
that follow the state (physics.constants) are evaluated when the engine is
made and again by :meth:`Engine.refresh_constants` after anything changes the
density or moisture.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from snowslide import analysis
from snowslide.constants import FRAME_FIELDS
from snowslide.kernels import containers as kc
from snowslide.kernels.step import advance, rebuild_now
from snowslide.model import Model
from snowslide.physics.constants import LawConstants, law_constants
from snowslide.scene import Scene
from snowslide.state import FRAMED, State


class SleepRule(NamedTuple):
    """When a particle sleeps (kernels.sleep): ``steps`` steps in a row with
    its speed and its spin's rim speed below ``speed`` [m/s] and the net force
    on it below ``force`` times its weight."""

    speed: float
    force: float
    steps: int


class Engine:
    """A running simulation.

    model     : :class:`Model` (fixed);  state : :class:`State` (stepped in place)
    dt        : the step [s]
    constants : physics.constants.LawConstants of the current state
    """

    def __init__(
        self,
        model: Model,
        state: State,
        dt: float,
        constants: LawConstants | None = None,
        guards_hold: bool = False,
        thaw: bool = False,
        sleep: SleepRule | None = None,
    ) -> None:
        """``constants``: law constants to use instead of evaluating them from
        the state (a lab holds its grips' bonds unbreakable this way);
        ``guards_hold``: no snow guard fails (the quiet start); ``thaw``: the
        state's temperatures are a thermal model's, which the freeze bonds
        follow (else, isothermal, they keep their materials' strength);
        ``sleep``: particles at rest sleep by this rule (kernels.sleep; None:
        every particle is stepped)."""
        self.model, self.state, self.dt = model, state, float(dt)
        self.thaw = thaw
        self.sleep = sleep
        # particle-steps taken awake, and all of them, since the engine began
        self.awake_steps = self.particle_steps = 0
        self._kmodel = kc.kernel_model(model, guards_hold=guards_hold)
        self._kparams = kc.kernel_params(model, self.dt, sleep)
        # scratch, by name
        self.work = kc.work_arrays(model.n, model.bonds.n, model.guards.n)
        self._kwork = kc.kernel_work(self.work)
        if constants is None:
            self.refresh_constants()
        else:
            self.constants = constants
            self._klaws = kc.kernel_laws(constants)
        # lists for the state's positions, from scratch (no springs carried
        # over), with the rebuild test's references (a resumed run puts back
        # its own with the rest of its state)
        state.nl_ptr = np.zeros(model.n + 1, dtype=np.int64)
        state.nl_j = np.zeros(0, dtype=np.int32)
        state.nl_hist = np.zeros((0, 3))
        self.rebuild_lists()

    @classmethod
    def from_scene(cls, scene: Scene, dt: float) -> Engine:
        return cls(scene.model, scene.state, dt)

    def refresh_constants(self) -> None:
        """Re-evaluate the laws of density, moisture and refreezing (Eq. 6,
        strengths, Eq. 10)."""
        st = self.state
        self.constants = law_constants(
            self.model, st.density, st.moisture, st.refrozen,
            st.contact_c if self.thaw else None,
        )  # fmt: skip
        self._klaws = kc.kernel_laws(self.constants)

    def advance(self, n_steps: int) -> int:
        """Run ``n_steps`` steps in compiled code; returns the kernel status.
        A guard that failed in them gets its time in ``state.guard_failed_t``."""
        st = self.state
        t0 = self.t
        res = advance(
            n_steps,
            self._kmodel,
            self._kparams,
            self._klaws,
            kc.kernel_state(st),
            self._kwork,
        )
        st.nl_ptr, st.nl_j, st.nl_hist = res.nl_ptr, res.nl_j, res.nl_hist
        st.nl_group, st.nl_reach2 = res.nl_group, res.nl_reach2
        st.step += res.steps
        st.rebuilds += res.rebuilds
        self.awake_steps += int(res.awake)
        self.particle_steps += int(res.steps) * self.model.n
        broke = self.work["guard_broke"]
        if broke.size and broke.max() >= 0:
            failed = broke >= 0
            st.guard_failed_t[failed] = t0 + broke[failed] * self.dt
            broke[:] = -1
        return int(res.status)

    def check_sleepers(self) -> None:
        """After anything the kernels cannot see has changed (the laws'
        constants, creep, glide): wake every sleeper one step short of its
        count, so the next step tests its balance under the change and it
        sleeps again or stays awake (kernels.sleep). Nothing without a sleep
        rule."""
        if self.sleep is None:
            return
        st = self.state
        asleep = st.awake == 0
        st.awake[asleep] = 1
        st.quiet[asleep] = max(self.sleep.steps - 1, 0)

    def rebuild_lists(self) -> None:
        """Rebuild the Verlet lists and the rebuild test's references now
        (advance rebuilds them when its test says so; a check of that test
        compares with lists built every step)."""
        st = self.state
        res = rebuild_now(self._kmodel, self._kparams, kc.kernel_state(st))
        st.nl_ptr, st.nl_j, st.nl_hist = res.nl_ptr, res.nl_j, res.nl_hist
        st.nl_group, st.nl_reach2 = res.nl_group, res.nl_reach2

    def set_time(self, t: float) -> None:
        """Put the physical clock at ``t`` [s] from the current step on (the
        slow clock's steps advance time without dynamic steps)."""
        self.state.time_base, self.state.step_base = float(t), self.state.step

    def parameters(self) -> dict[str, float]:
        """The scalars the kernels take (law parameters, dt, the sleep rule),
        by name."""
        return kc.param_values(self.model, self.dt, self.sleep)

    @property
    def t(self) -> float:
        """Physical time [s] (both clocks)."""
        st = self.state
        return st.time_base + (st.step - st.step_base) * self.dt

    def kinetic_energy(self) -> float:
        m, st = self.model, self.state
        return analysis.kinetic_energy(m.mass, st.v, m.inertia, st.omega)

    def frame(self) -> dict[str, np.ndarray]:
        """The DESIGN §8 frame arrays (copies) of the current state, in the
        order of constants.FRAME_FIELDS: the State's framed fields
        (state.FRAMED) as they are, the Model's radius and mass, the
        fragments, on_roof and the guards' arrays."""
        m, st = self.model, self.state
        made = {
            "radius": m.radius.copy(),
            "mass": m.mass.copy(),
            "fragment": analysis.fragments(m.n, m.bonds.i, m.bonds.j, st.intact),
            "on_roof": m.roof.covers(st.x),
        }
        arrays: dict[str, np.ndarray] = {"t": np.float64(self.t)}
        for name in FRAME_FIELDS:
            if name in made:
                arrays[name] = made[name]
            elif name in FRAMED:
                arrays[name] = getattr(st, name).copy()
        return {**arrays, **self.guard_arrays()}

    def guard_arrays(self) -> dict[str, np.ndarray]:
        """The guards' state for a frame (none without guards): the force of
        the snow on each ``guard_force`` (G, 3) [N], its magnitude
        ``guard_force_n``, its component down the slope ``guard_downslope_n``,
        ``guard_peak_n`` so far, ``guard_intact`` and ``guard_failed_t`` [s]."""
        g, st = self.model.guards, self.state
        if g.n == 0:
            return {}
        load = st.guard_load.copy()
        return {
            "guard_force": load,
            "guard_force_n": np.linalg.norm(load, axis=1),
            "guard_downslope_n": np.einsum("gk,gk->g", load, g.downslope),
            "guard_peak_n": st.guard_peak.copy(),
            "guard_intact": st.guard_intact.copy(),
            "guard_failed_t": st.guard_failed_t.copy(),
        }
