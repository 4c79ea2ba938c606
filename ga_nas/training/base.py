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
from collections.abc import Sequence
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
from ga_nas.training.resume import RestartState, TrainingState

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
        self, problem: Problem, theta0: torch.Tensor, *, seed: int, restart_ids: list[int], deadline: Deadline,
        resumed: Sequence[RestartState] | None = None,
    ) -> list[RestartOutcome]:
        """Train the ``R`` networks ``theta0`` ``(R, P)`` as one batch and say how each ended
        (the loop of :mod:`ga_nas.training.restarts`). With ``resumed`` (the restarts of a paused
        training, :mod:`ga_nas.training.resume`), ``theta0`` holds their current weights (the best
        ones of those that ended): the book and the optimiser are theirs, the ended ones stay
        ended, and the loop goes on where it paused (their losses are recorded already)."""
        kw = {"has_val": problem.val is not None, "failure": self.validation_failure, "extra": self.extra_history}
        book = RestartBook(theta0, **kw) if resumed is None else RestartBook.resumed(resumed, theta0, **kw)
        state = self.start(problem, theta0, book, seed=seed, restart_ids=restart_ids)
        if resumed is None:
            book.record(state.theta, *state.losses())
        elif book.stop({i: r.reason for i, r in enumerate(resumed) if not r.paused}, state):
            state.restore([dict(resumed[i].optimiser) for i in book.ids])
        while book.stop(book.limits(self.config, deadline.expired()), state) and book.stop(state.checks(), state):
            state.epoch()
            book.advance()
            book.record(state.theta, *state.losses())
        return book.outcomes()

    def resume(self, architecture: Architecture, data: TrainingData, state: TrainingState) -> TrainResult:
        """Continue the paused training ``state`` (a :class:`TrainResult`'s ``state``, trained
        with this trainer's settings but a lower ``epochs``) to this trainer's ``epochs``: the
        result is bit for bit the one of a straight training to them (see
        :mod:`ga_nas.training.resume`). ``state``'s restarts and their epochs count in the result."""
        start = time.perf_counter()
        problem = self.prepare(architecture, data)
        if state.trainer != self.name or state.n_params != problem.layout.n_params:
            raise TrainingError(
                f"resume: the state is of a {state.trainer} training of {state.n_params} parameters; this is a "
                f"{self.name} trainer and {architecture.describe()} has {problem.layout.n_params}"
            )
        restarts = list(state.restarts)
        theta = torch.stack([torch.as_tensor(r.theta if r.paused else r.best_theta) for r in restarts])
        return self._run(problem, theta, state.seed, [r.restart for r in restarts], start, resumed=restarts)

    # -- bookkeeping --------------------------------------------------------------------
    def _run(self, problem: Problem, theta0: torch.Tensor, seed: int, ids: list[int], start: float,
             resumed: list[RestartState] | None = None) -> TrainResult:
        deadline = Deadline(start, self.config.max_time_s)
        theta0 = theta0.to(device=problem.device, dtype=problem.dtype)
        group = self.restart_batch(problem, len(ids))
        loop_start = time.perf_counter()
        outcomes: list[RestartOutcome] = []
        for first in range(0, len(ids), group):
            outcomes += self.fit_batch(problem, theta0[first : first + group], seed=seed,
                                       restart_ids=ids[first : first + group], deadline=deadline,
                                       resumed=None if resumed is None else resumed[first : first + group])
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
            state=_paused_state(self.name, seed, problem.layout.n_params, ids, outcomes),
        )


def _paused_state(trainer: str, seed: int, n_params: int, ids: list[int],
                  outcomes: list[RestartOutcome]) -> TrainingState | None:
    """The training's :class:`~ga_nas.training.resume.TrainingState` if a restart is paused."""
    if not any(o.current is not None for o in outcomes):
        return None

    def host(t: torch.Tensor) -> np.ndarray:
        return t.detach().to("cpu", torch.float64).numpy().copy()

    return TrainingState(trainer, seed, n_params, tuple(
        RestartState(
            restart=rid, reason=o.stop_reason, epochs=o.epochs, failures=o.failures, best_epoch=o.best_epoch,
            best_train_mse=o.best_train_mse, best_val_mse=o.best_val_mse, best_theta=host(o.theta),
            train_mse=tuple(o.train_mse), val_mse=tuple(o.val_mse),
            extra={k: tuple(v) for k, v in o.extra.items()},
            theta=None if o.current is None else host(o.current), optimiser=dict(o.optimiser),
        )
        for rid, o in zip(ids, outcomes, strict=True)
    ))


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
