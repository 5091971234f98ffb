"""The typed containers the kernels take (DESIGN §2, STYLE §2).

Numba structrefs: each is one pointer to a struct of named fields, so a kernel
takes ``(model, params, laws, state, work)`` instead of a long positional list,
and reads ``state.x`` by name. Structrefs (not named tuples) because numba's
parallel loops silently drop writes into arrays reached through a named tuple
(numba issues #5872, #7135). Two rules keep the parallel kernels correct and
fast, both checked by tests/unit/test_kernel_rules.py:

- read one field per statement (``x = state.x``): numba's parallel pass
  silently drops the loop's writes into arrays unpacked from a tuple of
  fields (``x, out = s.x, s.out``), as it does for named tuples;
- read the fields a loop uses into locals before the loop: a field read inside
  it is a load through the pointer that LLVM cannot hoist past its stores.

Each container is built from the Python-side objects by field name
(:func:`kernel_model` ...), so no caller lists arrays in an order.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.experimental import structref

from snowslide.physics.constants import BOND_CONSTANTS, BOND_DTYPE
from snowslide.state import KERNEL_FIELDS


def _unliteral(self, fields):
    return tuple((name, types.unliteral(typ)) for name, typ in fields)


def _container(name: str, fields: tuple[str, ...], doc: str):
    """A structref type and its Python proxy class with the given fields."""
    typ = type(f"{name}Type", (types.StructRef,), {"preprocess_fields": _unliteral})
    typ.__module__ = __name__
    structref.register(typ)
    proxy = type(name, (structref.StructRefProxy,), {"__doc__": doc, "FIELDS": fields})
    proxy.__module__ = __name__
    structref.define_proxy(proxy, typ, list(fields))
    return typ, proxy


MODEL_FIELDS = (
    "radius mass inertia bond_ptr bond_j bond_i in_ptr in_bond "
    "roof_origin roof_up roof_across roof_normal roof_length roof_width "
    "roof_tri roof_tri_face roof_tri_normal tgrid_lo tgrid_shape tgrid_ptr tgrid_tri "
    "surf_mu_s surf_mu_k surf_mu_wet surf_freeze surf_wet_strength surf_adhesion "
    "guard_origin guard_up guard_across guard_normal guard_length guard_width "
    "plate_guard guard_plate_ptr guard_capacity"
).split()
PARAM_FIELDS = (
    "dt gz bond_friction shear_ratio contact_k contact_zeta contact_mu "
    "contact_kt_ratio roof_k roof_zeta roof_kt_ratio mu_static mu_kinetic "
    "ground_k ground_zeta ground_mu ground_yield ground_max_dent skin "
    "tgrid_inv_cell radius_uniform bond_softening sleep_speed sleep_force sleep_steps"
).split()
LAW_FIELDS = (
    "k_n", "eta_n", "limit", "cohesion", "soften", "adhesion", "freeze_scale",
)  # fmt: skip
# the State's fields that a step changes, as declared there (Spec.kernel).
# numba's cache keys a compiled kernel on its argument types, and a
# structref's type names its fields and their types, so a changed list
# compiles anew without a change of this file.
STATE_FIELDS = list(KERNEL_FIELDS)
WORK_FIELDS = (
    "force", "torque", "load_j", "guard_force", "guard_hit", "guard_broke",
    "verlet_clear", "verlet_slack", "wake",
)  # fmt: skip

KModelType, KModel = _container(
    "KModel", tuple(MODEL_FIELDS), "The Model's arrays (fixed for a run)."
)
KParamsType, KParams = _container(
    "KParams", tuple(PARAM_FIELDS), "Scalar law parameters and the step dt [s]."
)
KLawsType, KLaws = _container(
    "KLaws", LAW_FIELDS, "Constants derived from the State (physics.constants)."
)
KStateType, KState = _container(
    "KState", tuple(STATE_FIELDS), "The State's arrays that a step changes."
)
KWorkType, KWork = _container(
    "KWork",
    WORK_FIELDS,
    "Scratch: per-particle force/torque, per-bond far-end force/torque (float32), "
    "per-particle guard force and guard, per-guard step of failure in a call, "
    "pass 1's clearance of each Verlet row and its slack (kernels.pairs), "
    "the particles to wake before the next step (kernels.sleep).",
)

# Python globals keep the dynamically made classes importable by name, which
# numba's cache needs to reload compiled kernels that take them.
globals().update(
    {cls.__name__: cls for cls in (KModelType, KParamsType, KLawsType, KStateType)}
)
globals()["KWorkType"] = KWorkType


# Constructors in compiled code, cached. numba's proxy compiles one lazily in
# each process, uncached (StructRefProxy.__new__): 0.2-0.4 s a container, most
# of a cached start-up. Each proxy takes its own from here instead.
@njit(cache=True)
def _new_model(*args):
    return KModel(*args)


@njit(cache=True)
def _new_params(*args):
    return KParams(*args)


@njit(cache=True)
def _new_laws(*args):
    return KLaws(*args)


@njit(cache=True)
def _new_state(*args):
    return KState(*args)


@njit(cache=True)
def _new_work(*args):
    return KWork(*args)


for _proxy, _ctor in (
    (KModel, _new_model),
    (KParams, _new_params),
    (KLaws, _new_laws),
    (KState, _new_state),
    (KWork, _new_work),
):
    _proxy._StructRefProxy__numba_ctor = _ctor  # the attribute __new__ reads


def kernel_model(model, guards_hold: bool = False) -> KModel:
    """The kernels' view of a :class:`snowslide.model.Model` (shared memory);
    ``guards_hold``: every guard unbreakable (the quiet start, simulate.settle)."""
    b, roof, g = model.bonds, model.roof, model.guards
    values = {
        "radius": model.radius,
        "mass": model.mass,
        "inertia": model.inertia,
        "bond_ptr": b.ptr,
        "bond_j": b.j,
        "bond_i": b.i,
        "in_ptr": b.in_ptr,
        "in_bond": b.in_bond,
        **{f"roof_{k}": v for k, v in roof.arrays().items()},
        **{f"surf_{k}": v for k, v in model.surfaces.arrays().items()},
        **{f"tgrid_{k}": v for k, v in model.grid_arrays().items()},
        **{
            f"guard_{k}": getattr(g, f"plate_{k}")
            for k in ("origin", "up", "across", "normal", "length", "width")
        },  # fmt: skip
        "plate_guard": g.plate_guard,
        # guard k's plates are plate_ptr[k]:plate_ptr[k + 1] (built in guard order)
        "guard_plate_ptr": np.searchsorted(g.plate_guard, np.arange(g.n + 1)),
        "guard_capacity": np.full(g.n, np.inf) if guards_hold else g.capacity,
    }
    return KModel(*(values[f] for f in MODEL_FIELDS))


def param_values(model, dt: float, sleep=None) -> dict[str, float]:
    """The scalars of the laws of ``model``, the step ``dt`` [s] and the
    ``sleep`` rule (simulate.engine.SleepRule: ``speed``, ``force``,
    ``steps``; None: nothing sleeps), by name."""
    c, r, g = model.contact, model.roof_law, model.ground
    values = {
        "dt": dt,
        "gz": -model.gravity,
        "bond_friction": model.bond_law.friction,
        "shear_ratio": model.bond_law.shear_ratio,
        "contact_k": c.k,
        "contact_zeta": c.zeta,
        "contact_mu": c.mu,
        "contact_kt_ratio": c.kt_ratio,
        "roof_k": r.k,
        "roof_zeta": r.zeta,
        "roof_kt_ratio": r.kt_ratio,
        "mu_static": r.mu_s,
        "mu_kinetic": r.mu_k,
        "ground_k": g.k,
        "ground_zeta": g.zeta,
        "ground_mu": g.mu,
        "ground_yield": g.yield_stress,
        "ground_max_dent": g.max_dent,
        "skin": model.skin,
        "tgrid_inv_cell": 1.0 / model.triangle_cell,  # the kernel multiplies
        # 1: every radius is the same, so a bond's contact point halves it
        # (r / (r + r) is 0.5 exactly) and pass 1's tiles skip the radii
        "radius_uniform": float(np.all(model.radius == model.radius[:1])),
        # 1: bonds.fracture_energy is set, so a bond may soften past its peak
        # (physics.bonds.softening_law); 0: pass 1 takes the brittle law alone
        "bond_softening": float(model.bond_law.fracture_energy is not None),
        # kernels.sleep: 0 m/s, nothing sleeps
        "sleep_speed": 0.0 if sleep is None else sleep.speed,
        "sleep_force": 0.0 if sleep is None else sleep.force,
        "sleep_steps": 0.0 if sleep is None else sleep.steps,
    }
    return {f: float(values[f]) for f in PARAM_FIELDS}


def kernel_params(model, dt: float, sleep=None) -> KParams:
    """The kernels' view of :func:`param_values`."""
    values = param_values(model, dt, sleep)
    return KParams(*(values[f] for f in PARAM_FIELDS))


