"""EDEM bonds at initialisation, Eq. (4) (DESIGN §3): which pairs bond."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from snowslide.config import Bonds
from snowslide.model import BondTopology
from snowslide.physics.calibration import bond_class


def bonded_pairs(x: NDArray[np.float64], radius: NDArray[np.float64], extension: float):
    """Pairs of Eq. (4), ``d_ij <= c (r_i + r_j)``, sorted by (i, j) with i < j,
    and their distances [m].

    Written to keep the transient memory small (a 1M-particle pack has ~5.5M
    pairs): int32 indices, per-axis distances, the candidates dropped early.
    """
    tree = cKDTree(x)
    pairs = tree.query_pairs(
        extension * 2.0 * float(radius.max()), output_type="ndarray"
    )
    del tree
    order = np.lexsort((pairs[:, 1], pairs[:, 0])) if len(pairs) else np.zeros(0, int)
    i = pairs[order, 0].astype(np.int32)
    j = pairs[order, 1].astype(np.int32)
    del pairs, order
    d2 = np.zeros(len(i))
    for a in range(3):
        d2 += (x[j, a] - x[i, a]) ** 2
    d = np.sqrt(d2)
    del d2
    keep = d <= extension * (radius[i] + radius[j])
    return i[keep], j[keep], d[keep]


def build_bonds(
    bonds: Bonds,
    x: NDArray[np.float64],
    radius: NDArray[np.float64],
    rng: np.random.Generator,
    lattice: str | None = None,
    frame: NDArray[np.float64] | None = None,
) -> BondTopology:
    """The bonds of Eq. (4) among particles at ``x`` with their rest lengths
    and the per-bond random factor ``1 + randomness u`` on k (the paper's
    point 3: density varies at random, so the springs do).

    lattice, frame : the S1 lattice and its pack frame (3, 3) (rows: across
                     the eave, up the slope, normal to the roof), or one
                     frame per particle (N, 3, 3) (a mesh roof's facets: a
                     bond takes its first particle's), for each bond's
                     neighbour class (physics.calibration); None: the bonds
                     are not calibrated (particles placed by hand)
    """
    i, j, d = bonded_pairs(x, radius, bonds.extension)
    jitter = 1.0 + bonds.randomness * rng.uniform(-1.0, 1.0, size=len(i))
    classes = None
    if lattice is not None and frame is not None:
        axis = (x[j] - x[i]) / d[:, None]
        frame = np.asarray(frame)
        local = (
            axis @ frame.T
            if frame.ndim == 2
            else np.einsum("bk,bjk->bj", axis, frame[i])
        )
        classes = bond_class(local, lattice)
    return BondTopology.from_pairs(len(x), i, j, d, jitter, classes)
