"""A simple in-process driver for :class:`~ga_nas.evolution.GeneticAlgorithm`, and the callback hook.

:func:`evolve` evaluates the pending networks of each generation one after the other, in this
process. It is what the tests and small experiments use; the runner has its own parallel driver
(worker processes, journal, checkpoints) around the same ask/tell loop and the same
:class:`Callback` protocol.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from ga_nas.encoding import Architecture
from ga_nas.evolution.history import GenerationRecord, HallOfFameEntry

if TYPE_CHECKING:  # pragma: no cover
    from ga_nas.evolution.algorithm import GeneticAlgorithm

#: ``evaluate(architecture, seed) -> fitness``: train and score one network with the given seed.
EvaluateFn = Callable[[Architecture, int], float]


@runtime_checkable
class Callback(Protocol):
    """Called after every completed generation, before the next one is bred.

    A callback may read the GA (``ga.state_dict()`` for a checkpoint, ``ga.best``) and may end
    the run with ``ga.stop(reason)``; it must not call ``ask``/``tell``. A plain function
    ``fn(ga, record)`` is accepted wherever a callback is.
    """

    def on_generation(self, ga: GeneticAlgorithm, record: GenerationRecord) -> None: ...


@dataclass(frozen=True)
class EvolutionResult:
    best: HallOfFameEntry
    best_architecture: Architecture
    hall_of_fame: tuple[HallOfFameEntry, ...]
    history: tuple[GenerationRecord, ...]
    stop_reason: str
    n_evaluations: int  # distinct networks evaluated (cache hits not counted)


def _notify(callback: Callback | Callable[..., None], ga: GeneticAlgorithm, record: GenerationRecord) -> None:
    hook = getattr(callback, "on_generation", None)
    if hook is not None:
        hook(ga, record)
    elif callable(callback):
        callback(ga, record)
    else:
        raise TypeError(f"a callback needs on_generation(ga, record) or must be callable, got {callback!r}")


def evolve(
    ga: GeneticAlgorithm,
    evaluate_fn: EvaluateFn,
    *,
    callbacks: Iterable[Callback | Callable[..., None]] = (),
) -> EvolutionResult:
    """Run ``ga`` to its end, evaluating every new network with ``evaluate_fn(architecture, seed)``.

    ``seed`` is :func:`~ga_nas.evolution.evaluation_seed` of the run's seed and the network's
    key. Works on a fresh GA or on one restored with ``GeneticAlgorithm.from_state``.
    """
    callbacks = tuple(callbacks)
    while not ga.done:
        batch = ga.ask()
        fitness = {
            key: evaluate_fn(architecture, ga.evaluation_seed(key))
            for key, architecture in batch.pending().items()
        }
        record = ga.tell(fitness)
        for callback in callbacks:
            _notify(callback, ga, record)
    best = ga.best
    if best is None:  # stopped before any generation was evaluated
        raise RuntimeError(f"the run ended ({ga.stop_reason}) before any generation was evaluated")
    return EvolutionResult(
        best=best,
        best_architecture=ga.layout.decode(best.genome),
        hall_of_fame=ga.hall_of_fame,
        history=ga.history,
        stop_reason=ga.stop_reason or "",
        n_evaluations=len(ga.evaluated),
    )
