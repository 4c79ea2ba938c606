"""The :class:`Trainer` protocol and the base class that owns a training call's bookkeeping.

A trainer is one file plus its own config class: it subclasses :class:`BatchedTrainer`, sets
``name`` and ``config_class``, joins the registry with
:func:`~ga_nas.training.registry.register_trainer` and implements :meth:`BatchedTrainer.start`,
which returns its optimiser for ``R`` same-shape networks (the restarts) as a
:class:`~ga_nas.training.restarts.BatchState`. The base class prepares the data (scaling fitted
on the training split), draws the seeded initial weights, runs the epochs with the restart
bookkeeping of :class:`~ga_nas.training.restarts.RestartBook` (losses, best weights, history,
the shared stopping criteria), picks the winning restart and turns it into a
:class:`~ga_nas.training.TrainResult`.
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
import torch

from ga_nas.config.training import TrainerSettings
from ga_nas.encoding import Architecture
from ga_nas.errors import TrainingError
from ga_nas.models.network import Network
from ga_nas.training.data import TrainingData
from ga_nas.training.init import check_seed, initial_parameters_batch
from ga_nas.training.kernels import workspace_bytes
from ga_nas.training.problem import Problem
from ga_nas.training.restarts import BatchState, Failure, RestartBook, RestartOutcome
from ga_nas.training.result import History, RestartSummary, SplitErrors, TrainResult

#: CPU workspace for one batch of restarts (see :meth:`BatchedTrainer.restart_batch`).
RESTART_BATCH_BYTES = 16 * 2**20


@runtime_checkable
class Trainer(Protocol):
    """Trains one architecture on one data set.

    Contract: ``train`` never changes global state (RNGs, thread counts); the same
    ``(architecture, data, seed)`` and configuration give a bitwise identical result in
    any process (on the CPU with one torch thread); a non-finite loss ends with
    ``status == "diverged"``, never an exception; bad input (an empty training split, an
    architecture whose columns the data lacks) raises a :class:`~ga_nas.errors.GaNasError`.
    """

    name: str

    def train(self, architecture: Architecture, data: TrainingData, *, seed: int) -> TrainResult: ...


class Deadline:
    """``max_time_s`` after the start of a call; ``expired()`` is always false without a limit."""

    def __init__(self, start: float, limit_s: float | None) -> None:
        self.at = None if limit_s is None else start + limit_s

    def expired(self) -> bool:
        return self.at is not None and time.perf_counter() >= self.at


class BatchedTrainer(ABC):
    """Base of the trainers: data preparation, seeded restarts, choice of the winner, result."""

    name: ClassVar[str]
    config_class: ClassVar[type[TrainerSettings]]
    #: what counts as a failed validation check (see :mod:`ga_nas.training.restarts`)
    validation_failure: ClassVar[Failure] = "not_better"
    #: the trainer's own per-epoch series, recorded in ``TrainResult.history.extra``
    extra_history: ClassVar[tuple[str, ...]] = ()

    def __init__(self, config: TrainerSettings) -> None:
        self.config = config

    # -- the protocol -------------------------------------------------------------------
    def train(self, architecture: Architecture, data: TrainingData, *, seed: int) -> TrainResult:
        """Train ``config.restarts`` seeded initialisations of ``architecture`` on ``data``
        (in one batch) and return the best on validation (on training without a val split)."""
        seed = check_seed(seed)
        start = time.perf_counter()
        problem = self.prepare(architecture, data)
        theta0 = initial_parameters_batch(problem.layout, self.config.init, seed, self.config.restarts)
        return self._run(problem, theta0, seed, list(range(self.config.restarts)), start)

    def train_from(
        self,
        architecture: Architecture,
        data: TrainingData,
        theta0: np.ndarray | torch.Tensor,
        *,
        seed: int = 0,
        restart_ids: list[int] | None = None,
    ) -> TrainResult:
        """Train from given initial parameters ``theta0`` of shape ``(R, P)`` (or ``(P,)``) in
        :class:`~ga_nas.models.ParameterLayout` order; ``restart_ids`` name their seed
        streams (mini-batch shuffling), ``0..R-1`` by default. ``config.restarts`` is ignored."""
        seed = check_seed(seed)
        start = time.perf_counter()
        problem = self.prepare(architecture, data)
        theta = torch.as_tensor(np.asarray(theta0) if not isinstance(theta0, torch.Tensor) else theta0)
        n_params = problem.layout.n_params
        if theta.numel() == 0 or theta.numel() % n_params or theta.dim() > 2 or theta.shape[-1] != n_params:
            raise TrainingError(
                f"train_from: initial parameters of shape {tuple(theta.shape)}; expected (R, {n_params}) "
                f"for {architecture.describe()}"
            )
        theta = theta.to(torch.float64).reshape(-1, n_params)
        ids = list(range(theta.shape[0])) if restart_ids is None else list(restart_ids)
        if len(ids) != theta.shape[0]:
            raise TrainingError(f"train_from: {theta.shape[0]} initial parameter rows but {len(ids)} restart ids")
        return self._run(problem, theta, seed, ids, start)

    def prepare(self, architecture: Architecture, data: TrainingData) -> Problem:
        if not isinstance(data, TrainingData):
            raise TrainingError(f"training data must be a TrainingData, got {type(data).__name__}")
        if data.train.n == 0:
            raise TrainingError("the train split is empty")
        cfg = self.config
        return Problem.prepare(
            architecture, data, scaling=cfg.scaling, device=cfg.device, dtype=cfg.dtype, chunk_rows=cfg.chunk_rows
        )

    def restart_batch(self, problem: Problem, n_restarts: int) -> int:
        """How many restarts train together: ``config.restart_batch``, else all on a GPU and on
        the CPU as many as fit :data:`RESTART_BATCH_BYTES` of workspace (a batch of large
        networks only thrashes the cache). Each restart's arithmetic is the same in any batch,
        so this changes the speed, never the result."""
        if self.config.restart_batch is not None:
            return min(self.config.restart_batch, n_restarts)
        if problem.device.type != "cpu":
            return n_restarts
        rows = min(problem.train.n, problem.chunk_rows)
        per_network = workspace_bytes(problem.layout, rows, torch.finfo(problem.dtype).bits // 8)
        return max(1, min(n_restarts, RESTART_BATCH_BYTES // per_network))

    # -- for subclasses -----------------------------------------------------------------
    @abstractmethod
    def start(
        self, problem: Problem, theta0: torch.Tensor, book: RestartBook, *, seed: int, restart_ids: list[int]
    ) -> BatchState:
        """The optimiser for the ``R`` networks ``theta0`` ``(R, P)`` (on ``problem.device``,
        ``problem.dtype``); ``restart_ids`` name their seed streams."""

    # -- the epochs ---------------------------------------------------------------------
    def fit_batch(
        self, problem: Problem, theta0: torch.Tensor, *, seed: int, restart_ids: list[int], deadline: Deadline
    ) -> list[RestartOutcome]:
        """Train the ``R`` networks ``theta0`` ``(R, P)`` as one batch and say how each ended
        (the loop of :mod:`ga_nas.training.restarts`)."""
        book = RestartBook(theta0, has_val=problem.val is not None, failure=self.validation_failure,
                           extra=self.extra_history)
        state = self.start(problem, theta0, book, seed=seed, restart_ids=restart_ids)
        book.record(state.theta, *state.losses())
        while book.stop(book.limits(self.config, deadline.expired()), state) and book.stop(state.checks(), state):
            state.epoch()
            book.advance()
            book.record(state.theta, *state.losses())
        return book.outcomes()

    # -- bookkeeping --------------------------------------------------------------------
    def _run(self, problem: Problem, theta0: torch.Tensor, seed: int, ids: list[int], start: float) -> TrainResult:
        deadline = Deadline(start, self.config.max_time_s)
        theta0 = theta0.to(device=problem.device, dtype=problem.dtype)
        group = self.restart_batch(problem, len(ids))
        loop_start = time.perf_counter()
        outcomes: list[RestartOutcome] = []
        for first in range(0, len(ids), group):
            outcomes += self.fit_batch(problem, theta0[first : first + group], seed=seed,
                                       restart_ids=ids[first : first + group], deadline=deadline)
        train_time = time.perf_counter() - loop_start
        best = _pick_winner(outcomes, has_val=problem.val is not None)
        won = outcomes[best]
        theta = won.theta.detach().to("cpu", torch.float64).numpy().copy()
        network = Network.from_parameters(problem.architecture, problem.input_scaler, problem.output_scaler, theta)
        errors = evaluate(network, problem.data)
        total_epochs = sum(o.epochs for o in outcomes)
        summaries = tuple(
            RestartSummary(
                restart=rid,
                status=o.status,  # type: ignore[arg-type]
                stop_reason=o.stop_reason,
                epochs=o.epochs,
                best_epoch=o.best_epoch,
                train_mse=o.best_train_mse,
                val_mse=o.best_val_mse,
            )
            for rid, o in zip(ids, outcomes, strict=True)
        )
        status = "ok" if any(o.status == "ok" for o in outcomes) else "diverged"
        return TrainResult(
            trainer=self.name,
            status=status,  # type: ignore[arg-type]
            stop_reason=won.stop_reason,
            epochs=won.epochs,
            best_epoch=won.best_epoch,
            errors=errors,
            wall_time_s=time.perf_counter() - start,
            train_time_s=train_time,
            time_per_epoch_s=train_time / total_epochs if total_epochs else 0.0,
            n_params=problem.layout.n_params,
            best_restart=ids[best],
            restarts=summaries,
            history=History(tuple(won.train_mse), tuple(won.val_mse), {k: tuple(v) for k, v in won.extra.items()}),
            network=network,
            seed=seed,
            config=self.config.model_dump(),
        )


def _pick_winner(outcomes: list[RestartOutcome], has_val: bool) -> int:
    """Lowest best-validation MSE (training MSE without validation) among the restarts that
    did not diverge (among all if every one did); ties go to the lowest index."""
    candidates = [i for i, o in enumerate(outcomes) if o.status == "ok"] or list(range(len(outcomes)))

    def key(i: int) -> tuple[float, int]:
        o = outcomes[i]
        v = o.best_val_mse if has_val else o.best_train_mse
        return (v if v is not None and math.isfinite(v) else math.inf, i)

    return min(candidates, key=key)


def evaluate(network: Network, data: TrainingData) -> dict[str, SplitErrors | None]:
    """Errors of ``network`` on each split of ``data`` (columns already those of the network)."""
    names = network.architecture.outputs
    out: dict[str, SplitErrors | None] = {}
    for split_name in ("train", "val", "test"):
        split = data.split(split_name)
        if split.n == 0:
            out[split_name] = None
            continue
        xs = network.input_scaler.transform(split.X)
        with np.errstate(over="ignore", invalid="ignore"):
            ys_pred = network.predict_scaled(xs)
            y_pred = network.output_scaler.inverse(ys_pred)
            scaled_error = ys_pred - network.output_scaler.transform(split.Y)
        out[split_name] = SplitErrors.compute(names, split.Y, y_pred, scaled_error)
    return out
