"""A fused CPU forward pass for small tanh MLPs (the paper's 4x17 network), in float32.

torch spends two thirds of the 4x17 forward pass in ``tanh``; here each block of 256 poses goes
through all layers while it sits in cache, vectorized across poses, with tanh from a rational
approximation: tanh(x) ~ x P(x^2) / Q(x^2) with P, Q of degree 4, clamped at |x| = 9, fitted
by weighted least squares on [0, 9] (max abs error 3.2e-7 in float32 arithmetic, against 6e-8 for
torch's own float32 tanh). The network's output differs from torch's by ~1e-6, far below the
metamodel's error against Monte Carlo.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_P = (9.99999930e-01, 1.33792837e-01, 3.49371275e-03, 2.05853489e-05, 1.33342626e-08)
_Q = (1.00000000e00, 4.67125872e-01, 2.58693572e-02, 3.28288195e-04, 7.76561377e-07)
TANH_MAX_ABS_ERROR = 3.2e-7
_BLOCK = 256


@nb.njit(cache=True, inline="always", fastmath=True)
def _tanh(x):  # pragma: no cover - compiled
    x = min(max(x, np.float32(-9.0)), np.float32(9.0))
    u = x * x
    p = np.float32(_P[4])
    q = np.float32(_Q[4])
    for k in range(3, -1, -1):
        p = p * u + np.float32(_P[k])
        q = q * u + np.float32(_Q[k])
    return x * p / q


def tanh_approx(x: np.ndarray) -> np.ndarray:
    """The kernel's tanh on a float32 array (for tests)."""
    x = np.ascontiguousarray(x, np.float32).ravel()
    out = np.empty_like(x)
    _tanh_array(x, out)
    return out


@nb.njit(cache=True)
def _tanh_array(x, out):  # pragma: no cover - compiled
    for i in range(x.shape[0]):
        out[i] = _tanh(x[i])


@nb.njit(parallel=True, cache=True, fastmath=True)
def _forward(f, w0, b0, wh, bh, wo, bo, out):  # pragma: no cover - compiled
    """f (N, d) features; w0 (H, d), wh (L-1, H, H), wo (H,) -> out (N,) (linear output)."""
    n, d = f.shape
    hdim = w0.shape[0]
    nblocks = (n + _BLOCK - 1) // _BLOCK
    for blk in nb.prange(nblocks):
        a = blk * _BLOCK
        m = min(_BLOCK, n - a)
        x = np.empty((d, _BLOCK), np.float32)
        h = np.empty((hdim, _BLOCK), np.float32)
        g = np.empty((hdim, _BLOCK), np.float32)
        for b in range(m):
            for k in range(d):
                x[k, b] = f[a + b, k]
        for j in range(hdim):
            for b in range(m):
                h[j, b] = b0[j]
            for k in range(d):
                w = w0[j, k]
                for b in range(m):
                    h[j, b] += w * x[k, b]
            for b in range(m):
                h[j, b] = _tanh(h[j, b])
        for layer in range(wh.shape[0]):
            for j in range(hdim):
                for b in range(m):
                    g[j, b] = bh[layer, j]
                for k in range(hdim):
                    w = wh[layer, j, k]
                    for b in range(m):
                        g[j, b] += w * h[k, b]
                for b in range(m):
                    g[j, b] = _tanh(g[j, b])
            h, g = g, h
        for b in range(m):
            out[a + b] = bo
        for k in range(hdim):
            w = wo[k]
            for b in range(m):
                out[a + b] += w * h[k, b]


class FusedMLP:
    """The forward pass of an ``nn.Sequential`` of Linear/Tanh layers (equal hidden widths, one output)."""

    def __init__(self, linears: list[tuple[np.ndarray, np.ndarray]]) -> None:
        (w0, b0), *hidden, (wo, bo) = [(np.asarray(w, np.float32), np.asarray(b, np.float32)) for w, b in linears]
        if wo.shape[0] != 1 or any(w.shape != (w0.shape[0],) * 2 for w, _ in hidden):
            raise ValueError("FusedMLP needs equal hidden widths and a single output")
        h = w0.shape[0]
        self.w0, self.b0 = np.ascontiguousarray(w0), np.ascontiguousarray(b0)
        self.wh = np.ascontiguousarray(np.stack([w for w, _ in hidden]) if hidden else np.zeros((0, h, h), np.float32))
        self.bh = np.ascontiguousarray(np.stack([b for _, b in hidden]) if hidden else np.zeros((0, h), np.float32))
        self.wo, self.bo = np.ascontiguousarray(wo[0]), np.float32(bo[0])

    def __call__(self, f: np.ndarray) -> np.ndarray:
        """Features (N, d) float32 -> outputs (N,) float32."""
        f = np.ascontiguousarray(f, np.float32)
        out = np.empty(len(f), np.float32)
        _forward(f, self.w0, self.b0, self.wh, self.bh, self.wo, self.bo, out)
        return out
