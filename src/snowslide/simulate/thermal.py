"""Heat and water of the pack over a slow step (DESIGN §10).

:class:`Thermal` advances every particle's enthalpy and water by explicit
steps (sub-stepped below a tenth of the fastest heat time constant):

- conduction along intact bonds (physics.thermal.bond_conductance with
  Sturm's conductivity), so a crack insulates;
- exchange with the air and sunshine at the free surface. A particle's free
  surface is measured from its bonds: the sum of its missing bonds' unit
  vectors (minus the sum of its bond vectors) points out of the snow, and its
  length over a flat face's (FACE_OPENING) times that face's area per site
  (FACE_AREA r^2) is the exposed area; the part facing the roof while it
  touches the roof takes the roof's heat instead;
- heat from inside through the roof into the base; once the base's contact
  is at 0 degC that heat melts it at the contact, into interface water. None
  reaches the base within ``roof.cold_eave`` of its face's eave (the
  unheated overhang beyond the wall, research file §7: overhangs get no heat
  from the house, Nakamura's eaves reached 0.5 m out): there the outside air
  under the roof sheet exchanges with the base instead (thermal
  ``soffit_u_value``), so that strip stays as cold as the air keeps it and
  water from above refreezes there (an ice dam) until the air warms it;
- water beyond the irreducible content (Coléou-Lesaffre) drains one bonded
  neighbour down per step (water reaching cold snow refreezes there,
  releasing its latent heat); at the base it becomes interface water
  (State.roof_water), which runs down the roof from base particle to base
  particle and off the eave (runoff), and refreezes where the base is cold;
- overburden settles the snow at Crocus's compactive viscosity (wet
  settlement: the viscosity falls with the water).

The thaw must not depend on the particle size (DESIGN §10): a base particle
of r = 7.5 cm that had to reach 0 degC as a whole before any water formed
first held water after more than 30 h of the resolution test's pack, where
the 1-D continuum's base reaches 0 degC at 7.4 h. So a particle that meets
the roof or the air carries a 1-D finite-volume profile of its enthalpy
(State.heat_cells: HEAT_CELLS slabs of its site, area FACE_AREA r^2 and
thickness vol / area, along the boundary's normal, slab 0 at the boundary;
they sum to State.heat). The boundary's flux enters slab 0 at the contact
temperature of slab 0 and the outside through half a slab
(physics.thermal.contact_temperature); its bonds' heat enters its last slab,
and they conduct between the particles' centres (the mean of the two middle
slabs). Where the roof's contact reaches 0 degC the flux beyond what
conducts into slab 0 melts the base at the contact, into interface water,
while the snow above is still cold; interface water refreezes into a
profiled base only while its contact is below 0 degC. A profile rather than
a boundary layer of assumed shape: it follows any history of the flux (the
roof's heat falls as the base warms; the air swings) with no similarity
assumption, costs HEAT_CELLS numbers a particle, and with the bond heat at
its far end it reduces exactly to the lattice where the boundary is at
rest. Four slabs: eight moved the resolution test's first water by < 1 %.
The explicit sub-steps (kernels.heat, compiled: the same on every processor
kind) stay below a tenth of the thinnest slab's time constant as well.

The mechanical mass stays the Model's (a departure: melt and drainage move
mass only in the heat and water budget, State.snow_mass). A particle with
less than MELTED of its ice left has melted away: it exchanges no more heat. Energy is
conserved exactly by construction (every flux is added to one side and taken
from the other, or counted in State.water_totals); tests check it.
"""

from __future__ import annotations

import numpy as np

from snowslide.errors import ScenarioError
from snowslide.kernels.heat import (
    SIDE_AIR,
    SIDE_NONE,
    SIDE_ROOF,
    TOTAL_HEAT,
    TOTAL_RUNOFF,
    TOTAL_RUNOFF_HEAT,
    heat_substeps,
    lowest_neighbour,
)
from snowslide.physics import thermal as th
from snowslide.physics.creep import crocus_viscosity
from snowslide.physics.roof import ADHERED, FROZEN, WET

