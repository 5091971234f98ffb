"""The critical step of the integrator for a scene (DESIGN §7).

The kernels step ``v += F(x, v)/m dt; x += v dt`` (and the spins alike),
every force, dashpots included, from the velocity the step starts with. For a
damped oscillator ``x'' + 2 z w x' + w^2 x = 0`` this scheme is stable iff
``w dt <= 2 (sqrt(1 + z^2) - z)`` (the Jury condition ``1 + tr + det >= 0``
of its amplification matrix; instability sets in through an eigenvalue -1,
a mode that reverses every step). For the whole pack, with the energy
``W = s^T (M - dt/2 C - dt^2/4 K) s + xm^T K xm`` (s the step's velocity, xm
the mid-step position), ``W`` never grows, so the scheme is stable when
``M - dt/2 C - dt^2/4 K > 0``; that holds when ``dt/2 lam_C + dt^2/4 lam_K <=
1``, lam_K and lam_C the largest eigenvalues of M^-1 K and M^-1 C, which is
the oscillator's condition with ``w = sqrt(lam_K)``, ``z = lam_C / (2 w)``.

K and C are the linearised bond lattice, rotation included (the shear spring
acts at lever arms l_i, l_j and couples both ends' spins; inertia 0.4 m r^2).
Each dashpot is sized for one bond's reduced mass, but a particle carries up to
12 bonds and its spin, so the stiffest mode is a shear-and-spin mode damped at
about 4.3 zeta (hcp) or 3.1 zeta (cubic): at the default zeta = 0.6 the
dashpots, not the springs, set the step. What a run meets later is allowed
for: every bonded pair counts as the stiffer of its bond and the unbonded
contact (a broken bond's pair touches), and every particle with fewer bonds
than the most any particle has (a surface) also carries the stiffer roof or
ground contact (every particle of a structure too small to have an interior,
loose grains included). lam_K and lam_C come from Lanczos (ARPACK, seeded) on
matrix-free operators built from the bond list; on still packs of 104 kinds
(hcp and cubic, 150-550 kg/m^3, moisture 0-0.15, r = 1-5 cm, zeta 0-1) the
engine's real limit was 0.998-1.002 of this one for damped bonds, never below
it (research/REPORT.md on the calibration branch). :func:`irons_dt`, the
rigorous element bound (about 2x pessimistic), is the fallback.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from snowslide.model import Model
from snowslide.physics.constants import LawConstants

# ARPACK's relative accuracy of the eigenvalue; its estimate is from below, so
# the eigenvalue is taken this much larger: dt then errs small by <= 0.5 %
# (well inside dt_safety's 10 %) at a quarter of the matrix products of 1e-3
LANCZOS_TOL = 1e-2
# step limit [s], and the largest eigenvalues of M^-1 K [1/s^2], M^-1 C [1/s]
StepLimit = namedtuple("StepLimit", ["dt", "lam_k", "lam_c", "method"])


def oscillator_dt(omega: float, zeta: float) -> float:
    """Critical step [s] of a damped oscillator under this scheme."""
    return 2.0 * (math.sqrt(1.0 + zeta * zeta) - zeta) / omega


def _elements(model: Model, constants: LawConstants):
    """Per bond (k_n, k_s, eta_n, eta_s) with the contact allowance, and per
    particle (k_1, c_1): the stiffer roof or ground contact on surfaces."""
    b, m = model.bonds, model.mass
    ratio = model.bond_law.shear_ratio
    kn, en = constants.k_n.astype(float), constants.eta_n.astype(float)  # float32
    ks, es = ratio * kn, math.sqrt(ratio) * en
    c = model.contact
    ckt = c.kt_ratio * c.k
    m_eff = m[b.i] * m[b.j] / (m[b.i] + m[b.j])
    kn, ks = np.maximum(kn, c.k), np.maximum(ks, ckt)
    en = np.maximum(en, 2.0 * c.zeta * np.sqrt(m_eff * c.k))
    es = np.maximum(es, 2.0 * c.zeta * np.sqrt(m_eff * ckt))
    count = np.bincount(b.i, minlength=model.n) + np.bincount(b.j, minlength=model.n)
    most = int(count.max()) if len(count) else 0
    # a surface has fewer bonds than the most any particle has; in a structure
    # too small for an interior (fewer than a cubic lattice's 6 bonds, or none,
    # as loose grains) every particle may touch the roof or the ground
    surface = (count < most) | (most < 6)
    r, g = model.roof_law, model.ground
    rkt = r.kt_ratio * r.k
    k1 = surface * max(r.k, rkt, g.k)
    c1 = (
        surface
        * np.sqrt(m)
        * max(
            2.0 * r.zeta * math.sqrt(r.k),  # roof normal (physics.roof)
            2.0 * math.sqrt(rkt),  # roof stick spring, critically damped
            2.0 * g.zeta * math.sqrt(g.k),  # ground normal
            2.0 * math.sqrt(0.5 * g.k),  # ground stick spring
        )
    )
    return kn, ks, en, es, k1, c1


def _geometry(model: Model, x: np.ndarray):
    """Per bond: unit axis (B, 3) and lever arms l_i, l_j (B,) [m]."""
    b, r = model.bonds, model.radius
    d = x[b.j] - x[b.i]
    dist = np.linalg.norm(d, axis=1)
    li = dist * r[b.i] / (r[b.i] + r[b.j])
    return d / dist[:, None], li, dist - li


def _operator(model: Model, geometry, xn, xs, x1):
    """v -> M^-1/2 X M^-1/2 v for X the sum of bond elements (normal xn, shear
    xs: springs or dashpots, as physics.bonds) and x1 on translation."""
    from snowslide.kernels.operators import operator

    b = model.bonds
    n, li, lj = geometry
    return operator(b.i, b.j, n, li, lj, xn, xs, x1, model.mass, model.inertia)


def _largest_eigenvalue(n_dof: int, matvec) -> float:
    from scipy.sparse.linalg import LinearOperator, eigsh

    op = LinearOperator((n_dof, n_dof), matvec=matvec, dtype=np.float64)
    v0 = np.random.default_rng(0).standard_normal(n_dof)  # seeded: repeatable
    val = eigsh(op, k=1, which="LA", tol=LANCZOS_TOL, v0=v0, return_eigenvectors=False)
    return float(val[0]) * (1.0 + LANCZOS_TOL)


def irons_bound(model: Model, geometry, xn, xs, x1) -> float:
    """An upper bound on lambda_max(M^-1 X) (Irons' element theorem): each
    particle's mass and inertia shared among its elements in proportion to
    their stiffness; exact for one bond, about 2x high on a lattice."""
    b = model.bonds
    _, li, lj = geometry
    t = np.maximum(xn, xs)
    T = np.bincount(b.i, t, model.n) + np.bincount(b.j, t, model.n) + x1
    R = np.bincount(b.i, xs * li**2, model.n) + np.bincount(b.j, xs * lj**2, model.n)
    tm, ri = T / model.mass, R / model.inertia
    with np.errstate(invalid="ignore", divide="ignore"):
        rn, rs = np.where(t > 0, xn / t, 0.0), np.where(t > 0, xs / t, 0.0)
    pair = tm[b.i] + tm[b.j]
    shear = rs * pair + ri[b.i] + ri[b.j]
    return max(
        float((rn * pair).max(initial=0.0)),
        float(shear.max(initial=0.0)),
        float(tm.max(initial=0.0)),
    )


def critical_dt(model: Model, constants: LawConstants, x: np.ndarray) -> StepLimit:
    """The step limit of a scene at positions ``x`` (N, 3) [m]."""
    kn, ks, en, es, k1, c1 = _elements(model, constants)
    geometry = _geometry(model, x)
    try:
        if model.bonds.n == 0:
            raise ValueError("no bonds: the element bound is exact")
        n_dof = 6 * model.n
        lam_k = _largest_eigenvalue(n_dof, _operator(model, geometry, kn, ks, k1))
        lam_c = _largest_eigenvalue(n_dof, _operator(model, geometry, en, es, c1))
        method = "lanczos"
    except (ValueError, ArithmeticError, RuntimeError):  # ARPACK's failures too
        lam_k = irons_bound(model, geometry, kn, ks, k1)
        lam_c = irons_bound(model, geometry, en, es, c1)
        method = "element bound"
    if lam_k <= 0.0:  # nothing stiff at all (a particle alone): the contacts'
        lam_k = max(model.contact.k, model.roof_law.k, model.ground.k) / float(
            model.mass.min()
        )
    omega = math.sqrt(lam_k)
    return StepLimit(oscillator_dt(omega, lam_c / (2.0 * omega)), lam_k, lam_c, method)
