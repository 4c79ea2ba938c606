"""The search benchmark's problem, its budgets (trainings or epochs) and its multi-fidelity contenders.

Used by ``bench/search_peers.py`` (the script and its report). A network's training is keyed by
(seed, network key, the chain of epoch caps it was trained through): ``(200,)`` is a straight
training to the config's full ``training.epochs``; ``(25, 75, 200)`` is a training paused at 25
epochs, continued to 75, then to 200 (``EvaluationTask.resume``: the weights, the optimiser's
state and the stopping bookkeeping of every restart, so it gives the bits of the straight training
to 200, at the cost of the epochs after 75 only). Trainings are deterministic, so every contender
of a seed shares them.

A contender's answer is its best **full-fidelity** network: one trained to the full epochs, or
one whose every restart stopped on the trainer's own rules before the cap (its fitness then
equals a straight training's; the record's ``fidelity`` says so). A network only trained to a
lower rung is not counted as found.

The budget: each training a contender asks for is charged its ``epochs_spent`` (the epochs of
all its restarts in that call; asking again for a training it already did is free). A training is
started only while the contender's total is below the budget, so the total ends at most one
training's ``epochs_spent`` (at most restarts x full epochs) above it.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.config import load_config
from ga_nas.config.run import RunConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.evolution import evaluation_seed
from ga_nas.storage.pareto import hypervolume, non_dominated

Chain = tuple[int, ...]
#: A contender stops when this many asks in a row cost it nothing (every network it proposes it
#: has already trained at that rung): the search space is exhausted for it.
STALE_LIMIT = 500


class BudgetSpent(Exception):
    pass


@dataclass
class Problem:
    config: RunConfig
    layout: GenomeLayout
    context: Any
    max_params: int
    #: (seed, key, chain of epoch caps) -> the record of that training
    trained: dict[tuple[int, str, Chain], dict[str, Any]] = field(default_factory=dict)
    train_clock_s: float = 0.0  # seconds spent training so far (each training once per seed)

    @property
    def full_epochs(self) -> int:
        return int(self.config.training.epochs)

    def chain(self, chain: Chain | None) -> Chain:
        return (self.full_epochs,) if not chain else tuple(int(c) for c in chain)

    def train(self, seed: int, arch: Architecture, chain: Chain | None = None) -> dict[str, Any]:
        """The record of ``arch`` trained through ``chain`` (default: straight to the full epochs)."""
        chain = self.chain(chain)
        slot = (seed, arch.key, chain)
        if slot not in self.trained:
            from ga_nas.fitness.evaluate import evaluate_member

            task = self._task(seed, arch, chain)
            started = time.perf_counter()
            record = evaluate_member(task, self.context).record.to_json()  # plain data, cached as JSON
            record["bench_train_s"] = time.perf_counter() - started
            self.train_clock_s += record["bench_train_s"]
            self.trained[slot] = record
        return self.trained[slot]

    def _task(self, seed: int, arch: Architecture, chain: Chain) -> Any:
        from ga_nas.fitness.evaluate import EvaluationTask

        if any(b <= a for a, b in zip(chain, chain[1:], strict=False)) or chain[-1] > self.full_epochs:
            raise ValueError(f"a chain of epoch caps must rise to at most {self.full_epochs}: {chain}")
        genome = self.layout.encode(arch).to_str()
        base = (arch.key, genome, arch.to_dict(), evaluation_seed(seed, arch.key), 0)
        if len(chain) == 1:  # a straight training; to the full epochs it is the default evaluation
            return EvaluationTask(*base, epochs=None if chain[0] == self.full_epochs else chain[0])
        before = self.train(seed, arch, chain[:-1])
        if before.get("resume") is None:
            raise ValueError(f"{arch.key}: the training through {chain[:-1]} is at full fidelity; it does not continue")
        return EvaluationTask(*base, epochs=chain[-1], resume=before["resume"])

    def is_full(self, record: dict[str, Any]) -> bool:
        """Whether ``record`` is final: at the full fidelity, or a failed or diverged training
        (fitness 0; it is not continued)."""
        return record.get("fidelity") in (None, self.full_epochs) or record["status"] != "ok"

    def load_cache(self, path: Path) -> int:
        """Read a ``--train-cache`` file. Left out: entries without ``epochs_spent`` (older code),
        continued ones and capped ones without a ``resume`` state (code before the exact
        continuation, whose promotions restarted the optimiser)."""
        loaded = 0
        for entry in json.loads(path.read_text()):
            chain = tuple(entry.get("bench_chain") or (self.full_epochs,))
            old = len(chain) > 1 or not self.is_full(entry)
            if entry.get("epochs_spent") is None or (old and "bench_exact" not in entry):
                continue
            self.trained[(int(entry["bench_seed"]), entry["key"], chain)] = entry
            loaded += 1
        return loaded

    def save_cache(self, path: Path) -> None:
        entries = [{**r, "bench_seed": s, "bench_chain": list(c), "bench_exact": True}
                   for (s, _k, c), r in self.trained.items()]
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(entries))
        tmp.replace(path)


def load_problem(config_path: Path, overrides: Sequence[str] = ()) -> Problem:
    import torch

    from ga_nas.fitness.evaluate import EvaluationContext
    from ga_nas.fitness.penalty import FitnessFunction
    from ga_nas.runner.data import load_run_data

    torch.set_num_threads(1)
    config = load_config(config_path, RunConfig, overrides)
    data = load_run_data(config.data, seed=config.seed, config_dir=config_path.parent)
    layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
    context = EvaluationContext(
        data=data.training,
        trainer_config=config.trainer_config(),
        fitness=FitnessFunction.from_config(config.fitness, layout),
    )
    hidden = [h for h in layout.hidden_max if h > 0]
    largest = Architecture(layout.inputs, layout.outputs, hidden, [layout.hidden_activations[0]] * len(hidden))
    return Problem(config, layout, context, largest.n_params)


class Budget:
    """One contender's trainings on one seed, against a budget in trainings and / or epochs.

    Every call after the budget is spent raises :class:`BudgetSpent`; a training already done by
    this contender is returned free.
    """

    def __init__(self, problem: Problem, seed: int, trainings: int | None = None, epochs: int | None = None) -> None:
        if trainings is None and epochs is None:
            raise ValueError("a budget needs trainings or epochs")
        self.problem, self.seed, self.budget, self.budget_epochs = problem, seed, trainings, epochs
        self.records: dict[tuple[str, Chain], dict[str, Any]] = {}  # (key, chain) -> record
        self.full: dict[str, dict[str, Any]] = {}  # key -> its best full-fidelity record
        self.epochs_spent = 0
        self.best_curve: list[float] = []  # best full-fidelity Eq. 4.14 after training 1, 2, ... (0 before one)
        self.hv_curve: list[float] = []  # front hypervolume (full-fidelity networks) after training 1, 2, ...
        self.epoch_curve: list[tuple[int, float]] = []  # (epochs spent, best full-fidelity Eq. 4.14) per training
        self.asked = 0
        self.cache_hits = 0
        self.distinct_by_ask: list[int] = []  # trainings done after each counted request
        self.train_s = 0.0
        self._front: list[tuple[float, float]] = []

    @property
    def spent(self) -> bool:
        return ((self.budget is not None and len(self.records) >= self.budget)
                or (self.budget_epochs is not None and self.epochs_spent >= self.budget_epochs))

    @property
    def best_fitness(self) -> float:
        return self.best_curve[-1] if self.best_curve else 0.0

    def known(self, arch: Architecture, chain: Chain | None = None) -> dict[str, Any] | None:
        return self.records.get((arch.key, self.problem.chain(chain)))

    def evaluate(self, arch: Architecture, chain: Chain | None = None, *, count: bool = True) -> dict[str, Any]:
        """The record of ``arch`` trained through ``chain``: trained now (charged) or this contender's own.

        ``count``: count the request as asked (and as a cache hit if known); the GA counts its
        requests itself (its own cache hands repeated networks their fitness without asking).
        """
        chain = self.problem.chain(chain)
        record = self.records.get((arch.key, chain))
        if count:
            self.asked += 1
            self.cache_hits += record is not None
        if record is not None:
            if count:
                self.distinct_by_ask.append(len(self.records))
            return record
        if self.spent:
            raise BudgetSpent
        if len(chain) > 1 and (arch.key, chain[:-1]) not in self.records:
            raise ValueError(f"{arch.key}: a contender continues only its own trainings ({chain[:-1]} first)")
        record = self.problem.train(self.seed, arch, chain)
        self.records[(arch.key, chain)] = record
        self._charge(arch.key, record)
        if count:
            self.distinct_by_ask.append(len(self.records))
        return record

    def _charge(self, key: str, record: dict[str, Any]) -> None:
        self.epochs_spent += int(record["epochs_spent"])
        self.train_s += record["bench_train_s"]
        best = self.best_fitness
        if self.problem.is_full(record):
            if key not in self.full or float(record["fitness"]) > float(self.full[key]["fitness"]):
                self.full[key] = record
            best = max(best, float(record["fitness"]))
            if record["status"] == "ok":
                points = [*self._front, (float(record["accuracy"]), float(record["n_params"]))]
                self._front = [points[i] for i in non_dominated(points, (1.0, -1.0))]
        self.best_curve.append(best)
        self.hv_curve.append(hypervolume(self._front, self.problem.max_params) if self._front else 0.0)
        self.epoch_curve.append((self.epochs_spent, best))

    def climb(self, arch: Architecture, cap: int) -> dict[str, Any]:
        """``arch`` at ``cap`` epochs the cheapest way this contender can: its own training through
        ``cap`` if it has one, else its full-fidelity record if it has one, else its longest
        training below ``cap`` continued to ``cap``, else a straight training to ``cap``."""
        own = {c: r for (k, c), r in self.records.items() if k == arch.key}
        for chain in own:
            if chain[-1] == cap:
                return self.evaluate(arch, chain)
        if arch.key in self.full:
            return self.evaluate(arch, next(c for c, r in own.items() if r is self.full[arch.key]))
        below = [c for c, r in own.items() if c[-1] < cap and r.get("resume") is not None]
        if below:
            return self.evaluate(arch, max(below, key=lambda c: (c[-1], len(c))) + (cap,))
        return self.evaluate(arch, (cap,))


def rungs(min_epochs: int, eta: int, full: int) -> Chain:
    """The rungs of successive halving: ``min_epochs * eta**i`` below ``full``, then ``full``."""
    if eta < 2 or not 0 < min_epochs <= full:
        raise ValueError(f"successive halving needs eta >= 2 and 0 < min_epochs <= {full}: {min_epochs}, {eta}")
    from ga_nas.config.ga import SuccessiveHalvingFidelity  # the runner's own rungs

    return SuccessiveHalvingFidelity(kind="successive_halving", min_epochs=min_epochs, eta=eta).rungs(full)


def on_grid(curve: list[tuple[int, float]] | list[list[float]], grid: np.ndarray) -> np.ndarray:
    """The best-so-far value at each epoch count of ``grid`` (0 before the first full-fidelity
    network), from a contender's (epochs spent, best) steps."""
    xs = np.array([float(p[0]) for p in curve]) if curve else np.zeros(0)
    ys = np.array([float(p[1]) for p in curve]) if curve else np.zeros(0)
    idx = np.searchsorted(xs, grid, side="right") - 1
    return np.where(idx >= 0, ys[np.clip(idx, 0, None)] if len(ys) else 0.0, 0.0)


