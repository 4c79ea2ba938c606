"""The bookkeeping of a batch of restarts, shared by every trainer.

:class:`RestartBook` keeps, per restart of a batch: the epochs run, the latest and the best
training/validation MSE, the best weights and their epoch, the per-epoch history (plus any
trainer-specific series, such as LM's damping factor), the count of validation checks without
improvement, and why it stopped. A trainer supplies only its optimiser as a :class:`BatchState`;
:meth:`ga_nas.training.BatchedTrainer.fit_batch` runs the loop:

1. record the losses of the initial weights;
2. stop the restarts that diverged (a non-finite training MSE), reached ``goal``, ran ``epochs``
   epochs or ran out of time (``max_time_s``), in that order;
3. stop those that the trainer's own checks stop (LM: ``min_grad``, ``mu_max``, ``max_fail``;
   Adam: ``patience``);
4. one epoch of optimiser steps for the restarts still running, then record their losses and
   go back to 2.

A record improves on the best when it is the first, when its score (the validation MSE, the
training MSE without a validation split) is below the best, or when it is finite and the best
is not. A record that does not improve counts as a failed validation check when it is worse
than the best (``failure = "worse"``: MATLAB trainlm's ``max_fail``) or whenever it is not better
(``failure = "not_better"``: the usual early-stopping patience).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import torch

from ga_nas.training.resume import PAUSED_REASONS, RestartState

if TYPE_CHECKING:
    from ga_nas.config.training import TrainerSettings

Failure = Literal["worse", "not_better"]


@dataclass
class RestartOutcome:
    """How one restart of a batch ended (built by :meth:`RestartBook.outcomes`).

    ``theta`` is the returned parameter vector (best validation, or last), ``(P,)``.
    History entry 0 belongs to the initial weights; ``extra`` holds the trainer's own series.
    """

    status: str
    stop_reason: str
    epochs: int
    best_epoch: int
    best_train_mse: float
    best_val_mse: float | None
    theta: torch.Tensor
    train_mse: list[float]
    val_mse: list[float]
    extra: dict[str, list[float]] = field(default_factory=dict)
    #: failed validation checks in a row at its end
    failures: int = 0
    #: a paused restart's current weights ``(P,)`` and its optimiser's state (:meth:`BatchState.snapshot`)
    current: torch.Tensor | None = None
    optimiser: dict[str, Any] = field(default_factory=dict)


class BatchState(ABC):
    """A trainer's optimiser state for one batch of restarts; its rows follow ``book.ids``.

    ``theta`` holds the running restarts' current weights ``(len(book.ids), P)``.
    """

    book: RestartBook
    theta: torch.Tensor

    @abstractmethod
    def losses(self) -> tuple[np.ndarray, np.ndarray | None, Mapping[str, np.ndarray]]:
        """Per running restart (in ``book.ids`` order): the training MSE of the current weights,
        the validation MSE (``None`` without a validation split) and the trainer's own series."""

    def checks(self) -> dict[int, str]:
        """The trainer's own stopping criteria: ``{restart: stop_reason}`` (none by default)."""
        return {}

    @abstractmethod
    def epoch(self) -> None:
        """One epoch of optimiser steps for every running restart."""

    @abstractmethod
    def keep(self, positions: Sequence[int]) -> None:
        """Keep only the rows at ``positions`` (of ``book.ids`` before the stop) of every tensor."""

    def snapshot(self, position: int) -> dict[str, Any]:
        """The optimiser's own state of the running restart at ``position`` (of ``book.ids``), as
        numbers and numpy arrays (:mod:`ga_nas.training.resume`); called when the epoch cap pauses it."""
        return {}

    def restore(self, states: Sequence[Mapping[str, Any]]) -> None:  # noqa: B027 - no state: nothing to do
        """Take back :meth:`snapshot`'s states, one per running restart (in ``book.ids`` order),
        so that the next :meth:`checks` and :meth:`epoch` go on as if the training had not paused."""


