"""The heat sub-steps of simulate.thermal, compiled (DESIGN §10).

One call advances every particle's enthalpy by ``n_sub`` explicit steps of
``h`` seconds: conduction along bonds between particles' mean temperatures,
and at a particle that meets the roof or the air a profile of HEAT_CELLS
slabs along that boundary's normal (state.heat_cells; slab 0 at the
boundary) whose slab 0 takes the boundary's flux at the contact temperature
(physics.thermal.contact_temperature) and whose last slab takes its bonds',
which conduct between the particles' centres (the mean of the middle slabs:
simulate.thermal's module docstring says why). Where the roof's contact
reaches 0 degC the flux beyond what conducts into slab 0 melts ice at the
contact, into interface water at once. Compiled (no fastmath), so the same
on every processor kind.
"""

from __future__ import annotations

from numba import njit

from snowslide import _jitcache  # noqa: F401  (before any @njit)
from snowslide._jitcache import JIT
from snowslide.physics.thermal import (
    L_FUSION,
    cell_temperature,
    contact_temperature,
)

SIDE_NONE, SIDE_ROOF, SIDE_AIR = 0, 1, 2
# the columns of State.water_totals (4,): the heat come in from the air and
# the roof [J], the water run off [kg] and its heat [J] (simulate.thermal
# adds those two), and the melt [kg], since the start
TOTAL_HEAT, TOTAL_RUNOFF, TOTAL_RUNOFF_HEAT, TOTAL_MELT = 0, 1, 2, 3


@njit(**JIT)
def bond_heat(i, j, g, temp, q):
    """q (N,) [W] = the heat along the bonds (i, j) of conductance g [W/K]
    between particles at ``temp`` [degC] (q zeroed first)."""
    q[:] = 0.0
    for b in range(i.shape[0]):
        f = g[b] * (temp[j[b]] - temp[i[b]])
        q[i[b]] += f
        q[j[b]] -= f


@njit(**JIT)
def node_temperature(p, side, heat, mass, cells):
    """[degC] particle p's temperature at its centre, the lattice's node: with
    a profile the mean of its two middle slabs' (HEAT_CELLS even), else its
    enthalpy's."""
    if side == SIDE_NONE:
        return cell_temperature(heat, mass)
    nc = cells.shape[1]
    m = max(mass / nc, 1e-30)
    mid = nc // 2
    return 0.5 * (
        cell_temperature(cells[p, mid - 1], m) + cell_temperature(cells[p, mid], m)
    )


@njit(**JIT)
def profile_step(p, h, q_in, q_out, melt_g, melt_t, g_cell, mass, cells):
    """One explicit step ``h`` [s] of particle p's slabs: ``q_in`` [W] into
    its last slab (bonds), the boundary at slab 0 (``q_out`` [W] from a fixed
    flux; ``melt_g`` [W/K] to ``melt_t`` [degC] through the contact:
    physics.thermal.contact_temperature), ``g_cell`` [W/K] between slabs.
    Returns (heat into slab 0 [W], melt at the contact [W], the contact's
    temperature [degC])."""
    nc = cells.shape[1]
    m = max(mass / nc, 1e-30)
    t0 = cell_temperature(cells[p, 0], m)
    g0 = 2.0 * g_cell
    ts = contact_temperature(melt_g, melt_t, q_out, g0, t0)
    into = g0 * (ts - t0)
    melt = melt_g * (melt_t - ts) + q_out - into  # > 0 only where ts = 0
    t_prev = t0
    for k in range(nc - 1):
        t_next = cell_temperature(cells[p, k + 1], m)
        f = h * g_cell * (t_next - t_prev)
        cells[p, k] += f
        cells[p, k + 1] -= f
        t_prev = t_next
    cells[p, 0] += h * into
    cells[p, nc - 1] += h * q_in
    return into, max(melt, 0.0), ts


@njit(**JIT)
def heat_substeps(n_sub, h, i, j, g, side, g_cell, ha, air_c, sun, ua, beneath,
                  heat, cells, mass, temp, q, contact, film, refrozen,
                  totals):  # fmt: skip
    """``n_sub`` steps of ``h`` [s] (module docstring), in place.

    i, j, g   : (B,) bonds and their conductance [W/K]
    side      : (N,) int8 what slab 0 meets (SIDE_*); g_cell (N,) [W/K]
    ha, sun   : (N,) [W/K] air exchange h A, [W] sunshine absorbed; air_c [degC]
    ua        : (N,) [W/K] roof heat U A from ``beneath`` (N,) [degC]: the
                inside, or the outside air under a cold eave
    # outputs
    heat, cells, mass : (N,) [J], (N, C) [J], (N,) [kg]; temp, q (N,) scratch
    contact           : (N,) [degC] the boundary's temperature (the last step's;
                        a particle with no profile: its own)
    film, refrozen    : (N,) [kg] interface water, [-] refrozen share
    totals            : (4,) State.water_totals (TOTAL_HEAT, TOTAL_MELT)
    """
    n = heat.shape[0]
    for _ in range(n_sub):
        for p in range(n):
            temp[p] = node_temperature(p, side[p], heat[p], mass[p], cells)
        bond_heat(i, j, g, temp, q)
        for p in range(n):
            before = max(heat[p], 0.0)
            q_air = ha[p] * (air_c - temp[p]) + sun[p]
            if side[p] == SIDE_ROOF:
                into, melt, contact[p] = profile_step(
                    p,
                    h,
                    q[p] + q_air,
                    0.0,
                    ua[p],
                    beneath[p],
                    g_cell[p],
                    mass[p],
                    cells,
                )
                boundary = q_air + into + melt
            elif side[p] == SIDE_AIR:
                into, melt, contact[p] = profile_step(
                    p, h, q[p], sun[p], ha[p], air_c, g_cell[p], mass[p], cells
                )
                cells[p, 0] += h * melt  # melt at the surface: water in slab 0
                boundary, melt = into + melt, 0.0
            else:
                heat[p] += h * (q[p] + q_air)
                boundary, melt = q_air, 0.0
                contact[p] = temp[p]
            if side[p] != SIDE_NONE:
                total = 0.0
                for k in range(cells.shape[1]):
                    total += cells[p, k]
                heat[p] = total
            totals[TOTAL_HEAT] += h * boundary
            if melt > 0.0:  # ice at 0 degC melts at the contact: interface water
                water = min(h * melt / L_FUSION, mass[p])
                mass[p] -= water
                film[p] += water
                totals[TOTAL_MELT] += water
                rest = h * melt - L_FUSION * water  # none left to melt: heat
                cells[p, 0] += rest
                heat[p] += rest
            liquid = max(heat[p], 0.0)
            totals[TOTAL_MELT] += max(liquid - before, 0.0) / L_FUSION
            froze = max(before - liquid, 0.0) / L_FUSION
            if froze > 0.0:
                refrozen[p] = min(refrozen[p] + froze / max(mass[p], 1e-30), 1.0)


@njit(**JIT)
def lowest_neighbour(i, j, height, reach, best, best_drop):
    """best (N,) [in: -1] = per particle the bonded neighbour (bonds i, j)
    lowest in ``height`` (N,) [m] that is lower by more than ``reach`` (N,)
    [m]; of equal drops the first in the order i -> j over the bonds, then
    j -> i. best_drop (N,) scratch."""
    for k in range(2 * i.shape[0]):
        b = k % i.shape[0]
        a, o = (i[b], j[b]) if k < i.shape[0] else (j[b], i[b])
        drop = height[a] - height[o]
        if drop > reach[a] and (best[a] < 0 or drop > best_drop[a]):
            best[a] = o
            best_drop[a] = drop