def optuna_architecture(trial: Any, layout: GenomeLayout) -> Architecture:
    inputs = tuple(name for name in layout.inputs if trial.suggest_categorical(f"use_{name}", [True, False]))
    hidden: list[int] = []
    activations: list[str] = []
    hidden_choices = list(layout.hidden_activations)
    for i, high in enumerate(layout.hidden_max):
        if high == 0 or (i > 0 and not hidden):
            break
        size = trial.suggest_int(f"hidden{i + 1}", 0, high)
        if size == 0:
            break
        hidden.append(size)
        activations.append(trial.suggest_categorical(f"activation{i + 1}", hidden_choices) if len(hidden_choices) > 1
                           else hidden_choices[0])
    output_choices = list(layout.output_activations)
    output = (trial.suggest_categorical("output_activation", output_choices) if len(output_choices) > 1
              else output_choices[0])
    arch = Architecture(inputs or layout.inputs, layout.outputs, hidden, activations, output)
    # the same network as the genome would give (a check that the two search spaces agree)
    assert problem_key(layout, arch) == arch.key
    return arch


def problem_key(layout: GenomeLayout, arch: Architecture) -> str:
    return layout.decode(layout.encode(arch)).key



# -- the multi-fidelity contenders ---------------------------------------------------------------
@dataclass(frozen=True)
class Fidelity:
    min_epochs: int = 25
    eta: int = 3
    bracket: int = 27  # random_sh: new networks per bracket