FREEZE_BELOW = -0.05  # [degC] a base colder than this is frozen to the roof
MAX_DENSITY = 600.0  # [kg/m^3] wet settlement stops here (firn-like snow)


# [-] of its mass: a particle with less ice left has melted away, and
# exchanges no more heat (its last ice would take the explicit step's limit,
# which falls with the square of the mass, to seconds: a 12 h thaw of a
# house stalled on one melting grain, benchmarks/LOG.md 2026-12-25 13:45)
MELTED = 0.01


class Thermal:
    """The pack's heat and water under ``air`` (config.weather.AirSeries).

    model, thermal : the run's Model and config.weather.Thermal
    cold_eave      : roof.cold_eave [m], a number or {surface name: metres}
    """

    def __init__(self, model, thermal, air, cold_eave=0.0) -> None:
        self.model, self.cfg, self.air = model, thermal, air
        b = model.bonds
        self.i, self.j = b.i, b.j
        self.lattice = model.bond_law.lattice or "hcp"
        self.cold = cold_strips(model.roof, cold_eave)

    # -- initial state --------------------------------------------------
    def start(self, state, frozen: bool = True) -> None:
        """Put the pack at ``thermal.snow_initial_c`` (liquid water only at 0
        degC: a colder pack holds none) and its interfaces frozen (``frozen``)
        or, at 0 degC, adhered."""
        m = self.model.mass
        t0 = self.cfg.snow_initial_c
        state.snow_mass[:] = m
        liquid = m * state.moisture if t0 >= 0.0 else np.zeros_like(m)
        state.heat[:] = th.heat_of(t0, liquid, m)
        state.roof_water[:] = 0.0
        state.refrozen[:] = 0.0
        state.water_totals[:] = 0.0
        self._derive(state)
        state.contact_c[:] = state.temperature
        state.roof_state[:] = FROZEN if (frozen and t0 < FREEZE_BELOW) else ADHERED

    # -- geometry of the step -------------------------------------------
    def _surfaces(self, state):
        """(air area, roof area, up-cosine of the outward normal, base mask,
        cold-eave mask (the base over the outside air), per bond unit
        vectors' length) of every particle."""
        model, x = self.model, state.x
        i, j, ok = self.i, self.j, state.intact
        r = model.radius
        d = x[j[ok]] - x[i[ok]]
        dist = np.linalg.norm(d, axis=1)
        e = d / dist[:, None]
        inward = np.stack(
            [_sums(i[ok], e[:, c], model.n) - _sums(j[ok], e[:, c], model.n)
             for c in range(3)], axis=1
        )  # fmt: skip
        length = np.linalg.norm(inward, axis=1)
        nbonds = np.bincount(i[ok], minlength=model.n) + np.bincount(
            j[ok], minlength=model.n
        )
        face, opening = th.FACE_AREA[self.lattice], th.FACE_OPENING[self.lattice]
        area = face * r * r * np.minimum(length / opening, 3.0)
        area = np.where(nbonds == 0, 2.0 * np.pi * r * r, area)  # a loose grain
        outward = -inward / np.maximum(length, 1e-12)[:, None]
        touching = model.roof.touches_roof(state.roof_face)  # a wall gives no roof heat
        fc = np.where(touching, state.roof_face, 0)
        normal = model.roof.normal[fc]
        facing = np.maximum(-_dot(outward, normal), 0.0)
        roof_area = np.where(touching, face * r * r * np.maximum(facing, 0.5), 0.0)
        soffit = np.zeros(model.n, dtype=bool)
        if self.cold is not None:  # the outside air beneath the cold eave
            soffit = touching & self.cold.covers(x, fc)
        air_area = np.maximum(area - np.where(touching, area * facing, 0.0), 0.0)
        return air_area, roof_area, outward[:, 2], touching, soffit, (dist, ok)

    # -- the step --------------------------------------------------------
    def step(self, state, t: float, dt: float) -> None:
        """Advance heat and water over [t, t + dt] [s] in place."""
        if dt <= 0.0:
            return
        cfg, model = self.cfg, self.model
        air_area, roof_area, up, base, soffit, (dist, ok) = self._surfaces(state)
        # a particle that has melted away exchanges no more heat (MELTED)
        gone = state.snow_mass < MELTED * model.mass
        i, j = self.i[ok], self.j[ok]
        if gone.any():
            live = ~(gone[i] | gone[j])
            i, j, dist = i[live], j[live], dist[live]
            air_area = np.where(gone, 0.0, air_area)
            roof_area = np.where(gone, 0.0, roof_area)
        vol = state.snow_mass / np.maximum(state.density, 1.0)
        k = th.sturm_conductivity(0.5 * (state.density[i] + state.density[j]))
        g = th.bond_conductance(k, 0.5 * (vol[i] + vol[j]), dist, self.lattice)
        air_c, sun = self.air.air_c(t + 0.5 * dt), self.air.solar(t + 0.5 * dt)
        side = np.where(
            roof_area > 0.0, SIDE_ROOF, np.where(air_area > 0.0, SIDE_AIR, SIDE_NONE)
        ).astype(np.int8)
        self._profiles(state, side)
        # the slabs of a profile: a particle's site as a slab of its face's
        # area A and thickness vol / A, in HEAT_CELLS slabs of k A / dz
        face = th.FACE_AREA[self.lattice] * model.radius**2
        n_cells = state.heat_cells.shape[1]
        g_cell = th.sturm_conductivity(state.density) * face * face * n_cells
        g_cell = g_cell / np.maximum(vol, 1e-30)
        ha = cfg.exchange_w_m2k * air_area
        ua = np.where(soffit, cfg.soffit_u_value, cfg.roof_u_value) * roof_area
        beneath = np.where(soffit, float(air_c), float(cfg.inside_c))
        sun_w = th.solar_absorbed(sun, cfg.albedo, air_area, up)
        # conductance to everything, per particle and per slab: the explicit
        # step's limit
        cond = np.bincount(i, g, model.n) + np.bincount(j, g, model.n) + ha + ua
        capacity = th.C_ICE * state.snow_mass
        tau = np.min(capacity / np.maximum(cond, 1e-30)) if model.n else np.inf
        slab = side != SIDE_NONE
        if slab.any():
            bonds = cond[slab] - ha[slab] - ua[slab]
            per_slab = capacity[slab] / n_cells / (3.0 * g_cell[slab] + bonds)
            tau = min(tau, float(per_slab.min()))
        n_sub = max(1, int(np.ceil(dt / (0.1 * tau))))
        scratch = np.empty((2, model.n))
        film_before = state.roof_water.copy()
        self.contact = np.empty(model.n)  # [degC] of each boundary (_drain)
        heat_substeps(
            n_sub, dt / n_sub, i, j, g, side, g_cell, ha, float(air_c), sun_w, ua,
            beneath, state.heat, state.heat_cells, state.snow_mass,
            scratch[0], scratch[1], self.contact, state.roof_water, state.refrozen,
            state.water_totals,
        )  # fmt: skip
        # melted: the contact at 0 degC made water over the step (where it is
        # below, the kernel's melt is round-off, refrozen in _drain)
        melted = base & (self.contact >= 0.0) & (state.roof_water > film_before)
        self._drain(state, base)
        self._settle(state, dt)
        self._derive(state)
        state.contact_c[:] = np.where(
            side == SIDE_ROOF, self.contact, state.temperature
        )
        self._interfaces(state, base, melted)

    def _profiles(self, state, side) -> None:
        """Lay a particle's slabs at its temperature where what it meets
        changed (or it meets nothing); elsewhere spread over its slabs what
        the step's other changes (drainage, refreezing) put in its enthalpy:
        heat that left with drained water from the slabs that held water, the
        rest evenly."""
        cells, heat = state.heat_cells, state.heat
        n_cells = cells.shape[1]
        fresh = (side != state.heat_side) | (side == SIDE_NONE)
        cells[fresh] = (heat[fresh] / n_cells)[:, None]
        keep = ~fresh
        if keep.any():
            delta = heat[keep] - cells[keep].sum(axis=1)
            kept = cells[keep]
            # water that drained away leaves the slabs that held it (their
            # enthalpy above ice at 0 degC), not a share of every slab: spread
            # evenly, it cooled a wet grain's dry slabs step after step, far
            # below any air or roof it met (benchmarks/LOG.md)
            water = np.maximum(kept, 0.0)
            held = water.sum(axis=1)
            taken = np.where(delta < 0.0, np.maximum(delta, -held), 0.0)
            share = water / np.maximum(held, 1e-300)[:, None]
            kept += taken[:, None] * share + ((delta - taken) / n_cells)[:, None]
            cells[keep] = kept
        state.heat_side[:] = side

    def _drain(self, state, base) -> None:
        """Excess water one neighbour down; at the base to the interface; the
        interface water one base particle down the roof and off the eave."""
        model, x = self.model, state.x
        m, heat = state.snow_mass, state.heat
        liquid = th.liquid_of(heat, m)
        hold = th.irreducible_water(state.density) * m
        excess = np.maximum(liquid - hold, 0.0)
        below = self._lower_neighbour(state, x[:, 2], base_only=False)
        # base particles hand their excess to the interface
        to_film = excess * base
        to_snow = np.where(~base & (below >= 0), excess, 0.0)
        drip = np.where(~base & (below < 0), excess, 0.0)
        moved = to_film + to_snow + drip
        m -= moved
        heat -= th.L_FUSION * moved
        to = np.where(below >= 0, below, 0)
        m += _sums(to, to_snow, len(m))
        heat += _sums(to, th.L_FUSION * to_snow, len(m))
        state.roof_water += to_film
        totals = state.water_totals
        totals[TOTAL_RUNOFF] += float(drip.sum())
        totals[TOTAL_RUNOFF_HEAT] += th.L_FUSION * float(drip.sum())
        # interface water runs down the roof, one base particle a step
        film = state.roof_water
        fc = np.where(state.roof_face >= 0, state.roof_face, 0)
        if model.roof.is_mesh:  # facets' frames differ: downhill is down in z
            along = x[:, 2].copy()
        else:
            along = _dot(x - model.roof.origin[fc], model.roof.up[fc])
        down = self._lower_neighbour(state, along, base_only=True, base=base)
        carry = film.copy()
        film[:] = 0.0
        off = np.where(down < 0, carry, 0.0)
        film += _sums(np.where(down >= 0, down, 0), np.where(down >= 0, carry, 0.0),
                      len(film))  # fmt: skip
        totals[TOTAL_RUNOFF] += float(off.sum())
        totals[TOTAL_RUNOFF_HEAT] += th.L_FUSION * float(off.sum())
        # interface water under cold snow freezes into it. Where the particle
        # has a profile at the roof, only where the contact is below 0 C, into
        # the slab at the roof, up to its cold: at a contact at 0 C the water
        # stays water while the snow above is still cold (the heat it takes
        # is the conduction from the contact, already in the step)
        roof_side = state.heat_side == SIDE_ROOF
        cells = state.heat_cells
        at_roof = np.where(self.contact < 0.0, cells[:, 0], 0.0)
        cold = np.maximum(-np.where(roof_side, at_roof, heat), 0.0) / th.L_FUSION
        freeze = np.minimum(film, cold) * base
        film -= freeze
        m += freeze
        heat += th.L_FUSION * freeze
        cells[:, 0] += np.where(roof_side, th.L_FUSION * freeze, 0.0)
        state.refrozen[:] = np.minimum(
            state.refrozen + freeze / np.maximum(m, 1e-30), 1.0
        )

    def _lower_neighbour(self, state, height, base_only: bool, base=None):
        """Per particle the intact bonded neighbour lowest in ``height`` that is
        lower by more than a quarter radius, or -1 (base_only: both touching
        the roof)."""
        n, r = self.model.n, self.model.radius
        ok = state.intact
        i, j = self.i[ok], self.j[ok]
        if base_only:
            keep = base[i] & base[j]
            i, j = i[keep], j[keep]
        best = np.full(n, -1, dtype=np.int64)
        lowest_neighbour(i, j, height, 0.25 * r, best, np.zeros(n))
        return best

    def _settle(self, state, dt: float) -> None:
        """Overburden settlement over ``dt`` [s] (physics.thermal.settlement_rate):
        the stress is the weight of the snow above a particle's height over the
        roof, sigma = rho g cos(pitch) (h_top - h)."""
        model, x = self.model, state.x
        on = model.roof.touches_roof(state.roof_face)
        if not on.any():
            return
        roof = model.roof
        fc = np.where(on, state.roof_face, 0)
        hgt = _dot(x - roof.origin[fc], roof.normal[fc])
        top = float(hgt[on].max()) + float(model.radius.max())
        cos = np.abs(roof.normal[fc, 2])
        stress = state.density * th.GRAVITY * cos * np.maximum(top - hgt, model.radius)
        temp = th.temperature_of(state.heat, state.snow_mass)
        wet = th.liquid_of(state.heat, state.snow_mass) / np.maximum(
            state.snow_mass, 1e-30
        )
        eta = crocus_viscosity(state.density, temp, wet)
        rate = th.settlement_rate(state.density, stress, eta)
        state.density[:] = np.minimum(state.density + dt * rate, MAX_DENSITY)

    def _derive(self, state) -> None:
        """Temperature [degC] and moisture [-] from heat and mass."""
        m = np.maximum(state.snow_mass, 1e-30)
        state.temperature[:] = th.temperature_of(state.heat, m)
        state.moisture[:] = np.clip(th.liquid_of(state.heat, m) / m, 0.0, 1.0)

    def _interfaces(self, state, base, melted) -> None:
        """The roof interfaces follow the base at the contact: wet where
        interface water is or the contact melted over the step, frozen where
        the contact is cold (State.contact_c), adhered (Eq. 10) at 0 degC and
        dry. The contact's temperature, not the base particle's mean: a
        particle of 15 cm whose contact melts, or has thawed to -0.5 degC,
        under snow still at -3 degC holds what its contact holds, so the
        frozen share of a base and its strength are the same at any particle
        size."""
        touching = state.roof_face >= 0
        rs = state.roof_state
        wet = touching & ((state.roof_water > 0.0) | melted)
        cold = touching & ~wet & (state.contact_c < FREEZE_BELOW)
        thawed = touching & ~wet & ~cold & (rs != 0)
        rs[wet] = WET
        # a base that refreezes freezes on again only where it rests
        rs[cold & (state.roof_stuck != 0)] = FROZEN
        rs[thawed & (rs == FROZEN)] = ADHERED
        rs[thawed & (rs == WET)] = ADHERED

    def energy(self, state) -> float:
        """Heat in the snow, its interface water and its runoff, less what came
        in from the air and the roof [J]: constant (tests)."""
        totals = state.water_totals
        held = float(state.heat.sum()) + th.L_FUSION * float(state.roof_water.sum())
        return held + totals[TOTAL_RUNOFF_HEAT] - totals[TOTAL_HEAT]

    def water(self, state) -> float:
        """Mass in the snow, at its interface and run off [kg]: constant."""
        return float(state.snow_mass.sum() + state.roof_water.sum()) + float(
            state.water_totals[TOTAL_RUNOFF]
        )


