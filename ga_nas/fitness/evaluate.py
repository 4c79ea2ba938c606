"""Evaluating one population member: train its network, then score it (Eq. 4.14).

This is the function the runner ships to its worker processes. It imports torch (through
``ga_nas.training``) and is therefore not imported by ``ga_nas.fitness`` itself.

The fitness is computed from the validation split only; the train and test errors are recorded
with every evaluation (so the test figures of every member are known) but never reach selection.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ga_nas.config.training import TrainerSettings
from ga_nas.encoding import Architecture
from ga_nas.fitness.penalty import FitnessFunction
from ga_nas.storage.records import EvalStatus, EvaluationRecord


@dataclass(frozen=True)
class EvaluationTask:
    """What a worker needs to evaluate one member (small; sent with every task).

    A multi-fidelity evaluation (``fitness.fidelity``) sets ``epochs``, the rung's epoch cap
    counted from the start of the network's training; a promotion also sets ``resume``: the
    previous rung's paused training (the JSON form of :class:`~ga_nas.training.resume.TrainingState`:
    every restart's weights, optimiser state and stopping bookkeeping), which is continued to
    ``epochs``. The continued training is bit for bit the straight training to ``epochs``.
    """

    key: str
    genome: str
    architecture: dict[str, Any]
    seed: int
    generation: int
    epochs: int | None = None
    resume: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class EvaluationContext:
    """What every evaluation shares (large; shipped once to each worker).

    ``data`` is a :class:`ga_nas.training.TrainingData` holding all candidate inputs; each member
    selects its own. ``trainer_config`` is the validated training settings
    (:class:`~ga_nas.config.training.TrainerSettings`, shipped to the workers as it is).
    ``trainer`` is anything with ``train(architecture, data, *, seed)``; by default the one
    ``trainer_config`` describes is built in the worker.
    """

    data: Any
    trainer_config: TrainerSettings
    fitness: FitnessFunction
    trainer: Any = None
    val_target_std: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        if not self.val_target_std:
            std = np.asarray(self.data.val.Y, dtype=np.float64).std(axis=0)
            object.__setattr__(self, "val_target_std", tuple(float(s) for s in std))


@dataclass(frozen=True)
class EvaluationResult:
    """A member's evaluation: its record and the trained network."""

    record: EvaluationRecord
    network: Any = None


_TRAINERS: dict[int, Any] = {}


def _trainer(context: EvaluationContext, epochs: int | None = None) -> Any:
    if epochs is not None:  # a rung of a multi-fidelity evaluation: the same trainer, capped
        from ga_nas.training import make_trainer

        base = context.trainer.config if context.trainer is not None else context.trainer_config
        return make_trainer(base.model_copy(update={"epochs": int(epochs)}))
    if context.trainer is not None:
        return context.trainer
    # Built once per worker process and context (the context is installed once per worker).
    cached = _TRAINERS.get(id(context))
    if cached is None:
        from ga_nas.training import make_trainer

        cached = make_trainer(context.trainer_config)
        _TRAINERS.clear()
        _TRAINERS[id(context)] = cached
    return cached


def epochs_spent(result: Any) -> int:
    """The epochs a training ran, all its restarts together (``TrainResult.restarts``); a
    trainer that reports no restarts ran its ``epochs``."""
    restarts = getattr(result, "restarts", None)
    return sum(int(r.epochs) for r in restarts) if restarts else int(result.epochs)


def evaluate_member(task: EvaluationTask, context: EvaluationContext) -> EvaluationResult:
    """Train ``task``'s network on ``context.data`` with ``task.seed`` and score it."""
    start = time.perf_counter()
    arch = Architecture.from_dict(task.architecture)
    data = context.data.select_inputs(arch.inputs)
    cpu_start = time.process_time()
    before = 0  # the epochs of a continued training's earlier rungs (spent already)
    if task.resume is not None:
        from ga_nas.training.resume import TrainingState

        paused = TrainingState.from_json(task.resume, where=f"{task.key}: the training to continue")
        if task.epochs is None or any(r.epochs >= task.epochs for r in paused.restarts if r.paused):
            raise ValueError(f"{task.key}: a continued training needs an epoch cap above the epochs it ran "
                             f"({task.epochs})")
        before = paused.epochs_run
        result = _trainer(context, task.epochs).resume(arch, data, paused)
    else:
        result = _trainer(context, task.epochs).train(arch, data, seed=task.seed)
    cpu_time_s = time.process_time() - cpu_start
    errors = {
        split: (None if errs is None else {name: float(v) for name, v in errs.rmse.items()})
        for split, errs in result.errors.items()
    }
    val = errors.get("val")
    if not val:
        raise ValueError("the validation split is empty; the fitness needs it")
    val_rmse = [val[name] for name in arch.outputs]
    score = context.fitness.score(arch, val_rmse, context.val_target_std)
    finite = all(math.isfinite(v) for v in val_rmse)
    ok = result.status == "ok" and finite
    record = EvaluationRecord(
        key=task.key,
        genome=task.genome,
        generation=task.generation,
        seed=task.seed,
        architecture=arch.to_dict(),
        n_params=int(result.n_params),
        status=EvalStatus.OK if ok else EvalStatus.DIVERGED,
        reason=None if ok else "training diverged (NaN or inf)",
        fitness=float(score.fitness) if finite else 0.0,
        accuracy=float(score.accuracy) if finite else 0.0,
        nrmse={name: float(v) for name, v in zip(arch.outputs, score.nrmse, strict=True)},
        errors=errors,
        epochs=int(result.epochs),
        stop_reason=result.stop_reason,
        train_time_s=float(result.train_time_s),
        time_s=time.perf_counter() - start,
        epochs_spent=epochs_spent(result) - before,
        cpu_time_s=cpu_time_s,
    )
    if task.epochs is not None:
        record = _with_fidelity(record, task, result, full=int(context.trainer_config.epochs))
    return EvaluationResult(record=record, network=result.network if finite else None)


def _with_fidelity(record: EvaluationRecord, task: EvaluationTask, result: Any, *, full: int) -> EvaluationRecord:
    """A rung's record: its fidelity (the cap, or ``full`` when the cap is the full training or
    every restart ended on its own rules before it: a straight training to ``full`` gives the
    same bits) and, below the full fidelity, the paused training to continue from."""
    from ga_nas.training.resume import PAUSED_REASONS  # a training ran: ga_nas.training is loaded

    restarts = getattr(result, "restarts", None) or ()
    own_end = bool(restarts) and all(r.stop_reason not in PAUSED_REASONS for r in restarts)
    cap = int(task.epochs) if task.epochs is not None else full
    fidelity = full if cap >= full or (own_end and record.status is EvalStatus.OK) else cap
    state = getattr(result, "state", None)
    resume = state.to_json() if fidelity < full and state is not None else None
    return replace(record, fidelity=fidelity, resume=resume)