def run_optuna_pruned(problem: Problem, budget: Budget, seed: int, pruner_kind: str, fid: Fidelity) -> None:
    """Optuna TPE with a pruner: each trial is trained rung by rung (each rung continued from the
    previous one's weights), ``trial.report(fitness, step=the rung's epochs)`` after each, pruned
    when ``trial.should_prune()``; a trial that reaches the full fidelity is told its fitness."""
    import optuna
    from optuna.trial import TrialState

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    ladder = rungs(fid.min_epochs, fid.eta, problem.full_epochs)
    if pruner_kind == "hyperband":
        pruner = optuna.pruners.HyperbandPruner(min_resource=fid.min_epochs, max_resource=problem.full_epochs,
                                                reduction_factor=fid.eta)
    else:
        pruner = optuna.pruners.SuccessiveHalvingPruner(min_resource=fid.min_epochs, reduction_factor=fid.eta)
    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=seed), pruner=pruner)
    stale = 0
    while not budget.spent and stale < STALE_LIMIT:
        trial = study.ask()
        arch = optuna_architecture(trial, problem.layout)
        before = len(budget.records)
        try:
            for cap in ladder:
                record = budget.climb(arch, cap)
                if problem.is_full(record):
                    study.tell(trial, float(record["fitness"]))
                    break
                trial.report(float(record["fitness"]), step=cap)
                if trial.should_prune():
                    study.tell(trial, state=TrialState.PRUNED)
                    break
        except BudgetSpent:
            return
        stale = stale + 1 if len(budget.records) == before else 0


