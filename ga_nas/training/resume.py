"""A training paused at its epoch cap, to be continued exactly (multi-fidelity evaluation, issue 22).

A training capped at ``epochs`` below what it would run (a rung of successive halving) ends with
some restarts *paused*: stopped only by the cap (or the clock: ``epochs``, ``time``). Its
:class:`TrainingState` holds every restart as the :class:`~ga_nas.training.restarts.RestartBook`
had it (the epochs run, the latest and best losses, the best weights and their epoch, the count
of failed validation checks, the per-epoch history) and, for a paused restart, its current
weights and its optimiser's own state (LM: the damping factor ``mu``, the training SSE and the
validation MSE of the current weights; Adam: the moments, the step count and the mini-batch
shuffler's generator state). :meth:`ga_nas.training.BatchedTrainer.resume` continues the paused
restarts from there with a higher cap, so a training capped at ``c1`` and resumed to ``c2``
gives the same bits as one trained straight to ``c2`` (``tests/training/test_resume.py``); the
restarts that ended on their own rules stay as they ended.

The JSON form (:meth:`TrainingState.to_json`) is what a run journals for a promotion to continue
from: every float array is the base64 of its little-endian float64 bytes (exact, and NaN-safe
where JSON has no NaN), a generator state the base64 of its bytes; nothing is pickled.
"""

from __future__ import annotations

import base64
import binascii
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ga_nas.errors import TrainingError

#: The stop reasons that end a restart only because of the epoch cap or the clock: a paused
#: restart, which more epochs continue. Any other reason (goal, min_grad, mu_max, max_fail,
#: patience, diverged) is the trainer's own verdict, which more epochs would not change.
PAUSED_REASONS = frozenset({"epochs", "time"})

FORMAT = "ga-nas-training-state"


def _floats(values: Any) -> dict[str, str]:
    array = np.ascontiguousarray(np.asarray(values, dtype="<f8").ravel())
    return {"f8": base64.b64encode(array.tobytes()).decode("ascii")}


def _bytes(values: Any) -> dict[str, str]:
    array = np.ascontiguousarray(np.asarray(values, dtype=np.uint8).ravel())
    return {"u1": base64.b64encode(array.tobytes()).decode("ascii")}


def _encode(value: Any) -> Any:
    """A value of the state as JSON: arrays (float or byte) and floats as base64, the rest as is."""
    if isinstance(value, np.ndarray):
        return _bytes(value) if value.dtype == np.uint8 else _floats(value)
    if isinstance(value, float):
        return {"f": _floats([value])["f8"]}
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    raise TypeError(f"a training state holds arrays, numbers and strings, not {type(value).__name__}")


def _decode(value: Any, where: str) -> Any:
    if isinstance(value, Mapping):
        kind, text = next(iter(value.items())) if len(value) == 1 else (None, None)
        if kind not in ("f", "f8", "u1") or not isinstance(text, str):
            raise TrainingError(f"{where}: expected one of {{'f8' | 'f' | 'u1': base64}}, got {dict(value)!r:.80}")
        try:
            raw = base64.b64decode(text.encode("ascii"), validate=True)
        except (binascii.Error, ValueError, UnicodeEncodeError):
            raise TrainingError(f"{where}: not base64") from None
        if kind == "u1":
            return np.frombuffer(raw, dtype=np.uint8).copy()
        if len(raw) % 8 or (kind == "f" and len(raw) != 8):
            raise TrainingError(f"{where}: {len(raw)} bytes is not {'one' if kind == 'f' else 'a whole number of'} "
                                "float64 value(s)")
        values = np.frombuffer(raw, dtype="<f8").astype(np.float64)
        return float(values[0]) if kind == "f" else values
    return value