def law_arrays(constants) -> dict[str, np.ndarray]:
    """The arrays of :class:`snowslide.physics.constants.LawConstants` as the
    kernels take them, by name: the bonds' constants in BOND_DTYPE (float32)
    and the adhesion in float64, whatever a caller made them (a lab's
    ``np.where`` on them), so the kernels compile for one signature (shared
    memory where the dtype already is)."""
    return {
        f: np.asarray(getattr(constants, f),
                      dtype=BOND_DTYPE if f in BOND_CONSTANTS else np.float64)
        for f in LAW_FIELDS
    }  # fmt: skip


def kernel_laws(constants) -> KLaws:
    """The kernels' view of :func:`law_arrays`."""
    arrays = law_arrays(constants)
    return KLaws(*(arrays[f] for f in LAW_FIELDS))


def kernel_state(state) -> KState:
    """The kernels' view of a :class:`snowslide.state.State` (shared memory)."""
    return KState(*(getattr(state, f) for f in STATE_FIELDS))


def work_arrays(n: int, n_bonds: int, n_guards: int = 0) -> dict[str, np.ndarray]:
    """Scratch arrays for ``n`` particles, ``n_bonds`` bonds and ``n_guards``
    guards, by name (no guards: empty guard scratch, which no pass touches)."""
    ng = n if n_guards > 0 else 0
    return {
        "force": np.zeros((n, 3)),
        "torque": np.zeros((n, 3)),
        "load_j": np.zeros((n_bonds, 6), dtype=np.float32),
        "guard_force": np.zeros((ng, 3)),
        "guard_hit": np.full(ng, -1, dtype=np.int64),
        "guard_broke": np.full(n_guards, -1, dtype=np.int64),
        # pass 1's test of the Verlet rows (kernels.pairs): each row's
        # clearance and the bound on two displacements' difference; -inf,
        # every row evaluated, until kernels.step.advance sets them
        "verlet_clear": np.full(n, -np.inf),
        "verlet_slack": np.zeros(1),
        "wake": np.zeros(n, dtype=np.int8),
    }


def kernel_work(arrays: dict[str, np.ndarray]) -> KWork:
    """The kernels' view of :func:`work_arrays`."""
    return KWork(*(arrays[f] for f in WORK_FIELDS))
