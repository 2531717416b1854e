"""Closed-form ICN of a 3x3 matrix and fixed-order sums: compiled pieces that every 3-chain planar architecture
shares (`rmp.arch.rrr3.kernels`, `rmp.arch.rpr3.kernels`).

The ICN is sqrt(lambda_min / lambda_max) of G = J^T J for the rows of J: lambda_max by the trigonometric formula
for a symmetric 3x3 matrix, lambda_min without cancellation from lambda_mid * lambda_min = det(J)^2 / lambda_max.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# Only flags that keep IEEE-identical results in SIMD and scalar code (no contraction, no reassociation):
# a sample's ICN must not depend on where memory alignment puts it, or Dask workers would differ in the
# last bit from an in-process build.
FM = {"nnan", "ninf", "nsz"}

# cos(acos(r) / 3) = 1/2 + e(u), u = sqrt(1 + r): a degree-8 fit in u (error < 5e-8) refined by one
# Newton step on e sqrt(6 + 4e) = u (error < 1e-14). Vectorizes, unlike libm's acos and cos.
_C = (
    5.00000040e-01 - 0.5,
    4.08246816e-01,
    -5.55379339e-02,
    1.87987024e-02,
    -7.89607377e-03,
    3.35636788e-03,
    -1.20053416e-03,
    2.92201504e-04,
    -3.41823654e-05,
)


@nb.njit(cache=True, inline="always", fastmath=FM)
def _cos_acos_third(r):  # pragma: no cover - compiled
    u = math.sqrt(1.0 + r)
    e = _C[8]
    for k in range(7, -1, -1):
        e = e * u + _C[k]
    sq = math.sqrt(6.0 + 4.0 * e)
    e = e - (e * sq - u) * sq / (6.0 + 6.0 * e)
    return 0.5 + e


@nb.njit(cache=True, inline="always", fastmath=FM)
def icn_of_rows(x0, y0, z0, x1, y1, z1, x2, y2, z2):  # pragma: no cover - compiled
    """sqrt(lambda_min / lambda_max) of G = A'^T A' for the rows (x_i, y_i, z_i) of A' ."""
    g00 = x0 * x0 + x1 * x1 + x2 * x2
    g11 = y0 * y0 + y1 * y1 + y2 * y2
    g22 = z0 * z0 + z1 * z1 + z2 * z2
    g01 = x0 * y0 + x1 * y1 + x2 * y2
    g02 = x0 * z0 + x1 * z1 + x2 * z2
    g12 = y0 * z0 + y1 * z1 + y2 * z2
    det = x0 * (y1 * z2 - z1 * y2) - y0 * (x1 * z2 - z1 * x2) + z0 * (x1 * y2 - y1 * x2)
    q = (g00 + g11 + g22) / 3.0
    a0, a1, a2 = g00 - q, g11 - q, g22 - q
    p = math.sqrt((a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * (g01 * g01 + g02 * g02 + g12 * g12)) / 6.0)
    pp = max(p, 1e-300)
    detb = (a0 * (a1 * a2 - g12 * g12) - g01 * (g01 * a2 - g12 * g02) + g02 * (g01 * g12 - a1 * g02)) / (pp * pp * pp)
    hr = min(1.0, max(-1.0, 0.5 * detb))
    lmax = q + 2.0 * p * _cos_acos_third(hr)
    ssum = max(3.0 * q - lmax, 1e-300)
    prod = det * det / lmax
    lmin = 2.0 * prod / (ssum + math.sqrt(max(ssum * ssum - 4.0 * prod, 0.0)))
    return math.sqrt(min(max(lmin / lmax, 0.0), 1.0))


@nb.njit(cache=True)
def fixed_order_sums(buf, n, sh, cicn, acc):  # pragma: no cover - compiled
    """Add counts and shifted moments of buf[:n] to acc, in an order that does not depend on memory
    alignment (no fastmath here: four explicit accumulators, summed the same way every time)."""
    s1 = np.zeros(4)
    s2 = np.zeros(4)
    for j in range(n):
        v = buf[j]
        if v <= 0.0:
            acc[0] += 1.0
        else:
            if v <= cicn:
                acc[1] += 1.0
            dv = v - sh
            s1[j & 3] += dv
            s2[j & 3] += dv * dv
    acc[3] += (s1[0] + s1[1]) + (s1[2] + s1[3])
    acc[4] += (s2[0] + s2[1]) + (s2[2] + s2[3])
