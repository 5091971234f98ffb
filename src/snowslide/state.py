"""The State: what a step changes (DESIGN §2, STYLE §2).

Particles' motion and material state, the bonds' shear springs and intact
flags, the roof and ground stick springs, the Verlet lists with their contact
history, and the counters. A checkpoint saves exactly the State; a frame is a
view of it.

Each field is declared once, in :class:`State`, with a :class:`Spec` (its
shape, dtype, unit, meaning, value at rest, and whether the kernels step it,
frames carry it and what a checkpoint from before it gets): the kernels'
container (kernels.containers), :meth:`State.at_rest`, :meth:`State.arrays`,
:meth:`State.restore` and the State's part of a frame (simulate.engine,
io.frames) follow from those declarations (docs/fields.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

# cells of the heat profile inside a particle at the roof or the air
# (simulate.thermal)
HEAT_CELLS = 4

# what a checkpoint from before a field gets (Spec.older): REQUIRED, it has
# the field or it does not fit (KeyError); EMPTY, no rows; a number, that
# value in every row; the name of another field, a copy of its saved array
REQUIRED = "required"
EMPTY = "empty"

# a Spec's dimensions: N particles, B bonds, G guards, P Verlet pairs, F
# fragments of the rebuild test, C = HEAT_CELLS; N? is N or empty (none
# yet); numbers are themselves. Verlet rows (P), the fragments' arrays and
# nl_ptr change length at a neighbour build (Spec.lists).
DIMS = ("N", "N+1", "N?", "B", "G", "P", "F", "C")


@dataclass(frozen=True, slots=True)
class Spec:
    """How one State array is declared (docs/fields.md).

    shape  : its dimensions (DIMS, or a number), e.g. ("N", 3)
    dtype  : numpy dtype of its elements
    unit   : SI unit in brackets' words ("m/s"), "-" for a pure number
    doc    : what it holds
    init   : its value at rest (State.at_rest): a number in every row, or
             the name of at_rest's argument that gives it (a number or an
             array; None: ``fill``)
    fill   : the value of every row when ``init`` names an argument left None
    kernel : the kernels step it (a field of kernels.containers.KState)
    frame  : frames carry it as it is, under its name (simulate.engine)
    older  : what a checkpoint saved before the field existed gets
             (REQUIRED, EMPTY, a number, or the name of a field to copy)
    """

    shape: tuple[str | int, ...]
    dtype: type
    unit: str
    doc: str
    init: float | str = 0.0
    fill: float = 0.0
    kernel: bool = False
    frame: bool = False
    older: float | str = REQUIRED

    @property
    def lists(self) -> bool:
        """Its length changes at a neighbour build: a restore replaces it."""
        return bool(set(self.shape) & {"N+1", "P", "F", "N?"})


def declare(shape: str, dtype: type, unit: str, doc: str, **kw: Any) -> Any:
    """A State field of :class:`Spec` ``shape`` (dimensions separated by
    spaces, "N 3"), ``dtype``, ``unit``, ``doc`` and Spec's keywords ``kw``."""
    dims = tuple(int(d) if d.isdigit() else d for d in shape.split())
    return field(metadata={"spec": Spec(dims, dtype, unit, doc, **kw)})


F64 = NDArray[np.float64]
F8, I1, I4, I8, BOOL = np.float64, np.int8, np.int32, np.int64, np.bool_


