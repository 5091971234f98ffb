"""Indices of the scalars in the kernels' ``params`` array.

Scalars travel in one float64 array so that the kernels' signatures stay short
and equal for every caller (simulate.Engine fills it).
"""

P_DT, P_GZ, P_LAMBDA = 0, 1, 2  # step [s], gravity z [m/s^2], Eq. (5) lambda
P_CK, P_CZETA, P_CMU, P_CKT = 3, 4, 5, 6  # contact k, damping ratio, mu, k_t/k
P_RK, P_RZETA, P_RKT, P_MUS, P_MUK = 7, 8, 9, 10, 11  # roof
P_GK, P_GZETA, P_GMU = 12, 13, 14  # ground
P_SKIN = 15  # Verlet skin [m]
P_SHEAR_RATIO = 16  # bond k_s / k_n
N_PARAMS = 17
