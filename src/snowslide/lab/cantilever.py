"""An overhang pushed slowly past the eave until it breaks off.

A pack of the scenario's snow (its lattice, radius and layers, uniform density
and moisture), 4 particles wide and long enough for three beam lengths, lies
with its lower edge at the eave of a shed roof of the scenario's pitch. The
roof does not hold it by adhesion, and by friction only as much as the pitch
needs (frictionless when flat; ``tan(theta) + 0.1`` pitched), so that the push
alone moves it. The pack settles (simulate.settle, as a run starts); then its
two uphill rows become a grip, 1e9 times heavier and carried along the slope
toward the eave at ``speed`` (ramped over 0.3 s; a sudden start shocks the
pack). The grip's bonds, and those of the next row, cannot break: a clamp must
not be where the sample fails. Every ~15 ms the bonds are checked; when a
piece of two rows or more has come off, the overhang it had is the break
length, compared with beam theory for a self-weighted cantilever,

    3 rho g cos(theta) L^2 / h + rho g sin(theta) L = sigma_t

(the root's bending stress 6 M / h^2 plus the axial pull of the overhang's
weight along the slope; h the pack's depth, sigma_t the configured tensile
strength). The stress the beam formula gives at the measured break length is
reported as the pack's strength in bending.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from snowslide.analysis.blocks import fragments
from snowslide.config import Scenario
from snowslide.config.lattice import lattice_steps
from snowslide.lab.loading import DT_SAFETY, HEAVY
from snowslide.lab.specimen import configured_strengths, snow_of
from snowslide.physics.constants import law_constants
from snowslide.scene import build_scene
from snowslide.simulate import Engine
from snowslide.simulate.settle import settle
from snowslide.simulate.stability import critical_dt

RAMP = 0.3  # [s] the push's ramp
SPEED = 0.05  # [m/s] quasi-static: half of it breaks the overhang at the same length
CHECK = 0.015  # [s] between checks of the bonds
CHUNK = 5  # steps between resets of the grip (gravity moves it ~1e-7 m between)
WIDTH = 4  # particles across the eave


@dataclass
class CantileverResult:
    density: float
    moisture: float
    pitch_deg: float
    depth_m: float
    break_length_m: float | None  # None: it never broke
    beam_length_m: float
    crack_past_eave_m: float | None  # where the crack formed, past the eave
    strength_pa: float | None  # the beam formula's stress at break_length
    target_pa: float
    particles: int
    dt: float

    @property
    def ratio(self) -> float | None:
        """Measured over beam-theory break length."""
        if self.break_length_m is None:
            return None
        return self.break_length_m / self.beam_length_m

    def row(self) -> dict:
        return {
            "test": "cantilever",
            "axis": "slope",
            "density_kg_m3": self.density,
            "moisture": self.moisture,
            "pitch_deg": self.pitch_deg,
            "depth_m": self.depth_m,
            "break_length_m": self.break_length_m,
            "beam_length_m": self.beam_length_m,
            "length_ratio": self.ratio,
            "crack_past_eave_m": self.crack_past_eave_m,
            "strength_pa": self.strength_pa,
            "target_pa": self.target_pa,
            "youngs_modulus_pa": None,
            "failure_strain": None,
            "particles": self.particles,
            "dt_s": self.dt,
        }


def beam_length(rho: float, theta: float, h: float, sigma: float, g: float) -> float:
    """The overhang [m] at which the root's stress reaches ``sigma`` [Pa]."""
    a = 3.0 * rho * g * math.cos(theta) / h
    b = rho * g * math.sin(theta)
    return (-b + math.sqrt(b * b + 4.0 * a * sigma)) / (2.0 * a)


def beam_stress(rho: float, theta: float, h: float, length: float, g: float) -> float:
    """The root's stress [Pa] of an overhang ``length`` [m] long."""
    return (
        3.0 * rho * g * math.cos(theta) * length**2 / h
        + rho * g * math.sin(theta) * length
    )