def dehb_space(layout: GenomeLayout, seed: int) -> Any:
    """The Optuna search space (``search_peers.optuna_architecture``) as a ConfigSpace for DEHB;
    ``hidden2`` is read only when ``hidden1`` > 0 (no conditions: DEHB's vectors are flat)."""
    import ConfigSpace as CS

    cs = CS.ConfigurationSpace(seed=seed)
    for name in layout.inputs:
        cs.add(CS.CategoricalHyperparameter(f"use_{name}", [True, False]))
    for i, high in enumerate(layout.hidden_max):
        if high > 0:
            cs.add(CS.UniformIntegerHyperparameter(f"hidden{i + 1}", 0, high))
            if len(layout.hidden_activations) > 1:
                cs.add(CS.CategoricalHyperparameter(f"activation{i + 1}", list(layout.hidden_activations)))
    if len(layout.output_activations) > 1:
        cs.add(CS.CategoricalHyperparameter("output_activation", list(layout.output_activations)))
    return cs


def dehb_architecture(config: Any, layout: GenomeLayout) -> Architecture:
    values = dict(config)
    inputs = tuple(n for n in layout.inputs if values[f"use_{n}"] in (True, "True"))
    hidden: list[int] = []
    activations: list[str] = []
    for i, high in enumerate(layout.hidden_max):
        size = int(values.get(f"hidden{i + 1}", 0)) if high > 0 else 0
        if size == 0:
            break
        hidden.append(size)
        activations.append(str(values.get(f"activation{i + 1}", layout.hidden_activations[0])))
    output = str(values.get("output_activation", layout.output_activations[0]))
    arch = Architecture(inputs or layout.inputs, layout.outputs, hidden, activations, output)
    return layout.decode(layout.encode(arch))


