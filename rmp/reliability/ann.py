"""The paper's ANN metamodel of P_F (Sec. 2.2.3): inputs (x, y, alpha, ICN), output P_F.

Four hidden layers of 17 tanh neurons, linear output; 70/15/15 train/validation/test split,
Adam with early stopping on the validation loss; seeded. Poses are folded into the fundamental
120-degree sector before they reach the network, so rotated poses get the same answer.
Trained on map cells with nominal ICN > CICN (eq. 6 covers the rest), target: count P_F (eq. 3).
Saved as a torch state dict plus JSON metadata, loaded with ``weights_only=True``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from rmp.arch import DEFAULT_NAME, Geometry, architecture, nominal_icn
from rmp.errors import AssetError
from rmp.maps.failure_map import FailureMap
from rmp.maps.symmetry import rotation_order, sector_turns, to_fundamental
from rmp.reliability.mlp_kernel import FusedMLP


def make_network(hidden: int = 17, layers: int = 4) -> nn.Sequential:
    mods: list[nn.Module] = []
    width = 4
    for _ in range(layers):
        mods += [nn.Linear(width, hidden), nn.Tanh()]
        width = hidden
    mods.append(nn.Linear(width, 1))
    return nn.Sequential(*mods)


@dataclass
class TrainReport:
    epochs: int
    best_epoch: int
    test: dict
    train_seconds: float


class AnnEstimator:
    """P_F from the trained network; ``alpha_range`` is that of its training map."""

    name = "ann"

    def __init__(self, net: nn.Sequential, mean: np.ndarray, scale: np.ndarray, meta: dict) -> None:
        self.net = net.eval()
        self.mean = np.asarray(mean, np.float32)
        self.scale = np.asarray(scale, np.float32)
        self.meta = meta
        self._fused: FusedMLP | None = None
        self.cicn = float(meta["cicn"])
        self.alpha_range = (float(min(meta["alphas"])), float(max(meta["alphas"])))
        self.m = architecture(meta.get("architecture", DEFAULT_NAME)).geometry_from_dict(meta["manipulator"])

    def features(self, poses: np.ndarray, icn: np.ndarray | None = None) -> np.ndarray:
        poses = np.asarray(poses, float).reshape(-1, 3)
        icn = nominal_icn(self.m, poses) if icn is None else icn
        folded = to_fundamental(self.m, poses) if rotation_order(self.m) > 1 else poses  # no symmetry: as they are
        f = np.column_stack([folded, icn]).astype(np.float32)
        return (f - self.mean) / self.scale

    def predict_features(self, f: np.ndarray) -> np.ndarray:
        """The network on normalized features (N, 4) -> P_F (N,), clipped to [0, 1].

        Runs the fused float32 kernel (`rmp.reliability.mlp_kernel`); it agrees with
        `predict_features_torch` to ~1e-6.
        """
        if self._fused is None:
            self._fused = FusedMLP(
                [
                    (mod.weight.detach().numpy(), mod.bias.detach().numpy())
                    for mod in self.net
                    if isinstance(mod, nn.Linear)
                ]
            )
        return np.clip(self._fused(f).astype(float), 0.0, 1.0)

    def predict_features_torch(self, f: np.ndarray) -> np.ndarray:
        """The same through torch (the reference for the fused kernel)."""
        with torch.inference_mode():
            out = self.net(torch.from_numpy(np.ascontiguousarray(f, np.float32)))[:, 0].numpy()
        return np.clip(out.astype(float), 0.0, 1.0)

    def p_f(self, poses: np.ndarray, icn: np.ndarray | None = None) -> np.ndarray:
        return self.predict_features(self.features(poses, icn))

    def save(
        self,
        path: str | Path,
        metrics: dict | None = None,
        *,
        overwrite: bool = False,
        metrics_path: str | Path | None = None,
    ) -> Path:
        """Weights to `path` (.pt) and, with metrics, a JSON next to it (or at `metrics_path`)."""
        path = Path(path)
        if path.exists() and not overwrite:
            raise AssetError(f"{path} exists; pass overwrite=True (CLI: --force) to replace it")
        path.parent.mkdir(parents=True, exist_ok=True)
        blob = {
            "state_dict": self.net.state_dict(),
            "mean": torch.from_numpy(self.mean),
            "scale": torch.from_numpy(self.scale),
            "meta": json.dumps(self.meta),
        }
        tmp = path.with_name(path.name + ".tmp")
        torch.save(blob, tmp)
        tmp.replace(path)
        if metrics is not None:
            Path(metrics_path or path.with_suffix(".json")).write_text(
                json.dumps({"meta": self.meta, "metrics": metrics}, indent=2)
            )
        return path


def load_ann(path: str | Path, manipulator: Geometry | None = None) -> AnnEstimator:
    """Load weights safely (``weights_only=True``); AssetError if missing, corrupt or for another robot."""
    path = Path(path)
    if not path.is_file():
        raise AssetError(f"metamodel file {path} is a folder" if path.is_dir() else f"metamodel file not found: {path}")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
        meta = json.loads(blob["meta"])
        net = make_network(meta.get("hidden", 17), meta.get("layers", 4))
        net.load_state_dict(blob["state_dict"])
        est = AnnEstimator(net, blob["mean"].numpy(), blob["scale"].numpy(), meta)
    except Exception as exc:  # corrupt pickle, wrong keys, wrong shapes: all one answer
        raise AssetError(f"{path} is not a readable rmp metamodel ({type(exc).__name__})") from None
    if manipulator is not None and est.m != manipulator:
        raise AssetError(f"metamodel {path} was made for {meta['manipulator']}, not {manipulator.to_dict()}")
    return est


def training_set(fmap: FailureMap) -> tuple[np.ndarray, np.ndarray]:
    """Features (x, y, alpha, ICN) and targets (count P_F) of cells with ICN > CICN in the fundamental sector (every
    cell where the map's robot has no rotational symmetry)."""
    poses = np.concatenate([np.column_stack([fmap.xy, np.full(len(fmap.xy), a)]) for a in fmap.alphas])
    icn = fmap.icn.ravel()
    target = fmap.p_f_count.ravel()
    a = architecture(str(fmap.meta.get("architecture", DEFAULT_NAME)))
    order = rotation_order(a.geometry_from_dict(fmap.meta["manipulator"])) if "manipulator" in fmap.meta else 3
    keep = (icn > fmap.cicn) & ((sector_turns(poses, order) == 0) if order > 1 else True)
    return np.column_stack([poses[keep], icn[keep]]), target[keep]


def train_ann(
    fmap: FailureMap, *, seed: int = 0, max_epochs: int = 20_000, patience: int = 500, lr: float = 3e-3, progress=None
) -> tuple[AnnEstimator, TrainReport]:
    """Train the 4x17 tanh network on a map (full-batch Adam, early stopping on validation MSE)."""
    import time

    t0 = time.perf_counter()
    x, y = training_set(fmap)
    rng = np.random.default_rng(seed)
    idx = rng.permutation(len(x))
    n_tr, n_va = int(0.7 * len(x)), int(0.15 * len(x))
    tr, va, te = idx[:n_tr], idx[n_tr : n_tr + n_va], idx[n_tr + n_va :]
    mean, scale = x[tr].mean(0), x[tr].std(0)
    scale = np.where(scale > 0, scale, 1.0)
    f = ((x - mean) / scale).astype(np.float32)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # bit-for-bit reproducible on one machine
    try:
        torch.manual_seed(seed)
        net = make_network()
        opt = torch.optim.Adam(net.parameters(), lr=lr)
        sched = torch.optim.lr_scheduler.ReduceLROnPlateau(opt, factor=0.5, patience=patience // 5)
        xt, yt = torch.from_numpy(f[tr]), torch.from_numpy(y[tr].astype(np.float32))
        xv, yv = torch.from_numpy(f[va]), torch.from_numpy(y[va].astype(np.float32))
        best, best_state, best_epoch, epoch = math.inf, None, 0, 0
        for epoch in range(1, max_epochs + 1):
            opt.zero_grad()
            loss = ((net(xt)[:, 0] - yt) ** 2).mean()
            loss.backward()
            opt.step()
            with torch.no_grad():
                v = float(((net(xv)[:, 0] - yv) ** 2).mean())
            sched.step(v)
            if v < best:
                best, best_epoch = v, epoch
                best_state = {k: t.clone() for k, t in net.state_dict().items()}
            elif epoch - best_epoch > patience:
                break
            if progress and epoch % 100 == 0:
                progress(epoch, max_epochs, v)
        assert best_state is not None, "no epoch had a finite validation loss"
        net.load_state_dict(best_state)
    finally:
        torch.set_num_threads(threads)
    meta = {
        "kind": "ann",
        "hidden": 17,
        "layers": 4,
        "seed": seed,
        "cicn": fmap.cicn,
        "alphas": fmap.meta["alphas"],
        **({"architecture": fmap.meta["architecture"]} if "architecture" in fmap.meta else {}),
        "manipulator": fmap.meta["manipulator"],
        "uncertainty": fmap.meta["uncertainty"],
        "map": {k: fmap.meta[k] for k in ("n_samples", "seed", "resolution")},
        "target": "p_f_count",
        "split": [len(tr), len(va), len(te)],
    }
    est = AnnEstimator(net, mean, scale, meta)
    pred = est.predict_features(f[te])
    test = regression_metrics(pred, y[te])
    return est, TrainReport(epochs=epoch, best_epoch=best_epoch, test=test, train_seconds=time.perf_counter() - t0)


def regression_metrics(pred: np.ndarray, truth: np.ndarray) -> dict:
    err = pred - truth
    ss = ((truth - truth.mean()) ** 2).sum()
    return {
        "n": int(len(truth)),
        "mse": float((err**2).mean()),
        "mae": float(np.abs(err).mean()),
        "r2": float(1 - (err**2).sum() / ss) if ss > 0 else float("nan"),
        "max_abs": float(np.abs(err).max()),
    }
