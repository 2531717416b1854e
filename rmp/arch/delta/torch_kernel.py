"""The Delta's Monte Carlo ICN as torch ops (CPU or CUDA): the formulas of `rmp.arch.delta.kernels` over (N, S)
chunks, arm-length and joint errors alike, and the 3x3 eigenvalues in closed form as `rmp.arch.linalg3`."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from rmp.arch.delta.kernels import pose_terms
from rmp.arch.delta.model import Delta

if TYPE_CHECKING:
    import torch


def torch_samples(smp, device: str) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(L_A (S, 3), L_B (S, 3), dq (S, 3, 3)) [m] of drawn robots (`uncertainty.Samples`) as float64 tensors on
    `device` (dq zero without joint errors)."""
    import torch

    dq = smp.dq if smp.dq is not None else np.zeros((len(smp), 3, 3))
    return tuple(torch.as_tensor(v, dtype=torch.float64, device=device) for v in (smp.la, smp.lb, dq))  # type: ignore[return-value]


def icn_of_rows_torch(rows: torch.Tensor) -> torch.Tensor:
    """sqrt(lambda_min / lambda_max) of rows^T rows for rows (..., 3, 3) (the closed form of `linalg3.icn_of_rows`)."""
    import torch

    g = rows.transpose(-1, -2) @ rows
    det = torch.linalg.det(rows)
    q = g.diagonal(dim1=-2, dim2=-1).sum(-1) / 3.0
    a0, a1, a2 = g[..., 0, 0] - q, g[..., 1, 1] - q, g[..., 2, 2] - q
    g01, g02, g12 = g[..., 0, 1], g[..., 0, 2], g[..., 1, 2]
    p = torch.sqrt((a0 * a0 + a1 * a1 + a2 * a2 + 2.0 * (g01 * g01 + g02 * g02 + g12 * g12)) / 6.0)
    pp = torch.where(p > 1e-300, p, torch.ones_like(p))
    detb = (a0 * (a1 * a2 - g12 * g12) - g01 * (g01 * a2 - g12 * g02) + g02 * (g01 * g12 - a1 * g02)) / pp**3
    hr = (0.5 * detb).clamp(-1.0, 1.0)
    lmax = q + 2.0 * p * torch.cos(torch.acos(hr) / 3.0)
    ssum = (3.0 * q - lmax).clamp(min=1e-300)
    prod = det * det / lmax.clamp(min=1e-300)
    disc = (ssum * ssum - 4.0 * prod).clamp(min=0.0)
    lmin = 2.0 * prod / (ssum + torch.sqrt(disc))
    return torch.sqrt((lmin / lmax.clamp(min=1e-300)).clamp(0.0, 1.0))


def icn_samples_torch(m: Delta, poses: np.ndarray, la, lb, dq, *, device: str = "cpu") -> torch.Tensor:
    """ICN (N, S) float64 on `device` of poses (N, 3) for drawn robots la, lb (S, 3), dq (S, 3, 3) [m] (tensors on
    `device`, or arrays)."""
    import torch

    f64 = torch.float64
    t = torch.as_tensor(pose_terms(m, poses), dtype=f64, device=device)[:, None]  # (N, 1, 3, 6)
    LA = torch.as_tensor(la, dtype=f64, device=device)[None]  # (1, S, 3)
    LB = torch.as_tensor(lb, dtype=f64, device=device)[None]
    DQ = torch.as_tensor(dq, dtype=f64, device=device)[None]  # (1, S, 3, 3)
    a = t[..., 0] + DQ[..., 0]  # (N, S, 3)
    b = t[..., 1] + DQ[..., 1]
    c = t[..., 2] + DQ[..., 2]
    cphi, sphi = t[..., 4], t[..., 5]
    w = -c
    rho2 = a * a + w * w
    kk = (a * a + b * b + c * c + LA * LA - LB * LB) / (2.0 * LA)
    s2 = rho2 - kk * kk
    ok = (s2 > 0).all(-1)  # (N, S)
    sq = torch.sqrt(s2.clamp(min=0.0))
    inv_r2 = torch.where(rho2 > 0, 1.0 / torch.where(rho2 > 0, rho2, torch.ones_like(rho2)), torch.zeros_like(rho2))
    sg = torch.where(w >= 0, torch.ones_like(w), -torch.ones_like(w))
    ct = (a * kk + sg * w * sq) * inv_r2
    st = (w * kk - sg * a * sq) * inv_r2
    fa = a - LA * ct
    fc = c + LA * st
    den = LA * sq
    inv = torch.where(sq > 0, 1.0 / torch.where(sq > 0, den, torch.ones_like(den)), torch.zeros_like(den))
    rows = torch.stack([(fa * cphi - b * sphi) * inv, (fa * sphi + b * cphi) * inv, fc * inv], dim=-1)  # (N, S, 3, 3)
    out = icn_of_rows_torch(rows)
    return torch.where(ok, out, torch.zeros_like(out))
