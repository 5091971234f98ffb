"""The step of ``snowslide.kernels.step.advance`` in plain vectorised numpy.

A reference for the benchmark (how much the compiled kernels buy) and a second,
independent reading of the kernels' laws: bonds (Eqs. 2, 3, 5 with the shear
spring turned into the new tangent plane), unbonded contacts of broken bonds'
pairs and of the full Verlet rows (pairs never bonded), roof and ground
contacts with their Coulomb-capped springs, gravity, symplectic Euler, and
the Verlet rebuild at half the skin (here with scipy's cKDTree). Forces are
scattered with ``np.add.at``.

It works on copies of an engine's arrays (``NumpyStep.from_engine``) and follows
the same trajectory as the kernels to rounding (tests/unit/test_numpy_baseline.py).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from snowslide.kernels.groups import FAST_STEPS, MAX_FAST, REACH_CAP
from snowslide.kernels.step import STATUS_NONFINITE, STATUS_OK
from snowslide.physics.roof import (
    ADHERED,
    DRY,
    FILM_DRAG,
    FROZEN,
    SLIDE_WET_SCALE,
    STICK_SPEED,
    WET,
)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1] + a[:, 2] * b[:, 2]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def _f32(a: np.ndarray) -> np.ndarray:
    """Rounded through float32, as the kernels pass a bond's far-end force."""
    return a.astype(np.float32).astype(np.float64)


def _norm(a: np.ndarray) -> np.ndarray:
    return np.sqrt(_dot(a, a))


def _contact_velocity(v, omega, i, j, n, r_i, r_j):
    """Velocity of j's contact point relative to i's (contact at r_i along n)."""
    ci = _cross(omega[i], n)
    cj = _cross(omega[j], n)
    return v[j] - v[i] - r_j[:, None] * cj - r_i[:, None] * ci


def capped_spring(u, w, dt, k_t, eta_t, cap):
    """Coulomb-capped tangential spring-dashpot, one step, on (M, 3) rows.

    u, w  : (M, 3) spring [m] (in the tangent plane) and relative velocity [m/s]
    k_t   : float spring [N/m]; eta_t, cap : (M,) dashpot [N s/m], cap [N]
    Returns (force, new spring, slipped) like ``physics.friction.capped_spring``.
    """
    u = u + w * dt
    f = k_t * u + eta_t[:, None] * w
    mag = _norm(f)
    slipped = mag > cap
    f[slipped] *= (cap[slipped] / mag[slipped])[:, None]
    u[slipped] = f[slipped] / k_t
    return f, u, slipped