@dataclass(slots=True)
class State:
    """Snow particles and bonds as structures of arrays, SI units.

    Every array is declared below with its shape, dtype, unit and meaning
    (:func:`declare`, :class:`Spec`); :data:`SPECS` holds them by name.
    The counters: ``step`` steps taken, ``rebuilds`` neighbour builds during
    stepping, and ``time_base``, ``step_base``: the physical time [s] at step
    ``step_base`` (the slow clock moves time on without steps); a checkpoint
    keeps them in its meta.
    """

    # fmt: off
    x: F64 = declare("N 3", F8, "m", "positions", init="x", kernel=True,
                     frame=True)
    v: F64 = declare("N 3", F8, "m/s", "velocities", init="v", kernel=True,
                     frame=True)
    omega: F64 = declare("N 3", F8, "rad/s", "spins", init="omega", kernel=True,
                         frame=True)
    density: F64 = declare("N", F8, "kg/m^3", "density", init="density",
                           frame=True)
    moisture: F64 = declare("N", F8, "-", "liquid water fraction in [0, 1]",
                            init="moisture", frame=True)
    temperature: F64 = declare("N", F8, "degC", "temperature, <= 0",
                               init="temperature", frame=True)
    shear: F64 = declare("B 3", F8, "m", "bond shear springs u_s; a broken "
                         "bond's slot holds its pair's contact spring",
                         kernel=True)
    intact: NDArray[np.bool_] = declare("B", BOOL, "-", "False once broken, for "
                                        "good", init=1, kernel=True, frame=True)
    damage: F64 = declare("B", F8, "-", "a bond's softening past its peak: its "
                          "springs are (1 - damage) k_n in tension and "
                          "(1 - damage) k_s (physics.bonds.softening_law); 0 "
                          "under the brittle law, which never damages a bond",
                          kernel=True, older=0.0)
    bond_rest: F64 = declare("B", F8, "m", "rest length now: L0 of the Model "
                             "less the creep of its Maxwell dashpot (DESIGN §10)",
                             init="rest_length", kernel=True)
    roof_spring: F64 = declare("N 3", F8, "m", "stick-slip spring of the roof "
                               "contact", kernel=True)
    roof_stuck: NDArray[np.int8] = declare("N", I1, "-", "1 while static "
                                           "friction holds", init=1, kernel=True)
    roof_face: NDArray[np.int32] = declare("N", I4, "-", "face of the current "
                                           "roof contact, -1: none", init=-1,
                                           kernel=True)
    roof_state: NDArray[np.int8] = declare("N", I1, "-", "its interface: "
                                           "physics.roof DRY, ADHERED, FROZEN, "
                                           "WET", init="roof_state", kernel=True)
    ground_spring: F64 = declare("N 3", F8, "m", "tangential spring of the "
                                 "ground contact", kernel=True)
    ground_dent: F64 = declare("N", F8, "m", "compaction of the snow cover "
                               "under it", kernel=True)
    x_ref: F64 = declare("N 3", F8, "m", "positions at the last neighbour "
                         "build", init="x", kernel=True)
    shift: F64 = declare("3", F8, "m", "the rebuild test's reference shift",
                         kernel=True)
    nl_ptr: NDArray[np.int64] = declare("N+1", I8, "-", "Verlet rows (CSR): "
                                        "pairs never bonded within r_i + r_j + "
                                        "skin", kernel=True)
    nl_j: NDArray[np.int32] = declare("P", I4, "-", "their other particles, "
                                      "sorted within a row", kernel=True)
    nl_hist: F64 = declare("P 3", F8, "m", "their tangential springs",
                           kernel=True)
    nl_group: NDArray[np.int32] = declare("N?", I4, "-", "fragment of each "
                                          "particle at that build, for the "
                                          "rebuild test (kernels.groups); empty: "
                                          "one fragment, the global test (with "
                                          "which an older checkpoint's lists "
                                          "were built)", kernel=True,
                                          older=EMPTY)
    nl_reach2: F64 = declare("F", F8, "m^2", "each fragment's bound on "
                             "|dx - shift|^2", kernel=True, older=EMPTY)
    heat: F64 = declare("N", F8, "J", "enthalpy relative to ice at 0 degC "
                        "(physics.thermal); with snow_mass it gives temperature "
                        "and moisture (weather on)")
    heat_cells: F64 = declare("N C", F8, "J", "a profile of that enthalpy in "
                              "C = HEAT_CELLS slabs along the normal of the roof "
                              "or free surface it meets (slab 0 at it); sums to "
                              "heat where heat_side > 0", older=0.0)
    heat_side: NDArray[np.int8] = declare("N", I1, "-", "what slab 0 meets: 0 "
                                          "none (an older checkpoint: the "
                                          "thermal model lays a profile at the "
                                          "particle's temperature next step), 1 "
                                          "the roof, 2 the air (simulate."
                                          "thermal)", older=0)
    snow_mass: F64 = declare("N", F8, "kg", "ice and water the particle holds "
                             "(the mechanics keep the Model's mass)")
    roof_water: F64 = declare("N", F8, "kg", "meltwater at its roof interface")
    contact_c: F64 = declare("N", F8, "degC", "the temperature at its roof "
                             "contact: a base particle's profile's boundary, "
                             "another's mean (simulate.thermal; its interface's "
                             "state and freeze strength follow it; an older "
                             "checkpoint: its temperature, which its interface "
                             "followed)", older="temperature")
    refrozen: F64 = declare("N", F8, "-", "share of the mass that is refrozen "
                            "melt")
    water_totals: F64 = declare("4", F8, "J, kg, J, kg", "heat come in, runoff, "
                                "runoff heat and melt since the start (columns "
                                "kernels.heat.TOTAL_*)")
    guard_intact: NDArray[np.bool_] = declare("G", BOOL, "-", "False once the "
                                              "guard has failed, for good",
                                              init=1, kernel=True)
    guard_load: F64 = declare("G 3", F8, "N", "force of the snow on each guard, "
                              "last step", kernel=True)
    guard_peak: F64 = declare("G", F8, "N", "largest |guard_load| of any step "
                              "so far", kernel=True)
    guard_failed_t: F64 = declare("G", F8, "s", "time it failed; NaN while it "
                                  "holds", init=np.nan)
    awake: NDArray[np.int8] = declare("N", I1, "-", "1 while the steps move it; "
                                      "0 asleep (kernels.sleep)", init=1,
                                      kernel=True, older=1)
    quiet: NDArray[np.int32] = declare("N", I4, "-", "steps in a row it has "
                                       "passed the sleep test", kernel=True,
                                       older=0)
    # fmt: on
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
        builds them): each array its Spec's ``init``."""
        given = {"x": x, "density": density, "moisture": moisture,
                 "rest_length": rest_length, "v": v, "omega": omega,
                 "temperature": temperature, "roof_state": roof_state}  # fmt: skip
        sizes = {"N": len(x), "N+1": len(x) + 1, "N?": 0, "B": len(rest_length),
                 "G": n_guards, "P": 0, "F": 0, "C": HEAT_CELLS}  # fmt: skip
        arrays: dict[str, Any] = {}
        for name, spec in SPECS.items():
            shape = tuple(sizes[d] if isinstance(d, str) else d for d in spec.shape)
            value = given[spec.init] if isinstance(spec.init, str) else spec.init
            if value is None:
                value = spec.fill
            if np.ndim(value) == 0:
                arrays[name] = np.full(shape, value, dtype=spec.dtype)
            else:  # a copy: the State owns its arrays
                arrays[name] = np.array(value, dtype=spec.dtype)
        return cls(**arrays)

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays, by name (what a checkpoint saves, with the counters)."""
        return {name: getattr(self, name) for name in SPECS}

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        """Put back saved arrays in place (exact copies); raises KeyError for a
        missing one and ValueError for one of another shape. An array a
        checkpoint lacks (saved before its field existed) gets its Spec's
        ``older``."""
        for name, spec in SPECS.items():
            current = getattr(self, name)
            saved = arrays.get(name)
            if saved is None:
                if spec.older == REQUIRED:
                    raise KeyError(name)
                if spec.older == EMPTY:
                    setattr(self, name, np.zeros((0,) * current.ndim, current.dtype))
                    continue
                if isinstance(spec.older, str):  # a copy of another field's
                    saved = arrays[spec.older]
                else:
                    current[...] = spec.older
                    continue
            if spec.lists:  # the lists change length with the pairs
                setattr(self, name, np.ascontiguousarray(saved, dtype=current.dtype))
            elif saved.shape != current.shape:
                raise ValueError(name)
            else:
                current[...] = saved


# every State array's Spec, by name, in the order of the declarations
SPECS: dict[str, Spec] = {f.name: f.metadata["spec"] for f in fields(State)
                          if "spec" in f.metadata}  # fmt: skip
# what the kernels step (kernels.containers.KState), in that order
KERNEL_FIELDS = tuple(name for name, s in SPECS.items() if s.kernel)
# what frames carry as it is (simulate.engine.Engine.frame)
FRAMED = tuple(name for name, s in SPECS.items() if s.frame)