class RestartBook:
    """Per-restart bookkeeping of one batch (see the module docstring)."""

    def __init__(
        self, theta0: torch.Tensor, *, has_val: bool, failure: Failure = "not_better", extra: Sequence[str] = ()
    ) -> None:
        n = int(theta0.shape[0])
        self.n = n
        self.has_val = has_val
        self.failure = failure
        self.ids: list[int] = list(range(n))
        self.epoch = np.zeros(n, dtype=np.int64)
        self.failures = np.zeros(n, dtype=np.int64)
        self.perf = np.full(n, math.nan)
        self.best_perf = np.full(n, math.nan)
        self.best_vperf = np.full(n, math.nan) if has_val else None
        self.best_epoch = np.zeros(n, dtype=np.int64)
        self.best_theta = theta0.clone()
        self.train_mse: list[list[float]] = [[] for _ in range(n)]
        self.val_mse: list[list[float]] = [[] for _ in range(n)]
        self.extra: dict[str, list[list[float]]] = {name: [[] for _ in range(n)] for name in extra}
        self.reason: list[str | None] = [None] * n
        self.paused: dict[int, tuple[torch.Tensor, dict[str, Any]]] = {}
        self._recorded = False

    @classmethod
    def resumed(cls, restarts: Sequence[RestartState], like: torch.Tensor, *, has_val: bool,
                failure: Failure = "not_better", extra: Sequence[str] = ()) -> RestartBook:
        """The book of a paused training's ``restarts`` as it ended (every restart running; the
        caller stops those that had ended, see :meth:`ga_nas.training.BatchedTrainer.fit_batch`).
        ``like``: a tensor of the training's device and dtype."""
        best = torch.stack([torch.as_tensor(r.best_theta) for r in restarts]).to(like)
        book = cls(best, has_val=has_val, failure=failure, extra=extra)
        for i, r in enumerate(restarts):
            book.epoch[i], book.failures[i], book.best_epoch[i] = r.epochs, r.failures, r.best_epoch
            book.perf[i] = r.train_mse[-1] if r.train_mse else math.nan
            book.best_perf[i] = r.best_train_mse
            if book.best_vperf is not None:
                book.best_vperf[i] = math.nan if r.best_val_mse is None else r.best_val_mse
            book.train_mse[i], book.val_mse[i] = list(r.train_mse), list(r.val_mse)
            for name in extra:
                book.extra[name][i] = list(r.extra.get(name, ()))
        book._recorded = True
        return book

    def rows(self, positions: Sequence[int] | np.ndarray) -> torch.Tensor:
        """``positions`` as an index tensor on the device of the weights."""
        return torch.as_tensor(np.asarray(positions, dtype=np.int64), device=self.best_theta.device)

    def record(
        self,
        theta: torch.Tensor,
        perf: np.ndarray,
        vperf: np.ndarray | None,
        extra: Mapping[str, np.ndarray] | None = None,
    ) -> None:
        """Record the losses of the running restarts' current weights ``theta`` (rows in
        ``ids`` order) and keep the weights of those that improved."""
        first = not self._recorded
        self._recorded = True
        improved: list[int] = []
        for j, r in enumerate(self.ids):
            self.perf[r] = perf[j]
            self.train_mse[r].append(float(perf[j]))
            for name, values in (extra or {}).items():
                self.extra[name][r].append(float(values[j]))
            if vperf is not None:
                assert self.best_vperf is not None
                self.val_mse[r].append(float(vperf[j]))
                score, best = vperf[j], self.best_vperf[r]
            else:
                score, best = perf[j], self.best_perf[r]
            if first or score < best or (math.isfinite(score) and not math.isfinite(best)):
                improved.append(j)
                self.failures[r] = 0
            elif self.has_val and (score > best if self.failure == "worse" else True):
                self.failures[r] += 1
        if not improved:
            return
        source = theta if len(improved) == len(self.ids) else theta.index_select(0, self.rows(improved))
        self.best_theta.index_copy_(0, self.rows([self.ids[j] for j in improved]), source)
        for j in improved:
            r = self.ids[j]
            self.best_perf[r] = perf[j]
            self.best_epoch[r] = self.epoch[r]
            if vperf is not None:
                assert self.best_vperf is not None
                self.best_vperf[r] = vperf[j]

    def limits(self, config: TrainerSettings, expired: bool) -> dict[int, str]:
        """The stops every trainer shares, in this order: ``diverged`` (a non-finite training
        MSE), ``goal``, ``epochs``, ``time``."""
        stopped: dict[int, str] = {}
        for r in self.ids:
            if not math.isfinite(self.perf[r]):
                stopped[r] = "diverged"
            elif self.perf[r] <= config.goal:
                stopped[r] = "goal"
            elif self.epoch[r] >= config.epochs:
                stopped[r] = "epochs"
            elif expired:
                stopped[r] = "time"
        return stopped

    def stop(self, stopped: Mapping[int, str], state: BatchState) -> bool:
        """End the restarts in ``stopped`` (``{restart: reason}``), drop their rows from
        ``state``; true while some restart is still running."""
        if not stopped:
            return bool(self.ids)
        keep = [j for j, r in enumerate(self.ids) if r not in stopped]
        for j, r in enumerate(self.ids):
            if r in stopped:
                self.reason[r] = stopped[r]
                if stopped[r] in PAUSED_REASONS:  # what continuing it needs (ga_nas.training.resume)
                    self.paused[r] = (state.theta[j].detach().clone(), state.snapshot(j))
        self.ids = [self.ids[j] for j in keep]
        if self.ids:
            state.keep(keep)
        return bool(self.ids)

    def advance(self) -> None:
        """One more epoch for every running restart."""
        self.epoch[np.asarray(self.ids, dtype=np.int64)] += 1

    def outcomes(self) -> list[RestartOutcome]:
        out = []
        for r in range(self.n):
            why = self.reason[r] or "epochs"
            out.append(
                RestartOutcome(
                    status="diverged" if why == "diverged" else "ok",
                    stop_reason=why,
                    epochs=int(self.epoch[r]),
                    best_epoch=int(self.best_epoch[r]),
                    best_train_mse=float(self.best_perf[r]),
                    best_val_mse=None if self.best_vperf is None else float(self.best_vperf[r]),
                    theta=self.best_theta[r].clone(),
                    train_mse=self.train_mse[r],
                    val_mse=self.val_mse[r],
                    extra={name: series[r] for name, series in self.extra.items()},
                    failures=int(self.failures[r]),
                    current=self.paused[r][0] if r in self.paused else None,
                    optimiser=self.paused[r][1] if r in self.paused else {},
                )
            )
        return out


__all__ = ["BatchState", "Failure", "RestartBook", "RestartOutcome"]