def cantilever(
    scenario: Scenario,
    density: float | None = None,
    moisture: float | None = None,
    speed: float = SPEED,
    progress=None,
) -> CantileverResult:
    """Push the scenario's snow past the eave until an overhang breaks off."""
    scenario = scenario.resolved()
    d0, w0 = snow_of(scenario)
    rho = d0 if density is None else float(density)
    w = w0 if moisture is None else float(moisture)
    pack = scenario.snowpack
    theta = math.radians(scenario.roof.pitch_deg)
    dy, dz, _ = lattice_steps(pack.lattice, pack.radius)
    h = pack.nz * dz if pack.lattice == "hcp" else pack.nz * 2.0 * pack.radius
    g = 9.81
    sigma = configured_strengths(scenario, rho, w)[0]
    l_beam = beam_length(rho, theta, h, sigma, g)
    rows = max(12, math.ceil((3.0 * l_beam + 0.1) / dy) + 3)
    mu = 0.0 if scenario.roof.pitch_deg < 1.0 else round(math.tan(theta) + 0.1, 6)
    sc = scenario.with_overrides(
        {
            "snowpack.nx": WIDTH, "snowpack.ny": rows,
            "snowpack.density_min": rho, "snowpack.density_max": rho,
            "snowpack.moisture_min": w, "snowpack.moisture_max": w,
            "snowpack.eave_gap": 0.0, "roof.length": "auto", "roof.width": "auto",
            "roof.mu_static": mu, "roof.mu_kinetic": mu, "roof.adhesion": 0.0,
            "roof.walls": False,  # a rig: the roof's edge alone
        }
    )  # fmt: skip
    scene = build_scene(sc)
    model, state = scene.model, scene.state
    roof = model.roof
    up = roof.up[0]
    s = roof.local(0, state.x)[:, 1]
    grip = s >= s.max() - 2.0 * dy + 1e-9
    near = s >= s.max() - 3.0 * dy + 1e-9
    laws = law_constants(model, state.density, state.moisture)
    strong = near[model.bonds.i] | near[model.bonds.j]
    laws = laws._replace(
        limit=np.where(strong, 1e3 * laws.limit, laws.limit),
        cohesion=np.where(strong, 1e3 * laws.cohesion, laws.cohesion),
    )
    dt = DT_SAFETY * critical_dt(model, laws, state.x).dt
    settle(model, state, dt)
    heavy = dataclasses.replace(model, mass=np.where(grip, HEAVY, 1.0) * model.mass)
    engine = Engine(heavy, state, dt, constants=laws)
    xg = state.x[grip].copy()
    min_piece = 2 * WIDTH * pack.nz
    t_max = (3.0 * l_beam + 0.1) / speed + RAMP
    check = max(1, round(CHECK / (CHUNK * dt)))
    attached_prev = np.ones(model.n, dtype=bool)
    root = np.flatnonzero(grip)[0]
    n_chunks, t = 0, 0.0
    result = dict(break_length_m=None, crack_past_eave_m=None, strength_pa=None)
    while t < t_max:
        if engine.advance(CHUNK) != 0:
            raise RuntimeError("the cantilever went non-finite")
        n_chunks += 1
        t = n_chunks * CHUNK * dt
        moved = speed * (t * t / (2.0 * RAMP) if t < RAMP else t - 0.5 * RAMP)
        state.x[grip] = xg - moved * up
        state.v[grip] = -speed * min(1.0, t / RAMP) * up
        state.omega[grip] = 0.0
        if n_chunks % check:
            continue
        if progress is not None:
            progress(min(t / t_max, 1.0))
        labels = fragments(model.n, model.bonds.i, model.bonds.j, state.intact)
        attached = labels == labels[root]
        if attached_prev.sum() - attached.sum() >= min_piece:
            y = roof.local(0, state.x)[:, 1]  # the piece moved < 1 mm since
            piece = attached_prev & ~attached
            overhang = float(-y[attached_prev].min() + 0.5 * dy)
            result = dict(
                break_length_m=overhang,
                crack_past_eave_m=float(-y[piece].max() + 0.5 * dy),
                strength_pa=beam_stress(rho, theta, h, overhang, g),
            )
            break
        attached_prev = attached
    return CantileverResult(
        density=rho, moisture=w, pitch_deg=scenario.roof.pitch_deg, depth_m=h,
        beam_length_m=l_beam, target_pa=sigma, particles=model.n, dt=dt, **result,
    )  # fmt: skip