def _sums(index, values, n):
    """(n,) sums of ``values`` by ``index``, in the order given: what np.add.at
    would add, in a fraction of its time."""
    return np.bincount(index, weights=values, minlength=n)


def _dot(a, b):
    """Dot products along the last axis (of 3), in a fixed order: einsum's
    sums of products may take another order on another processor."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


class ColdStrips:
    """The cold eave strips of a roof's faces (module docstring): ``width``
    (F,) [m] up the slope from each face's eave; a mesh face's eave is its
    eave segments (RoofGeometry.eave_segments lying in its plane), a built-in
    face's the line where the slope coordinate along ``up`` from ``origin``
    is 0."""

    def __init__(self, roof, width) -> None:
        self.roof, self.width = roof, width
        self.segments = [np.zeros((0, 2, 3))] * roof.n_faces
        if roof.is_mesh:
            seg = roof.eave_segments
            for f in np.flatnonzero(width > 0.0):
                off = (seg - roof.origin[f]) @ roof.normal[f]  # (E, 2)
                self.segments[f] = seg[np.all(np.abs(off) < EAVE_PLANE, axis=1)]

    def covers(self, x, face):
        """(N,) bool: the contact of a particle at ``x`` (N, 3) [m] on ``face``
        (N,) lies within its face's strip."""
        roof, width = self.roof, self.width
        if not roof.is_mesh:
            s = _dot(x - roof.origin[face], roof.up[face])
            return s < width[face]
        inside = np.zeros(len(x), dtype=bool)
        for f in np.flatnonzero(width > 0.0):
            on = np.flatnonzero(face == f)
            seg = self.segments[f]
            if len(on) == 0 or len(seg) == 0:
                continue
            n = roof.normal[f]
            p = x[on] - np.outer((x[on] - roof.origin[f]) @ n, n)  # the contact
            a, d = seg[:, 0], seg[:, 1] - seg[:, 0]  # (E, 3)
            u = _dot(p[:, None, :] - a[None], d[None]) / np.maximum(_dot(d, d), 1e-30)
            near = a[None] + np.clip(u, 0.0, 1.0)[..., None] * d[None]
            dist = np.linalg.norm(p[:, None, :] - near, axis=2).min(axis=1)
            inside[on] = dist < width[f]
        return inside