def run_dehb(problem: Problem, budget: Budget, seed: int, fid: Fidelity) -> None:
    """DEHB (``dehb`` 0.1.2) with epochs as its fidelity (min ``fid.min_epochs``, max the full
    epochs, eta ``fid.eta``), minimising 1 - Eq. 4.14; its fidelity rounded to whole epochs; a
    network it asks for at a higher fidelity than it has trained continues from its weights."""
    from dehb import DEHB

    with tempfile.TemporaryDirectory() as out, warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # dehb 0.1.2 calls ConfigSpace 1.x's old names
        opt = DEHB(cs=dehb_space(problem.layout, seed), f=None, min_fidelity=fid.min_epochs,
                   max_fidelity=problem.full_epochs, eta=fid.eta, n_workers=1, seed=seed, output_path=out,
                   log_level="ERROR", save_freq="end")
        stale = 0
        while not budget.spent and stale < STALE_LIMIT:
            job = opt.ask()
            arch = dehb_architecture(job["config"], problem.layout)
            before = budget.epochs_spent
            try:
                record = budget.climb(arch, min(problem.full_epochs, int(round(job["fidelity"]))))
            except BudgetSpent:
                return
            opt.tell(job, {"fitness": 1.0 - float(record["fitness"]), "cost": float(budget.epochs_spent - before)})
            stale = stale + 1 if budget.epochs_spent == before else 0


def run_random_sh(problem: Problem, budget: Budget, seed: int, fid: Fidelity) -> None:
    """Random genomes, synchronous successive halving in brackets: ``fid.bracket`` new networks at
    the first rung, the best ceil(n / eta) (by their fitness at that rung; a network at full
    fidelity already needs no more training) continue from their weights to the next rung, and so on."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(98,)))
    ladder = rungs(fid.min_epochs, fid.eta, problem.full_epochs)
    stale = 0
    while not budget.spent and stale < STALE_LIMIT:
        before = len(budget.records)
        alive: dict[str, Architecture] = {}
        for _ in range(50 * fid.bracket):
            if len(alive) == fid.bracket:
                break
            arch = problem.layout.decode(problem.layout.random(rng))
            alive.setdefault(arch.key, arch)
        try:
            for i, cap in enumerate(ladder):
                scores = {key: float(budget.climb(arch, cap)["fitness"]) for key, arch in alive.items()}
                if i + 1 < len(ladder):
                    keep = sorted(alive, key=lambda k: (-scores[k], k))[: math.ceil(len(alive) / fid.eta)]
                    alive = {k: alive[k] for k in keep}
        except BudgetSpent:
            return
        stale = stale + 1 if len(budget.records) == before else 0


def run_ga_sh(problem: Problem, budget: Budget, seed: int, fid: Fidelity) -> None:
    """ga-nas's GA evaluated by the runner's own multi-fidelity policy
    (``ga_nas.runner.fidelity.SuccessiveHalving``, ``fitness.fidelity: {kind: successive_halving,
    min_epochs, eta}`` with ``fitness.cache`` on): what ``ga-nas run`` does, its trainings charged
    to the budget (``bench/search_ga_sh.py``)."""
    from search_ga_sh import run_ga_sh as run

    run(problem, budget, seed, fid)
