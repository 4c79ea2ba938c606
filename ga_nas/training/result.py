"""What a training call returns: :class:`TrainResult` and its parts (frozen dataclasses)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ga_nas.models.network import Network
from ga_nas.training.resume import TrainingState

Status = Literal["ok", "diverged"]

#: Why training stopped. LM (as MATLAB trainlm): ``epochs``, ``goal``, ``min_grad``,
#: ``mu_max``, ``max_fail`` (validation checks); Adam: ``epochs``, ``goal``, ``patience``;
#: both: ``time`` (``max_time_s`` reached) and ``diverged`` (a non-finite loss or system).
STOP_REASONS: tuple[str, ...] = ("epochs", "goal", "min_grad", "mu_max", "max_fail", "patience", "time", "diverged")


@dataclass(frozen=True)
class SplitErrors:
    """Errors of one split, per output name.

    Attributes:
        n: number of rows.
        rmse: root-mean-square error in the output's original units.
        rmse_scaled: the same on the scaled outputs (what training minimises).
        error_std: standard deviation of the error (original units; the thesis's figure).
        max_abs: largest absolute error (original units).
    """

    n: int
    rmse: Mapping[str, float]
    rmse_scaled: Mapping[str, float]
    error_std: Mapping[str, float]
    max_abs: Mapping[str, float]

    @classmethod
    def compute(cls, names: tuple[str, ...], y_true: np.ndarray, y_pred: np.ndarray, scaled_error: np.ndarray):
        with np.errstate(over="ignore", invalid="ignore"):  # a diverged network: inf / nan, reported as such
            return cls._compute(names, y_true, y_pred, scaled_error)

    @classmethod
    def _compute(cls, names, y_true, y_pred, scaled_error):
        err = y_pred - y_true
        return cls(
            n=int(y_true.shape[0]),
            rmse={n: float(v) for n, v in zip(names, np.sqrt(np.mean(err**2, axis=0)), strict=True)},
            rmse_scaled={n: float(v) for n, v in zip(names, np.sqrt(np.mean(scaled_error**2, axis=0)), strict=True)},
            error_std={n: float(v) for n, v in zip(names, np.std(err, axis=0), strict=True)},
            max_abs={n: float(v) for n, v in zip(names, np.max(np.abs(err), axis=0), strict=True)},
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "n": self.n,
            "rmse": _finite_or_none(self.rmse),
            "rmse_scaled": _finite_or_none(self.rmse_scaled),
            "error_std": _finite_or_none(self.error_std),
            "max_abs": _finite_or_none(self.max_abs),
        }


@dataclass(frozen=True)
class History:
    """Per-epoch record of the winning restart; entry 0 is the initial weights.

    Attributes:
        train_mse: training MSE of the scaled outputs (the mean over rows and outputs).
        val_mse: validation MSE (empty without a validation split).
        extra: the trainer's own per-epoch series by name (LM: ``mu``, the damping factor
            after each epoch; none for Adam).
    """

    train_mse: tuple[float, ...]
    val_mse: tuple[float, ...] = ()
    extra: Mapping[str, tuple[float, ...]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """``train_mse``, ``val_mse`` and each series of ``extra`` under its name."""
        out: dict[str, Any] = {"train_mse": _list(self.train_mse), "val_mse": _list(self.val_mse)}
        out.update({name: _list(values) for name, values in self.extra.items()})
        return out


@dataclass(frozen=True)
class RestartSummary:
    """How one restart ended.

    Attributes:
        restart: its index (its seed stream is ``SeedSequence(seed, spawn_key=(restart,))``).
        status: ``ok`` or ``diverged``.
        stop_reason: see :data:`STOP_REASONS`.
        epochs: epochs run.
        best_epoch: the epoch whose weights are returned.
        train_mse: training MSE at ``best_epoch``.
        val_mse: validation MSE at ``best_epoch`` (``None`` without a validation split).
    """

    restart: int
    status: Status
    stop_reason: str
    epochs: int
    best_epoch: int
    train_mse: float
    val_mse: float | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "restart": self.restart,
            "status": self.status,
            "stop_reason": self.stop_reason,
            "epochs": self.epochs,
            "best_epoch": self.best_epoch,
            "train_mse": _finite(self.train_mse),
            "val_mse": None if self.val_mse is None else _finite(self.val_mse),
        }


@dataclass(frozen=True, eq=False)
class TrainResult:
    """The outcome of one training call (all restarts of one architecture).

    Attributes:
        trainer: ``lm`` or ``adam``.
        status: ``ok``, or ``diverged`` when every restart diverged.
        stop_reason: why the winning restart stopped (:data:`STOP_REASONS`).
        epochs: epochs the winning restart ran.
        best_epoch: the epoch of the returned weights (best validation, or last).
        errors: per split (``train``/``val``/``test``) the errors of the returned network;
            ``None`` for an empty split.
        wall_time_s: the whole call, from data preparation to metrics [s].
        train_time_s: the training loop alone (all restarts, batched) [s].
        time_per_epoch_s: ``train_time_s`` / the epochs of all restarts together [s].
        n_params: weights and biases of the network.
        best_restart: index of the winning restart.
        restarts: how each restart ended.
        history: the winning restart's per-epoch losses.
        network: the trained network (the winning restart's returned weights).
        seed: the call's seed.
        config: the trainer's configuration (as a plain mapping).
        state: where a training paused by its epoch cap stands, to continue it exactly
            (:meth:`ga_nas.training.BatchedTrainer.resume`); ``None`` when no restart was paused.
    """

    trainer: str
    status: Status
    stop_reason: str
    epochs: int
    best_epoch: int
    errors: Mapping[str, SplitErrors | None]
    wall_time_s: float
    train_time_s: float
    time_per_epoch_s: float
    n_params: int
    best_restart: int
    restarts: tuple[RestartSummary, ...]
    history: History
    network: Network
    seed: int
    config: Mapping[str, Any] = field(default_factory=dict)
    state: TrainingState | None = None

    def rmse(self, split: str = "val") -> dict[str, float] | None:
        """RMSE per output in original units, ``None`` for an empty split."""
        errors = self.errors.get(split)
        return None if errors is None else dict(errors.rmse)

    def to_dict(self, *, history: bool = True) -> dict[str, Any]:
        """A JSON-ready summary (everything but the weights)."""
        out: dict[str, Any] = {
            "trainer": self.trainer,
            "status": self.status,
            "stop_reason": self.stop_reason,
            "epochs": self.epochs,
            "best_epoch": self.best_epoch,
            "time_s": self.wall_time_s,
            "train_time_s": self.train_time_s,
            "time_per_epoch_s": self.time_per_epoch_s,
            "n_params": self.n_params,
            "best_restart": self.best_restart,
            "seed": self.seed,
            "architecture": self.network.architecture.to_dict(),
            "scaling": self.network.scaling,
        }
        names = self.network.architecture.outputs
        for split in ("train", "val", "test"):
            errors = self.errors.get(split)
            out[split] = {n: None for n in names} if errors is None else _finite_or_none(errors.rmse)
        out["errors"] = {s: (None if e is None else e.to_dict()) for s, e in self.errors.items()}
        out["restarts"] = [r.to_dict() for r in self.restarts]
        if history:
            out["history"] = self.history.to_dict()
        out["config"] = dict(self.config)
        return out


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _finite_or_none(values: Mapping[str, float]) -> dict[str, float | None]:
    return {k: _finite(v) for k, v in values.items()}


def _list(values: tuple[float, ...]) -> list[float | None]:
    return [_finite(v) for v in values]
