"""The slow clock (DESIGN §7, §10): hours of weather, creep and glide while the
snow is at rest.

One slow step of ``dt`` seconds, with the mechanics quasi-static:

1. the weather and the heat and water of every particle advance (the thermal
   model, when the weather is on); the roof interfaces follow the water at
   the base (wet when meltwater reaches it, frozen on again when it refreezes);
2. every intact bond creeps as a Maxwell element (physics.creep);
3. every fragment on a wet roof glides (the wet interface's glide regime,
   DESIGN §4): tau = mu_wet sigma + eta_g v over its wet contacts, so it moves
   down the slope at ``v = (D - H) / sum(eta_g pi r^2)``, D its weight along
   the slope, H what its contacts hold (mu_wet N where wet, their whole
   static grip where not), by ``v dt`` as one body, while D - H stays within
   the wet strength of its wet contacts (sum of wet_strength pi r^2). Past
   that it lets go: it does not glide, and the relaxation's dynamic steps,
   whose wet contacts hold no more than mu_wet N plus their wet strength,
   see it slide (an event);
4. the engine takes ``RELAX_STEPS`` dynamic steps so the pack follows its
   new rest lengths and positions (the overhang sags, the pack settles on the
   roof); the physical clock advances by ``dt`` alone. With sleeping snow
   (kernels.sleep) the first of them tests every sleeper's balance under the
   new laws, rest lengths and positions, and only what is out of balance, or
   near what moves, is stepped on.

The fragments (analysis.fragments: the connected components of the intact
bonds) that the glide, the step's length (:func:`glide_step_limit`) and
:func:`roof_motion` read are labelled once and kept (:class:`FragmentLabels`)
until a bond breaks: a slow step in which none breaks labels nothing again.

If a bond breaks or the snow's bulk moves faster than ``EVENT_SPEED`` (a
block of it, or more than 1 % of its mass: :func:`roof_motion`) in those
steps (kinetic damping keeps the quasi-static response slower), the snow is
no longer at rest (a contact that slips as its fragment glides is part of
the glide): the run goes
on in real time (the dynamic clock) until it rests again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from snowslide.analysis.blocks import fragments
from snowslide.analysis.impacts import weighted_quantile
from snowslide.physics.creep import crocus_viscosity, relax_bonds, relaxation_time
from snowslide.physics.roof import ADHERED, FROZEN, WET

RELAX_STEPS = 100  # dynamic steps per slow step (kinetic-damped, ~10 ms)
RELAX_CHUNK = 10  # steps between kinetic-damping checks
# [m/s] faster than this: not at rest. Glide is < 3e-6 m/s and the kinetic-
# damped response of a pack to its slow step stays below ~0.03 m/s; a block
# that lets go passes 0.05 m/s within the relaxation's 30 ms (g sin 40 x
# 30 ms = 0.2 m/s on a frictionless roof, 0.05 m/s at a net 1.7 m/s^2)
EVENT_SPEED = 0.05
V_FALL = 0.5  # [m/s] off the roof and faster: falling (roof_motion)
BLOCK = 10  # particles: a fragment this big is a block
# the share of the roof snow's mass whose speed roof_motion's bulk speed
# ignores (a few grains: 1 % is 22 of the default scene's 2,184 particles,
# and a block of BLOCK particles or more counts through its centre of mass)
BULK_SHARE = 0.01
MAX_GLIDE = 0.1  # [radius] a fragment's glide per slow step, at most
MAX_STEP = 60.0  # [s] the longest slow step


@dataclass(frozen=True, slots=True)
class SlowStep:
    """What one slow step did: ``event`` (the snow moved for real: go dynamic),
    ``broken`` bonds, the fastest ``speed`` [m/s] and the largest ``glide``
    [m] of a fragment."""

    event: bool
    broken: int
    speed: float
    glide: float


class FragmentLabels:
    """The fragments of ``model``'s intact bonds (analysis.fragments), labelled
    again only when ``state.intact`` differs from the flags they were labelled
    from: the labels depend on nothing else (the bond topology is the
    model's). Call it with a state; the (N,) labels it returns are read-only
    and shared with the next caller."""

    __slots__ = ("_intact", "_labels", "model")

    def __init__(self, model) -> None:
        self.model = model
        self._intact: NDArray[np.bool_] | None = None
        self._labels: NDArray[np.int32] | None = None

    def __call__(self, state) -> NDArray[np.int32]:
        intact = state.intact
        cached = self._intact
        if cached is None or self._labels is None or not np.array_equal(intact, cached):
            m = self.model
            labels = fragments(m.n, m.bonds.i, m.bonds.j, intact)
            labels.flags.writeable = False
            self._labels, self._intact = labels, intact.copy()
        return self._labels


def creep(model, state, constants, dt: float) -> None:
    """Relax every intact bond's Maxwell dashpot over ``dt`` [s] in place."""
    b = model.bonds
    i, j = b.i, b.j
    d = np.linalg.norm(state.x[j] - state.x[i], axis=1)
    rho = 0.5 * (state.density[i] + state.density[j])
    temp = 0.5 * (state.temperature[i] + state.temperature[j])
    w = 0.5 * (state.moisture[i] + state.moisture[j])
    tau = relaxation_time(
        crocus_viscosity(rho, temp, w),
        constants.k_n.astype(float),  # stored float32
        model.radius[i] + model.radius[j],
        model.bond_law.lattice,
    )
    relax_bonds(state.bond_rest, d - state.bond_rest, state.shear, tau, dt,
                state.intact)  # fmt: skip


def glide_speeds(model, state, constants, labels=None):
    """(labels (N,), speed per fragment [m/s], downslope unit per fragment (F, 3)):
    the quasi-static glide of every fragment (module docstring, step 3).
    ``labels``: the state's fragments (:class:`FragmentLabels`), labelled
    when None."""
    roof, surf = model.roof, model.surfaces
    if labels is None:
        labels = fragments(model.n, model.bonds.i, model.bonds.j, state.intact)
    n_frag = int(labels.max()) + 1 if len(labels) else 0
    face = state.roof_face
    touching = model.roof.touches_roof(face)  # fragments glide on roof faces
    speed = np.zeros(n_frag)
    down = np.zeros((n_frag, 3))
    if not touching.any():
        return labels, speed, down
    r = model.radius
    fc = np.where(touching, face, 0)
    h = np.einsum("ij,ij->i", state.x - roof.origin[fc], roof.normal[fc])
    normal_force = np.where(touching, model.roof_law.k * np.maximum(r - h, 0.0), 0.0)
    area = np.pi * r * r
    wet = touching & (state.roof_state == WET)
    stuck = state.roof_stuck != 0
    hold = np.where(
        wet,
        surf.mu_wet[fc] * normal_force,
        np.where(stuck, surf.mu_s[fc], surf.mu_k[fc]) * normal_force
        + np.where(stuck & (state.roof_state == ADHERED), constants.adhesion, 0.0)
        + np.where(
            stuck & (state.roof_state == FROZEN),
            surf.freeze[fc] * constants.freeze_scale * area,
            0.0,
        ),
    )
    hold = np.where(touching, hold, 0.0)
    drag = np.where(wet, surf.glide[fc] * area, 0.0)
    strength = np.where(wet, surf.wet_strength[fc] * area, 0.0)
    # each fragment glides down the face most of its contacts are on
    main_face = np.zeros(n_frag, dtype=np.int64)
    counts = np.zeros((n_frag, roof.n_faces))
    np.add.at(counts, (labels[touching], face[touching]), 1.0)
    main_face = np.argmax(counts, axis=1)
    downslope = -roof.up[main_face]  # (F, 3): gravity's pull along it
    pull = model.mass * model.gravity * (-downslope[labels, 2])
    drive = np.bincount(labels, weights=pull, minlength=n_frag)
    held = np.bincount(labels, weights=hold, minlength=n_frag)
    drags = np.bincount(labels, weights=drag, minlength=n_frag)
    holds = np.bincount(labels, weights=strength, minlength=n_frag)
    has_roof = counts.sum(axis=1) > 0
    excess = drive - held
    ok = has_roof & (drags > 0.0) & (excess <= holds)  # past it: it lets go
    speed[ok] = np.maximum(excess[ok], 0.0) / drags[ok]
    down[:] = downslope
    return labels, speed, down


def glide(model, state, constants, dt: float, labels=None) -> float:
    """Move every gliding fragment by its quasi-static glide over ``dt`` [s];
    returns the largest glide [m]. ``labels`` as for :func:`glide_speeds`."""
    labels, speed, down = glide_speeds(model, state, constants, labels)
    if not speed.any():
        return 0.0
    state.x += (speed * dt)[labels, None] * down[labels]
    return float(speed.max() * dt)


def glide_step_limit(model, state, constants, labels=None) -> float:
    """The longest slow step [s] in which no fragment glides more than
    ``MAX_GLIDE`` radii. ``labels`` as for :func:`glide_speeds`."""
    _, speed, _ = glide_speeds(model, state, constants, labels)
    fastest = float(speed.max()) if len(speed) else 0.0
    if fastest <= 0.0:
        return MAX_STEP
    return min(MAX_STEP, MAX_GLIDE * float(model.radius.max()) / fastest)


def relax(engine, n_steps: int = RELAX_STEPS, chunk: int = RELAX_CHUNK) -> int:
    """``n_steps`` dynamic steps with kinetic damping: the velocities are set
    to zero whenever the kinetic energy has passed a peak, so the pack moves
    to its new static equilibrium (the quasi-static response) instead of
    ringing about it; a body that keeps accelerating (a block breaking away)
    is left moving. Returns the kernel status."""
    state = engine.state
    last = engine.kinetic_energy()
    done = 0
    while done < n_steps:
        n = min(chunk, n_steps - done)
        status = engine.advance(n)
        done += n
        if status != 0:
            return status
        ke = engine.kinetic_energy()
        if ke < last:
            state.v[:] = 0.0
            state.omega[:] = 0.0
            ke = 0.0
        last = ke
    return 0


class RoofMotion(NamedTuple):
    """How the roof snow moves [m/s] (:func:`roof_motion`): its ``fastest``
    particle, and its ``bulk`` speed, the larger of the speed that all but
    BULK_SHARE of its mass stays below and the fastest centre of mass of its
    blocks."""

    fastest: float
    bulk: float


def roof_motion(model, state, labels=None) -> RoofMotion:
    """How the roof snow moves: the particles on the roof, and the blocks
    (fragments of >= BLOCK particles) mostly off it whose centre of mass
    falls faster than V_FALL. Snow that came down is the deposit; a block in
    free fall passes V_FALL within 0.05 s of leaving the eave.

    ``bulk`` says whether the snow still moves as snow: a grain swinging from
    the eave by a bond (its pendulum mode strains no bond, so nothing damps
    it: in the default scene one swung at 0.1-0.4 m/s for minutes while 99.9 %
    of the mass crept at 0.6 mm/s) is a grain, not the snow moving; a block of
    BLOCK particles or more sliding, or more than BULK_SHARE of the mass
    moving, is. ``labels``: the fragments (analysis.fragments), computed
    when None."""
    if model.n == 0:
        return RoofMotion(0.0, 0.0)
    if labels is None:
        labels = fragments(model.n, model.bonds.i, model.bonds.j, state.intact)
    speed = np.sqrt((state.v**2).sum(axis=1))
    on = model.roof.covers(state.x)
    m = model.mass
    n_frag = int(labels.max()) + 1
    size = np.bincount(labels, minlength=n_frag)
    frag_m = np.bincount(labels, m, n_frag)
    off = np.bincount(labels, (~on).astype(float), n_frag) > 0.5 * size
    com_v = (
        np.stack(
            [np.bincount(labels, m * state.v[:, k], n_frag) for k in range(3)], axis=1
        )
        / frag_m[:, None]
    )
    com_speed = np.linalg.norm(com_v, axis=1)
    com_z = np.bincount(labels, m * state.x[:, 2], n_frag) / frag_m
    big = size >= BLOCK
    block = big & off & (com_speed > V_FALL)
    block &= com_z > 2.0 * float(model.radius.max())
    moving = on | block[labels]
    if not moving.any():
        return RoofMotion(0.0, 0.0)
    roof_frag = np.bincount(labels[moving], minlength=n_frag) > 0
    bulk = max(
        weighted_quantile(speed[moving], m[moving], 1.0 - BULK_SHARE),
        float(com_speed[roof_frag & big].max(initial=0.0)),
    )
    return RoofMotion(float(speed[moving].max()), bulk)


def slow_step(
    engine, dt: float, thermal=None, labels: FragmentLabels | None = None
) -> SlowStep:
    """One slow step of ``dt`` [s] (module docstring) on ``engine``'s state.
    ``labels``: the run's :class:`FragmentLabels` (a loop of slow steps keeps
    one, so a step labels only when a bond has broken), a new one when None."""
    model, state = engine.model, engine.state
    if labels is None:
        labels = FragmentLabels(model)
    t0 = engine.t
    if thermal is not None:
        thermal.step(state, t0, dt)
        engine.refresh_constants()
    creep(model, state, engine.constants, dt)
    moved = glide(model, state, engine.constants, dt, labels(state))
    engine.check_sleepers()  # the laws, creep and glide changed: test balance
    intact0 = int(state.intact.sum())
    status = relax(engine)
    engine.set_time(t0 + dt)  # the relaxation: the quasi-static response in dt
    broken = intact0 - int(state.intact.sum())
    motion = roof_motion(model, state, labels(state))
    event = status != 0 or broken > 0 or motion.bulk > EVENT_SPEED
    return SlowStep(event=event, broken=broken, speed=motion.fastest, glide=moved)