EAVE_PLANE = 0.01  # [m] an eave segment within this of a face's plane is its


def cold_strips(roof, cold_eave) -> ColdStrips | None:
    """The roof's :class:`ColdStrips` from ``roof.cold_eave`` (a number, or
    {surface name: metres}), None where every strip is 0; a one-line
    ScenarioError for an unknown surface or a strip not shorter than its
    face."""
    groups = [str(g) for g in roof.groups]
    if isinstance(cold_eave, dict):
        unknown = sorted(set(cold_eave) - set(groups))
        if unknown:
            raise ScenarioError(
                f"roof.cold_eave: no surface {unknown[0]!r}; the roof's surfaces "
                f"are {', '.join(map(repr, groups))}"
            )
        by_group = np.array([float(cold_eave.get(g, 0.0)) for g in groups])
    else:
        by_group = np.full(len(groups), float(cold_eave))
    width = np.where(roof.face_is_roof, by_group[roof.face_group], 0.0)
    if not np.any(width > 0.0):
        return None
    bad = np.flatnonzero((width < 0.0) | (width >= roof.length))
    if len(bad):
        f = int(bad[0])
        raise ScenarioError(
            f"roof.cold_eave = {width[f]:g} m on surface "
            f"{groups[roof.face_group[f]]!r}: allowed 0 <= metres < its length "
            f"{roof.length[f]:g} m"
        )
    return ColdStrips(roof, width)