@dataclass(frozen=True)
class RestartState:
    """One restart of a :class:`TrainingState` (see the module docstring).

    ``restart`` is its seed stream; ``theta`` its current weights and ``optimiser`` the trainer's
    own state, both only while it is paused (``reason`` in :data:`PAUSED_REASONS`).
    """

    restart: int
    reason: str
    epochs: int
    failures: int
    best_epoch: int
    best_train_mse: float
    best_val_mse: float | None
    best_theta: np.ndarray
    train_mse: tuple[float, ...]
    val_mse: tuple[float, ...]
    extra: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    theta: np.ndarray | None = None
    optimiser: Mapping[str, Any] = field(default_factory=dict)

    @property
    def paused(self) -> bool:
        return self.reason in PAUSED_REASONS and self.theta is not None

    def to_json(self) -> dict[str, Any]:
        return {
            "restart": self.restart, "reason": self.reason, "epochs": self.epochs, "failures": self.failures,
            "best_epoch": self.best_epoch,
            "best": _floats([self.best_train_mse, math.nan if self.best_val_mse is None else self.best_val_mse]),
            "has_val": self.best_val_mse is not None,
            "best_theta": _floats(self.best_theta), "train_mse": _floats(self.train_mse),
            "val_mse": _floats(self.val_mse), "extra": {k: _floats(v) for k, v in self.extra.items()},
            "theta": None if self.theta is None else _floats(self.theta),
            "optimiser": {k: _encode(v) for k, v in self.optimiser.items()},
        }

    @classmethod
    def from_json(cls, doc: Any, where: str) -> RestartState:
        if not isinstance(doc, Mapping):
            raise TrainingError(f"{where}: expected a mapping, got {type(doc).__name__}")
        try:
            ints = {name: doc[name] for name in ("restart", "epochs", "failures", "best_epoch")}
            reason, best, theta = doc["reason"], _decode(doc["best"], f"{where}.best"), doc["theta"]
            histories = {name: _decode(doc[name], f"{where}.{name}") for name in ("best_theta", "train_mse", "val_mse")}
            extra, optimiser = dict(doc["extra"]), dict(doc["optimiser"])
        except (KeyError, TypeError, ValueError) as exc:
            raise TrainingError(f"{where}: missing or malformed field ({exc})") from None
        for name, value in ints.items():
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise TrainingError(f"{where}: {name} = {value!r}; expected an integer >= 0")
        if not isinstance(reason, str) or not isinstance(best, np.ndarray) or best.shape != (2,):
            raise TrainingError(f"{where}: reason must be a string and best two floats")
        return cls(
            **ints, reason=reason, best_train_mse=float(best[0]),
            best_val_mse=float(best[1]) if doc.get("has_val") else None, best_theta=histories["best_theta"],
            train_mse=tuple(float(v) for v in histories["train_mse"]),
            val_mse=tuple(float(v) for v in histories["val_mse"]),
            extra={k: tuple(float(x) for x in _decode(v, f"{where}.extra.{k}")) for k, v in extra.items()},
            theta=None if theta is None else _decode(theta, f"{where}.theta"),
            optimiser={k: _decode(v, f"{where}.optimiser.{k}") for k, v in optimiser.items()},
        )


@dataclass(frozen=True)
class TrainingState:
    """A capped training's restarts, to continue it (see the module docstring)."""

    trainer: str
    seed: int
    n_params: int
    restarts: tuple[RestartState, ...]

    @property
    def paused(self) -> bool:
        """Whether some restart can continue."""
        return any(r.paused for r in self.restarts)

    @property
    def epochs_run(self) -> int:
        """The epochs its restarts ran, all together (what continuing it does not spend again)."""
        return sum(r.epochs for r in self.restarts)

    def to_json(self) -> dict[str, Any]:
        return {"format": FORMAT, "trainer": self.trainer, "seed": self.seed, "n_params": self.n_params,
                "restarts": [r.to_json() for r in self.restarts]}

    @classmethod
    def from_json(cls, doc: Any, where: str = "training state") -> TrainingState:
        """The state of :meth:`to_json`'s form; :class:`~ga_nas.errors.TrainingError` naming
        ``where`` and the field if it is not one."""
        if not isinstance(doc, Mapping) or doc.get("format") != FORMAT:
            raise TrainingError(f"{where}: not a {FORMAT} document")
        trainer, seed, n_params, restarts = (doc.get(k) for k in ("trainer", "seed", "n_params", "restarts"))
        if not isinstance(trainer, str) or not isinstance(seed, int) or not isinstance(n_params, int):
            raise TrainingError(f"{where}: trainer, seed and n_params must be a string and two integers")
        if not isinstance(restarts, list) or not restarts:
            raise TrainingError(f"{where}: restarts must be a non-empty list")
        states = tuple(RestartState.from_json(r, f"{where}.restarts[{i}]") for i, r in enumerate(restarts))
        for i, r in enumerate(states):
            vectors = [r.best_theta] + ([r.theta] if r.theta is not None else [])
            vectors += [v for k, v in r.optimiser.items() if isinstance(v, np.ndarray) and k in ("m", "v")]
            if any(v.shape != (n_params,) for v in vectors):
                raise TrainingError(f"{where}.restarts[{i}]: its weights do not have n_params = {n_params} values")
        return cls(trainer, seed, n_params, states)


__all__ = ["PAUSED_REASONS", "RestartState", "TrainingState"]
