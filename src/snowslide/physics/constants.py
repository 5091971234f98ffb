"""Material constants that follow the state (DESIGN §2, §3, §3a, §4).

Eq. (6) stiffness, the dashpots, the bonds' breaking forces and the roof
adhesion (10) are laws of the particles' current density and moisture. They
are evaluated here over all bonds and particles at once (the scalar laws'
Python bodies run on arrays), whenever the density or moisture changes: a
change of moisture changes the bonds with no kernel edit. Each bond keeps its
own random factor on k (the paper's point 3).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from snowslide.physics.bonds import (
    bond_stiffness,
    damping_coefficient,
    jamieson_shear_strength,
    sigrist_tensile_strength,
    wet_strength_factor,
)
from snowslide.physics.calibration import (
    cohesion_factor,
    soft_strength,
    tension_factor,
)
from snowslide.physics.fracture import crack_area, softening_ratio
from snowslide.physics.roof import (
    adhesion_force,
    freeze_strength_scale,
    paper_adhesion_stress,
)

# per bond (B,): k_n [N/m], eta_n [N s/m], tensile strain limit [-], cohesion
# F_a [N], softening ratio s_f / s0 [-] (physics.fracture; 1: brittle), each
# float32 (BOND_DTYPE); per particle (N,): roof adhesion F_a [N] and the
# multiple of its surface's freeze-bond strength its base holds [-]
LawConstants = namedtuple(
    "LawConstants",
    ["k_n", "eta_n", "limit", "cohesion", "soften", "adhesion", "freeze_scale"],
)


def _python(law):
    """A compiled law's Python body (itself under NUMBA_DISABLE_JIT)."""
    return getattr(law, "py_func", law)


BOND_CONSTANTS = ("k_n", "eta_n", "limit", "cohesion", "soften")
# The bonds' constants are stored in float32: a relative rounding of at most
# 2^-24 (6e-8), far below what the density and moisture fields that set them
# are known to, for half their memory (89 of a run's ~970 bytes a particle)
# and 16 fewer bytes a bond streamed through every step's pass 1. They are
# evaluated in float64 and rounded once; the kernels widen them to float64
# before any arithmetic, so the laws' arithmetic is float64 throughout.
BOND_DTYPE = np.float32
CHUNK_BONDS = 1 << 16  # bonds whose constants are evaluated at once


def law_constants(
    model, density, moisture, refrozen=None, temperature=None
) -> LawConstants:
    """The constants of a :class:`snowslide.model.Model` at this density
    [kg/m^3], moisture [-], refrozen fraction [-] and temperature [degC]
    (each (N,); refrozen None: none; temperature None: the freeze bonds at
    their materials' reference strength). The bonds' four are float32
    (BOND_DTYPE).

    A bond's breaking force is the measured strength at the pair's mean density
    times the bond's cross-section (r_i + r_j)^2, scaled by ``tensile_scale``
    or ``shear_scale`` and by k_ij / k: wetter or mismatched pairs, whose
    spring (6) is weaker, also break sooner (the paper's rules A and B); and by
    physics.bonds.wet_strength_factor (wet snow weaker, refrozen stronger); then
    by the lattice's calibration (physics.calibration), so that the lattice's
    measured strength is the configured one. The elastic limit is the tensile
    breaking force over k_ij L0, unless the model fixes it (a strain, not
    calibrated). The softening ratio sizes each bond's work to break to
    ``fracture_energy`` (physics.fracture).
    """
    b = model.bonds
    out = {k: np.empty(b.n, dtype=BOND_DTYPE) for k in BOND_CONSTANTS}
    for lo in range(0, b.n, CHUNK_BONDS):  # bounded temporaries (bench: peak RSS)
        part = _bond_constants(model, slice(lo, min(b.n, lo + CHUNK_BONDS)),
                               density, moisture, refrozen)  # fmt: skip
        for k in BOND_CONSTANTS:
            out[k][lo : lo + len(part[k])] = part[k]
    r = model.radius
    if model.adhesion_stress is None:
        stress = paper_adhesion_stress(moisture)
    else:
        stress = np.full(len(r), float(model.adhesion_stress))
    if temperature is None:
        freeze = np.ones(len(r))
    else:
        freeze = freeze_strength_scale(temperature)
    return LawConstants(**out, adhesion=adhesion_force(stress, r), freeze_scale=freeze)


def _bond_constants(model, sl: slice, density, moisture, refrozen) -> dict:
    """k_n, eta_n, limit, cohesion, soften of the bonds ``sl`` (law_constants)."""
    b, p, r, m = model.bonds, model.bond_law, model.radius, model.mass
    i, j = b.i[sl], b.j[sl]
    nb = len(i)
    k_n = _python(bond_stiffness)(
        p.stiffness, density[i], density[j], moisture[i], moisture[j]
    )
    k_n *= b.jitter[sl]
    eta_n = _python(damping_coefficient)(p.damping_ratio, m[i], m[j], k_n)
    area = (r[i] + r[j]) ** 2
    rho = 0.5 * (density[i] + density[j])
    refrozen = 0.0 if refrozen is None else 0.5 * (refrozen[i] + refrozen[j])
    wet = 0.5 * (moisture[i] + moisture[j])
    weaken = k_n / p.stiffness * wet_strength_factor(wet, rho, refrozen)
    tau = (
        jamieson_shear_strength(rho)
        if p.shear_strength is None
        else np.full(nb, float(p.shear_strength))
    )
    cohesion = p.shear_scale * tau * area * weaken
    sigma_t = (
        sigrist_tensile_strength(rho)
        if p.tensile_strength is None
        else np.full(nb, float(p.tensile_strength))
    )
    f_tension = p.tensile_scale * sigma_t * area * weaken
    # the lattice's calibration (physics.calibration): per-class share of the
    # tensile force, g(q) on the cohesion, q = F_t / F_a before them
    classes = b.classes[sl]
    q = f_tension / np.maximum(cohesion, 1e-300)
    cohesion = cohesion * cohesion_factor(q, classes, p.lattice)
    if p.elastic_limit is None:
        f_tension = f_tension * tension_factor(classes, p.lattice)
        limit = f_tension / (k_n * b.rest_length[sl])
    else:
        limit = np.full(nb, float(p.elastic_limit))
    soften = softening_ratio(p.fracture_energy, crack_area(model, sl), k_n,
                             limit * b.rest_length[sl])  # fmt: skip
    if p.fracture_energy is not None:
        # a softening lattice is stronger than its brittle calibration: its
        # own factors (physics.calibration.SOFT_STRENGTH) on the bonds that
        # still soften at the lower peak; the others break brittle as before
        f_t, f_c = soft_strength(classes, p.lattice)
        soft_limit = limit * f_t if p.elastic_limit is None else limit
        ratio = softening_ratio(p.fracture_energy, crack_area(model, sl), k_n,
                                soft_limit * b.rest_length[sl])  # fmt: skip
        softens = ratio > 1.0
        limit = np.where(softens, soft_limit, limit)
        cohesion = np.where(softens, cohesion * f_c, cohesion)
        soften = np.where(softens, ratio, soften)
    return {"k_n": k_n, "eta_n": eta_n, "limit": limit, "cohesion": cohesion,
            "soften": soften}  # fmt: skip