class NumpyStep:
    """State and laws of one engine, stepped with numpy only."""

    def __init__(self, arrays: dict[str, np.ndarray], params: dict[str, float]) -> None:
        self.a = {k: np.array(v, copy=True) for k, v in arrays.items()}
        self.p = dict(params)
        self.rebuilds = 0
        n = len(self.a["x"])
        self.drag = np.zeros(n)  # [N s/m] glide drag of wet roof contacts
        self.drag_n = np.zeros((n, 3))  # their roof normals
        self._rows()

    @classmethod
    def from_engine(cls, engine) -> NumpyStep:
        """Copies of an engine's Model, State, law constants and parameters."""
        m, c = engine.model, engine.constants
        arrays = {
            **engine.state.arrays(),
            "radius": m.radius,
            "mass": m.mass,
            "inertia": m.inertia,
            "bond_i": m.bonds.i,
            "bond_j": m.bonds.j,
            "rest_length": engine.state.bond_rest,
            **c._asdict(),
            **m.roof.arrays(),
            **{f"surf_{k}": v for k, v in m.surfaces.arrays().items()},
            "force": np.zeros((m.n, 3)),
            "torque": np.zeros((m.n, 3)),
        }
        return cls(arrays, engine.parameters())

    def _rows(self) -> None:
        ptr = self.a["nl_ptr"]
        self.nl_i = np.repeat(np.arange(len(ptr) - 1), np.diff(ptr))

    # -- the step ----------------------------------------------------------
    def advance(self, n_steps: int) -> int:
        """``n_steps`` steps; returns the kernel's status code (0: fine)."""
        skin = self.p["skin"]
        for _ in range(n_steps):
            force, torque = self.forces()
            bad, e = self.integrate(force, torque)
            if bad > 0:
                return STATUS_NONFINITE
            if self.stale(e, skin):
                self.rebuild()
        return STATUS_OK

    def forces(self) -> tuple[np.ndarray, np.ndarray]:
        a = self.a
        n = len(a["x"])
        force = np.zeros((n, 3))
        torque = np.zeros((n, 3))
        force[:, 2] = a["mass"] * self.p["gz"]
        self.bonds(force, torque)
        self.contacts(force, torque)
        self.roof(force)
        self.ground(force)
        return force, torque

    def bonds(self, force: np.ndarray, torque: np.ndarray) -> None:
        """Eqs. (2), (3), (5) on every intact bond, scattered onto both ends; the
        pairs of broken bonds (also those broken now) touch as contacts."""
        a, dt = self.a, self.p["dt"]
        x, v, omega, radius = a["x"], a["v"], a["omega"], a["radius"]
        ratio = self.p["shear_ratio"]
        b = np.flatnonzero(a["intact"])
        i, j = a["bond_i"][b], a["bond_j"][b]
        dv = x[j] - x[i]
        d = _norm(dv)
        n = dv / d[:, None]
        r_i = d * radius[i] / (radius[i] + radius[j])
        r_j = d - r_i
        w = _contact_velocity(v, omega, i, j, n, r_i, r_j)
        wn = _dot(w, n)
        w = w - wn[:, None] * n
        # the stored shear spring, turned into the new tangent plane at its length
        u = a["shear"][b]
        un = _dot(u, n)
        old = _norm(u)
        u = u - un[:, None] * n
        new = _norm(u)
        turn = new > 0.0
        u[turn] *= (old[turn] / new[turn])[:, None]
        u = u + w * dt
        rest = a["rest_length"][b]
        stretch = d - rest
        k_n, eta_n = a["k_n"][b], a["eta_n"][b]
        fn = k_n * stretch + eta_n * wn
        fs = (ratio * k_n)[:, None] * u + (np.sqrt(ratio) * eta_n)[:, None] * w
        # the break tests see the springs alone (physics.bonds.bond_force)
        fn_e = k_n * stretch
        compressive = np.where(fn_e < 0.0, -fn_e, 0.0)
        broken = (stretch > a["limit"][b] * rest) | (
            _norm((ratio * k_n)[:, None] * u)
            > a["cohesion"][b] + self.p["bond_friction"] * compressive
        )
        a["intact"][b[broken]] = False
        a["shear"][b[broken]] = 0.0
        keep = ~broken
        a["shear"][b[keep]] = u[keep]
        i, j, n, fs = i[keep], j[keep], n[keep], fs[keep]
        f = _f32(fn[keep][:, None] * n + fs)  # both ends: the far end's float32
        t = _cross(n, fs)
        np.add.at(force, i, f)
        np.add.at(force, j, -f)
        np.add.at(torque, i, r_i[keep][:, None] * t)
        np.add.at(torque, j, _f32(r_j[keep][:, None] * t))
        # broken bonds: unbonded contacts, the bond's shear slot their spring
        b = np.flatnonzero(~a["intact"])
        i, j = a["bond_i"][b], a["bond_j"][b]
        hist = a["shear"][b]
        # a broken bond's pair pushes from its rest length (physics.contact)
        reach = np.minimum(a["rest_length"][b], radius[i] + radius[j])
        s, f, t_i, t_j = self.contact(i, j, hist, reach)
        a["shear"][b] = hist
        f = _f32(f)
        np.add.at(force, i[s], f)
        np.add.at(force, j[s], -f)
        np.add.at(torque, i[s], t_i)
        np.add.at(torque, j[s], _f32(t_j))

    def contacts(self, force: np.ndarray, torque: np.ndarray) -> None:
        """Unbonded contacts of the Verlet rows (never-bonded pairs), on the row's
        particle only: full rows hold each pair twice."""
        a = self.a
        i, j, hist = self.nl_i, a["nl_j"], a["nl_hist"]
        s, f, t_i, _ = self.contact(i, j, hist, a["radius"][i] + a["radius"][j])
        np.add.at(force, i[s], f)
        np.add.at(torque, i[s], t_i)

    def contact(self, i, j, hist, reach):
        """Spring-dashpot contacts with capped friction of the pairs (i, j).

        hist  : (M, 3) the pairs' tangential springs, updated in place (zeroed
                for pairs apart)
        reach : (M,) centre distance below which a pair pushes [m]
        Returns (touching rows, force on i, torque on i, torque on j) of the
        touching pairs.
        """
        a, p, dt = self.a, self.p, self.p["dt"]
        x, v, omega, radius, mass = a["x"], a["v"], a["omega"], a["radius"], a["mass"]
        dv = x[j] - x[i]
        d2 = _dot(dv, dv)
        d = np.sqrt(d2)
        overlap = reach - d
        # the kernels' test (on d^2): a broken bond's pair starts at exactly
        # its reach L0, where reach - d and reach^2 - d^2 can round apart
        live = (d2 < reach * reach) & (d2 != 0.0)
        hist[~live] = 0.0
        s = np.flatnonzero(live)
        i, j, d, overlap = i[s], j[s], d[s], overlap[s]
        gap = radius[i] + radius[j] - d  # the contact point: mid-way through it
        n = dv[s] / d[:, None]
        k, zeta = p["contact_k"], p["contact_zeta"]
        m_eff = mass[i] * mass[j] / (mass[i] + mass[j])
        eta = 2.0 * zeta * np.sqrt(m_eff * k)
        r_i, r_j = radius[i] - 0.5 * gap, radius[j] - 0.5 * gap
        w = _contact_velocity(v, omega, i, j, n, r_i, r_j)
        wn = _dot(w, n)
        fn = np.maximum(k * overlap + eta * -wn, 0.0)
        u = hist[s]
        un = _dot(u, n)
        kt = p["contact_kt_ratio"] * k
        ft, u, _ = capped_spring(
            u - un[:, None] * n,
            w - wn[:, None] * n,
            dt,
            kt,
            2.0 * zeta * np.sqrt(m_eff * kt),
            p["contact_mu"] * fn,
        )
        hist[s] = u
        c = _cross(n, ft)
        return s, -fn[:, None] * n + ft, r_i[:, None] * c, r_j[:, None] * c

    def roof(self, force: np.ndarray) -> None:
        """Penalty normal force and stick-slip friction of the face under each one."""
        a, p, dt = self.a, self.p, self.p["dt"]
        x, v, r, mass = a["x"], a["v"], a["radius"], a["mass"]
        spring, stuck, face_of = a["roof_spring"], a["roof_stuck"], a["roof_face"]
        face = np.full(len(x), -1, dtype=np.int32)
        dist = r.copy()  # contact below r: the distance to the nearest face
        plate_n = np.zeros_like(x)  # from its nearest point to the centre
        for fc in range(len(a["origin"])):
            rel = x - a["origin"][fc]
            along = rel @ a["across"][fc]
            up = rel @ a["up"][fc]
            h = rel @ a["normal"][fc]
            ca = np.clip(along, 0.0, a["width"][fc])
            cs = np.clip(up, 0.0, a["length"][fc])
            over = (ca == along) & (cs == up)  # else past an edge: from the rim
            e = rel - ca[:, None] * a["across"][fc] - cs[:, None] * a["up"][fc]
            d = np.where(over, np.abs(h), _norm(e))
            side = np.where(h >= 0.0, 1.0, -1.0)[:, None]
            with np.errstate(invalid="ignore", divide="ignore"):
                m = np.where(over[:, None], side * a["normal"][fc], e / d[:, None])
            better = (d < dist) & (over | (d > 0.0))
            face[better], dist[better], plate_n[better] = fc, d[better], m[better]
        spring[(face < 0) | (face != face_of)] = 0.0
        face_of[:] = face
        s = np.flatnonzero(face >= 0)
        if len(s) == 0:
            return
        nrm = plate_n[s]
        vs, m = v[s], mass[s]
        vn = _dot(vs, nrm)
        k = p["roof_k"]
        eta = 2.0 * p["roof_zeta"] * np.sqrt(m * k)
        fn = np.maximum(k * (r[s] - dist[s]) + eta * -vn, 0.0)
        u = spring[s]
        un = _dot(u, nrm)
        kt = p["roof_kt_ratio"] * k
        fc, state = face[s], a["roof_state"][s]
        stuck_s = stuck[s] != 0
        patch = np.pi * r[s] ** 2
        freeze = a["surf_freeze"][fc] * a["freeze_scale"][s] * patch
        hold = a["surf_mu_s"][fc] * fn + np.where(
            state == ADHERED, a["adhesion"][s], np.where(state == FROZEN, freeze, 0.0)
        )
        cap = np.where(stuck_s, hold, a["surf_mu_k"][fc] * fn)
        wet = state == WET
        wet_hold = np.where(stuck_s, a["surf_wet_strength"][fc] * patch, 0.0)
        cap = np.where(wet, a["surf_mu_wet"][fc] * fn + wet_hold, cap)
        vt = vs - vn[:, None] * nrm
        ft, u, slipped = capped_spring(
            u - un[:, None] * nrm,
            -vt,
            dt,
            kt,
            2.0 * np.sqrt(m * kt),
            cap,
        )
        spring[s] = u
        stuck[s[slipped]] = 0
        broke = slipped & ((state == ADHERED) | (state == FROZEN))
        melting = a["freeze_scale"][s] <= SLIDE_WET_SCALE  # roof.broken_interface
        a["roof_state"][s[broke]] = np.where(melting[broke], WET, DRY)
        resting = _dot(vt, vt) < STICK_SPEED**2
        stuck[s[~slipped & resting]] = 1
        self.drag[:] = 0.0
        self.drag[s] = np.where(wet & ~stuck_s, FILM_DRAG * patch, 0.0)
        self.drag_n[s] = nrm
        np.add.at(force, s, fn[:, None] * nrm + ft)

    def ground(self, force: np.ndarray) -> None:
        """The plane z = 0: a spring-dashpot capped at the cover's yield force
        (past it the dent deepens, down to the cover's compaction depth; none
        on rigid ground) and a capped spring in x, y."""
        a, p, dt = self.a, self.p, self.p["dt"]
        x, v, r, mass, spring, dent = (
            a["x"],
            a["v"],
            a["radius"],
            a["mass"],
            a["ground_spring"],
            a["ground_dent"],
        )
        below = x[:, 2] < r
        spring[~below] = 0.0
        dent[~below] = 0.0  # off the ground: the next landing is on fresh cover
        s = np.flatnonzero(below)
        if len(s) == 0:
            return
        k, m = p["ground_k"], mass[s]
        eta = 2.0 * p["ground_zeta"] * np.sqrt(m * k)
        overlap = r[s] - x[s, 2]
        if np.isinf(p["ground_yield"]):
            fn = k * overlap - eta * v[s, 2]
        else:
            cap = p["ground_yield"] * np.pi * r[s] ** 2
            floor = p["ground_max_dent"]  # the cover pressed flat on the ground
            elastic = overlap - dent[s]
            yields = (k * elastic > cap) & (dent[s] < floor)
            dent[s] = np.where(yields, np.minimum(overlap - cap / k, floor), dent[s])
            elastic = overlap - dent[s]
            lifted = elastic <= 0.0  # in its own dent, off the compacted floor
            spring[s[lifted]] = 0.0
            s, elastic, m, eta = s[~lifted], elastic[~lifted], m[~lifted], eta[~lifted]
            fn = np.maximum(k * elastic - eta * v[s, 2], 0.0)
            fn = np.where(dent[s] < floor, np.minimum(fn, cap[~lifted]), fn)
        kt = 0.5 * k
        u = spring[s].copy()
        u[:, 2] = 0.0
        w = -v[s]
        w[:, 2] = 0.0
        ft, u, _ = capped_spring(
            u, w, dt, kt, 2.0 * np.sqrt(m * kt), p["ground_mu"] * np.maximum(fn, 0.0)
        )
        spring[s, :2] = u[:, :2]
        ft[:, 2] = fn
        if not np.isinf(p["ground_yield"]):  # a snow cover ploughs
            ft[:, :2] += self.plough(v[s, :2], r[s], m, overlap[~lifted], dt)
        np.add.at(force, s, ft)

    def plough(self, vh, r, m, depth, dt):
        """(S, 2) [N] the cover's yield stress times the section sunk below
        its surface (a circular segment of height ``depth``), against the
        motion along the ground, at most what stops it in the step."""
        h = np.clip(depth, 0.0, 2.0 * r)
        c = r - h
        area = r * r * np.arccos(c / r) - c * np.sqrt(np.maximum(2 * r * h - h * h, 0))
        speed = np.linalg.norm(vh, axis=1)
        f = np.minimum(self.p["ground_yield"] * area, m * speed / dt)
        out = np.zeros_like(vh)
        moving = (speed > 0.0) & (depth > 0.0)
        out[moving] = -(f[moving] / speed[moving])[:, None] * vh[moving]
        return out

    def integrate(self, force: np.ndarray, torque: np.ndarray):
        """Symplectic Euler; returns (count of non-finite particles,
        displacements since the last rebuild)."""
        a, dt = self.a, self.p["dt"]
        a["force"][...] = force
        a["torque"][...] = torque
        dt_m = dt / a["mass"]  # as the kernel: one division a particle
        a["v"] += force * dt_m[:, None]
        g = np.flatnonzero(self.drag > 0.0)  # the implicit glide drag
        if len(g):
            n = self.drag_n[g]
            vn = _dot(a["v"][g], n)[:, None]
            keep = (1.0 / (1.0 + self.drag[g] * dt_m[g]))[:, None]
            a["v"][g] = vn * n + keep * (a["v"][g] - vn * n)
        a["x"] += a["v"] * dt
        a["omega"] += torque * (dt / a["inertia"])[:, None]
        e = a["x"] - a["x_ref"]
        ok = np.isfinite(_dot(e, e)) & np.isfinite(a["v"].sum(axis=1))
        return int((~ok).sum()), e

    def stale(self, e: np.ndarray, skin: float) -> bool:
        """The rebuild test (kernels.groups); sets the next step's shift.
        Without groups: a displacement since the rebuild less the shift c (the
        middle of the previous step's displacement box) past half the skin.
        With them: a particle's past its group's reach, or a group's box of
        displacements with a diagonal past the skin; c from the groups at
        G = skin (all when none is)."""
        a = self.a
        far2 = _dot(e - a["shift"], e - a["shift"])
        group, reach2 = a["nl_group"], a["nl_reach2"]
        if not len(reach2):
            if far2.max(initial=0.0) > 0.25 * (skin * skin):
                return True
            if len(e):
                a["shift"][...] = 0.5 * (e.min(axis=0) + e.max(axis=0))
            return False
        lo = np.full((len(reach2), 3), np.inf)
        hi = np.full((len(reach2), 3), -np.inf)
        for k in range(3):
            np.minimum.at(lo[:, k], group, e[:, k])
            np.maximum.at(hi[:, k], group, e[:, k])
        if np.any(far2 > reach2[group]) or np.any(_dot(hi - lo, hi - lo) > skin * skin):
            return True
        near = reach2 <= 0.25 * skin * skin
        if not near.any():
            near[:] = True
        a["shift"][...] = 0.5 * (lo[near].min(axis=0) + hi[near].max(axis=0))
        return False

    def groups(self) -> None:
        """The fragments of the rebuild test and each one's (G / 2)^2: skin
        for a slow fragment, from every other fragment's box of centres for a
        fast one; none when nothing is fast (kernels.groups)."""
        a = self.a
        x, radius, skin, dt = a["x"], a["radius"], self.p["skin"], self.p["dt"]
        together = 0.5 * skin / (FAST_STEPS * dt)
        v, intact = a["v"], a["intact"]
        pi, pj = self.nl_i, a["nl_j"].astype(np.int64)
        dv = v[pj] - v[pi]
        slow = _dot(dv, dv) <= together * together
        i = np.concatenate([a["bond_i"][intact], pi[slow]])
        j = np.concatenate([a["bond_j"][intact], pj[slow]])
        graph = coo_matrix(
            (np.ones(len(i), dtype=np.int8), (i, j)), shape=(len(x),) * 2
        )
        labels = connected_components(graph, directed=False)[1].astype(np.int32)
        count = int(labels.max(initial=-1)) + 1
        none = np.zeros(0, np.int32), np.zeros(0)
        speed2 = np.zeros(count)
        np.maximum.at(speed2, labels, _dot(v, v))
        fast = speed2 > together * together
        fast[np.argsort(-speed2, kind="stable")[MAX_FAST:]] = False
        if count <= 1 or not fast.any():
            a["nl_group"], a["nl_reach2"] = none
            return
        lo = np.full((count, 3), np.inf)
        hi = np.full((count, 3), -np.inf)
        for k in range(3):
            np.minimum.at(lo[:, k], labels, x[:, k])
            np.maximum.at(hi[:, k], labels, x[:, k])
        sep = np.maximum(
            np.maximum(lo[None, :] - hi[:, None], lo[:, None] - hi[None, :]), 0.0
        )
        sq = sep * sep
        dist = np.sqrt((sq[..., 0] + sq[..., 1]) + sq[..., 2])
        np.fill_diagonal(dist, np.inf)
        cap = REACH_CAP * skin
        clear = np.maximum(skin, np.minimum(cap, dist.min(axis=1) - 2.0 * radius.max()))
        clear[~fast] = skin
        a["nl_group"], a["nl_reach2"] = labels, 0.25 * clear * clear

    def rebuild(self) -> None:
        """Full Verlet rows of the never-bonded pairs within r_i + r_j + skin,
        sorted by neighbour; tangential springs of persisting pairs carried over."""
        a = self.a
        x, radius, skin = a["x"], a["radius"], self.p["skin"]
        n = len(x)
        pairs = (
            cKDTree(x)
            .query_pairs(2.0 * radius.max() + skin, output_type="ndarray")
            .astype(np.int64)
        )
        pi, pj = pairs[:, 0], pairs[:, 1]
        reach = radius[pi] + radius[pj] + skin
        dv = x[pj] - x[pi]
        near = _dot(dv, dv) < reach * reach
        bond_keys = a["bond_i"].astype(np.int64) * n + a["bond_j"]
        near &= ~np.isin(pi * n + pj, bond_keys)  # query_pairs gives pi < pj
        rows = np.concatenate([pi[near], pj[near]])
        cols = np.concatenate([pj[near], pi[near]])
        order = np.lexsort((cols, rows))
        rows, cols = rows[order], cols[order]
        ptr = np.zeros(n + 1, dtype=np.int64)
        np.add.at(ptr, rows + 1, 1)
        ptr = np.cumsum(ptr)
        old_keys = self.nl_i * n + a["nl_j"]
        slot = _lookup(old_keys, np.arange(len(old_keys)), rows * n + cols, -1)
        hist = np.zeros((len(rows), 3))
        hist[slot >= 0] = a["nl_hist"][slot[slot >= 0]]
        a["nl_ptr"], a["nl_j"], a["nl_hist"] = ptr, cols.astype(np.int32), hist
        self._rows()
        self.groups()
        a["x_ref"][...] = x
        a["shift"][...] = 0.0
        self.rebuilds += 1


def _lookup(keys, values, queries, missing):
    """values[k] for each query equal to keys[k] (keys unique), else ``missing``."""
    out = np.full(len(queries), missing, dtype=np.int64)
    if len(keys) == 0:
        return out
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    pos = np.minimum(np.searchsorted(sk, queries), len(sk) - 1)
    hit = sk[pos] == queries
    out[hit] = values[order[pos[hit]]]
    return out
