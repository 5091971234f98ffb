"""The State: what a step changes (DESIGN §2, STYLE §2).

Particles' motion and material state, the bonds' shear springs and intact
flags, the roof and ground stick springs, the Verlet lists with their contact
history, and the counters. A checkpoint saves exactly the State; a frame is a
view of it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

# the fragments of the rebuild test when there are none (kernels.groups)
NO_GROUPS: dict[str, NDArray] = {
    "nl_group": np.zeros(0, dtype=np.int32),
    "nl_reach2": np.zeros(0),
}
# cells of the heat profile inside a particle at the roof or the air
# (simulate.thermal); a checkpoint from before them gets none (SIDE_NONE: the
# thermal model lays a profile at the particle's temperature next step)
HEAT_CELLS = 4
NO_PROFILE = ("heat_cells", "heat_side")


@dataclass(slots=True)
class State:
    """Snow particles and bonds as structures of arrays, SI units.

    x, v, omega   : (N, 3) float64  [m], [m/s], [rad/s]
    density       : (N,)   float64  [kg/m^3]
    moisture      : (N,)   float64  [-] liquid water fraction in [0, 1]
    temperature   : (N,)   float64  [degC], <= 0
    shear         : (B, 3) float64  [m] bond shear springs u_s; a broken bond's
                                    slot holds its pair's contact spring
    intact        : (B,)   bool     False once broken, for good
    damage        : (B,)   float64  [-] a bond's softening past its peak: its
                                    springs are (1 - damage) k_n in tension
                                    and (1 - damage) k_s (physics.bonds.
                                    softening_law); 0 under the brittle law
    bond_rest     : (B,)   float64  [m] rest length now: L0 of the Model less
                                    the creep of its Maxwell dashpot (DESIGN §10)
    roof_spring   : (N, 3) float64  [m] stick-slip spring of the roof contact
    roof_stuck    : (N,)   int8     1 while static friction holds
    roof_face     : (N,)   int32    face of the current roof contact, -1: none
    roof_state    : (N,)   int8     its interface: physics.roof DRY, ADHERED,
                                    FROZEN, WET
    ground_spring : (N, 3) float64  [m] tangential spring of the ground contact
    ground_dent   : (N,)   float64  [m] compaction of the snow cover under it
    x_ref         : (N, 3) float64  [m] positions at the last neighbour build
    shift         : (3,)   float64  [m] the rebuild test's reference shift
    nl_ptr        : (N + 1,) int64  Verlet rows: pairs never bonded within
    nl_j          : (P,)   int32    r_i + r_j + skin (CSR, sorted)
    nl_hist       : (P, 3) float64  [m] their tangential springs
    nl_group      : (N,) int32      fragment of each particle at that build, for
                                    the rebuild test (kernels.groups); empty:
                                    one fragment, the global test
    nl_reach2     : (F,) float64    [m^2] each fragment's bound on |dx - shift|^2
    heat          : (N,)   float64  [J] enthalpy relative to ice at 0 degC
                                    (physics.thermal); with snow_mass it gives
                                    temperature and moisture (weather on)
    heat_cells    : (N, C) float64  [J] a profile of that enthalpy in C =
                                    HEAT_CELLS slabs along the normal of the
                                    roof or free surface it meets (slab 0 at
                                    it); sums to ``heat`` where heat_side > 0
    heat_side     : (N,)   int8     what slab 0 meets: 0 none, 1 the roof,
                                    2 the air (simulate.thermal)
    snow_mass     : (N,)   float64  [kg] ice and water the particle holds
                                    (the mechanics keep the Model's mass)
    roof_water    : (N,)   float64  [kg] meltwater at its roof interface
    contact_c     : (N,)   float64  [degC] the temperature at its roof
                                    contact: a base particle's profile's
                                    boundary, another's mean (simulate.thermal;
                                    its interface's state and freeze strength
                                    follow it)
    refrozen      : (N,)   float64  [-] share of the mass that is refrozen melt
    water_totals  : (4,)   float64  heat in [J], runoff [kg], runoff heat [J],
                                    melt [kg] since the start
    guard_intact  : (G,)   bool     False once the guard has failed, for good
    guard_load    : (G, 3) float64  [N] force of the snow on each guard, last step
    guard_peak    : (G,)   float64  [N] largest |guard_load| of any step so far
    guard_failed_t: (G,)   float64  [s] time it failed; NaN while it holds
    step          : steps taken;  rebuilds : neighbour builds during stepping
    time_base, step_base : the physical time [s] at step ``step_base`` (the
                    slow clock moves time on without steps)
    """

    x: NDArray[np.float64]
    v: NDArray[np.float64]
    omega: NDArray[np.float64]
    density: NDArray[np.float64]
    moisture: NDArray[np.float64]
    temperature: NDArray[np.float64]
    shear: NDArray[np.float64]
    intact: NDArray[np.bool_]
    damage: NDArray[np.float64]
    bond_rest: NDArray[np.float64]
    roof_spring: NDArray[np.float64]
    roof_stuck: NDArray[np.int8]
    roof_face: NDArray[np.int32]
    roof_state: NDArray[np.int8]
    ground_spring: NDArray[np.float64]
    ground_dent: NDArray[np.float64]
    x_ref: NDArray[np.float64]
    shift: NDArray[np.float64]
    nl_ptr: NDArray[np.int64]
    nl_j: NDArray[np.int32]
    nl_hist: NDArray[np.float64]
    nl_group: NDArray[np.int32]
    nl_reach2: NDArray[np.float64]
    heat: NDArray[np.float64]
    heat_cells: NDArray[np.float64]
    heat_side: NDArray[np.int8]
    snow_mass: NDArray[np.float64]
    roof_water: NDArray[np.float64]
    contact_c: NDArray[np.float64]
    refrozen: NDArray[np.float64]
    water_totals: NDArray[np.float64]
    guard_intact: NDArray[np.bool_]
    guard_load: NDArray[np.float64]
    guard_peak: NDArray[np.float64]
    guard_failed_t: NDArray[np.float64]
    step: int = 0
    rebuilds: int = 0
    time_base: float = 0.0
    step_base: int = 0

    @property
    def n(self) -> int:
        return int(self.x.shape[0])

    @classmethod
    def at_rest(
        cls,
        x: NDArray,
        density: NDArray,
        moisture: NDArray,
        rest_length: NDArray,
        v: NDArray | None = None,
        omega: NDArray | None = None,
        temperature: NDArray | None = None,
        roof_state: int = 1,
        n_guards: int = 0,
    ) -> State:
        """Particles at ``x`` (at rest unless ``v``/``omega``), stuck to the roof
        with interface ``roof_state`` (physics.roof; default ADHERED), every
        bond intact at its rest length ``rest_length`` (B,) [m], ``n_guards``
        guards holding and unloaded, no neighbour lists yet (the engine
        builds them)."""
        n = len(x)
        n_bonds = len(rest_length)
        x = np.ascontiguousarray(x, dtype=np.float64)
        return cls(
            x=x,
            v=np.zeros((n, 3)) if v is None else v,
            omega=np.zeros((n, 3)) if omega is None else omega,
            density=density,
            moisture=moisture,
            temperature=np.zeros(n) if temperature is None else temperature,
            shear=np.zeros((n_bonds, 3)),
            intact=np.ones(n_bonds, dtype=np.bool_),
            damage=np.zeros(n_bonds),
            bond_rest=np.array(rest_length, dtype=np.float64),
            roof_spring=np.zeros((n, 3)),
            roof_stuck=np.ones(n, dtype=np.int8),
            roof_face=np.full(n, -1, dtype=np.int32),
            roof_state=np.full(n, roof_state, dtype=np.int8),
            ground_spring=np.zeros((n, 3)),
            ground_dent=np.zeros(n),
            x_ref=x.copy(),
            shift=np.zeros(3),
            nl_ptr=np.zeros(n + 1, dtype=np.int64),
            nl_j=np.zeros(0, dtype=np.int32),
            nl_hist=np.zeros((0, 3)),
            nl_group=NO_GROUPS["nl_group"].copy(),
            nl_reach2=NO_GROUPS["nl_reach2"].copy(),
            heat=np.zeros(n),
            heat_cells=np.zeros((n, HEAT_CELLS)),
            heat_side=np.zeros(n, dtype=np.int8),
            snow_mass=np.zeros(n),
            roof_water=np.zeros(n),
            contact_c=np.zeros(n),
            refrozen=np.zeros(n),
            water_totals=np.zeros(4),
            guard_intact=np.ones(n_guards, dtype=np.bool_),
            guard_load=np.zeros((n_guards, 3)),
            guard_peak=np.zeros(n_guards),
            guard_failed_t=np.full(n_guards, np.nan),
        )

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays, by name (what a checkpoint saves, with the counters)."""
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        """Put back saved arrays in place (exact copies); raises KeyError for a
        missing one and ValueError for one of another shape. A checkpoint
        older than the fragments' rebuild test (no ``nl_group``) gets none:
        the global test, with which its lists were built; one older than the
        bonds' softening (no ``damage``), undamaged bonds: it ran the brittle
        law, which never damages them; one older than the contact temperature
        (no ``contact_c``), the particles' temperatures, which its interfaces
        followed."""
        for name, current in self.arrays().items():
            if name in NO_GROUPS and name not in arrays:
                setattr(self, name, NO_GROUPS[name].copy())
                continue
            if name in NO_PROFILE and name not in arrays:
                current[...] = 0
                continue
            if name == "contact_c" and name not in arrays:  # the mean's, then
                current[...] = arrays["temperature"]
                continue
            if name == "damage" and name not in arrays:
                current[...] = 0.0
                continue
            saved = arrays[name]
            if name.startswith("nl_"):  # the lists change length with the pairs
                setattr(self, name, np.ascontiguousarray(saved, dtype=current.dtype))
            elif saved.shape != current.shape:
                raise ValueError(name)
            else:
                current[...] = saved
