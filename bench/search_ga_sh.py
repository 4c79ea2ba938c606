"""ga-nas's GA with its multi-fidelity policy as a contender of ``bench/search_peers.py``: the
runner's own :class:`~ga_nas.runner.fidelity.SuccessiveHalving` policy and the GA's
``tell(fitness, accuracy, fidelities)``, training through the benchmark's budget (each rung's
training charged its epochs, shared with the other contenders through the trainings cache)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any


class _Silent:
    def __getattr__(self, name: str) -> Any:
        return lambda *a, **k: None


class _BudgetTrainer:
    """The policy's :class:`~ga_nas.runner.policies.Trainer` on the benchmark's budget: a task
    capped at ``c`` epochs is the training through the rungs up to ``c``."""

    def __init__(self, policy: Any, done: Any, budget: Any, ladder: tuple[int, ...]) -> None:
        self.policy, self.done, self.budget, self.ladder = policy, done, budget, ladder

    def train(self, tasks: Any, *, trainings: bool) -> bool:
        from ga_nas.encoding import Architecture
        from ga_nas.storage.records import EvaluationRecord

        for tid, task in tasks.items():
            arch = Architecture.from_dict(task.architecture)
            chain = tuple(c for c in self.ladder if c <= int(task.epochs))
            doc = self.budget.evaluate(arch, chain, count=False)  # raises BudgetSpent when spent
            record = replace(EvaluationRecord.from_json(doc), training=tid, generation=task.generation)
            self.policy.keep(record, self.done)
        return True


def run_ga_sh(problem: Any, budget: Any, seed: int, fid: Any, *, multiobjective: bool = False) -> None:
    """The GA of the problem's config (``ga`` section, generations unbounded) evaluated by
    successive halving with ``fid.min_epochs`` and ``fid.eta``, until the budget is spent."""
    from search_budget import BudgetSpent, rungs

    from ga_nas.evolution import GeneticAlgorithm
    from ga_nas.runner.fidelity import SuccessiveHalving, by_fitness, by_nsga2
    from ga_nas.runner.policies import Evaluations

    ga_config = problem.config.ga.model_copy(update={"generations": 100_000})
    if multiobjective:
        doc = ga_config.model_dump(mode="json")
        doc["selection"] = {"kind": "nsga2"}
        ga_config = type(ga_config).model_validate(doc)
    ladder = rungs(fid.min_epochs, fid.eta, problem.full_epochs)
    ranking = by_nsga2(tuple(ga_config.objectives)) if multiobjective else by_fitness
    policy = SuccessiveHalving(seed, ladder, fid.eta, cache=True, ranking=ranking)
    ga = GeneticAlgorithm(problem.layout, ga_config, seed=seed, reuse=policy.reuse)
    done = Evaluations()
    trainer = _BudgetTrainer(policy, done, budget, ladder)
    while not budget.spent:
        batch = ga.ask()
        requested = sum(m.origin != "elite" for m in batch.members)
        budget.asked += requested
        budget.cache_hits += requested - len(batch.pending_keys)
        try:
            scores = policy.evaluate(batch, done, trainer, progress=_Silent(), n_generations=ga_config.generations)
        except BudgetSpent:
            return
        assert scores is not None
        ga.tell(*scores)
