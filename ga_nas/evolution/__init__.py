"""The genetic algorithm over network architectures (thesis Sec. 4.3.6); the only package importing DEAP.

- :class:`GeneticAlgorithm`: the ask/tell generation loop, with ``state_dict``/``from_state``
  (the state's schema and checks: :mod:`ga_nas.evolution.state`); :class:`Batch` of
  :class:`Member`: what ``ask`` hands out (:mod:`ga_nas.evolution.members`).
- :func:`evolve`: a simple in-process driver; :class:`Callback`: the per-generation hook.
- operators: selection (:class:`Tournament`, :class:`Roulette`, :class:`LinearRanking`),
  crossover (:class:`OnePoint`, :class:`TwoPoint`, :class:`Uniform`), mutation (:class:`BitFlip`).
- terminations: :class:`MaxGenerations`, :class:`FitnessGoal`, :class:`Stagnation`; the runner's
  :class:`EpochBudget` (``ga.stop.max_epochs``).
- seeding: :func:`evaluation_seed`, the per-generation streams, the DEAP ``random`` guard.
"""

from ga_nas.evolution.algorithm import GeneticAlgorithm
from ga_nas.evolution.driver import Callback, EvaluateFn, EvolutionResult, evolve
from ga_nas.evolution.history import GenerationRecord, HallOfFame, HallOfFameEntry, mean_pairwise_hamming
from ga_nas.evolution.members import Batch, Member
from ga_nas.evolution.operators import (
    CROSSOVERS,
    MUTATIONS,
    BitFlip,
    Crossover,
    Mutation,
    OnePoint,
    TwoPoint,
    Uniform,
    crossover_from_config,
    mutation_from_config,
)
from ga_nas.evolution.seeding import Purpose, breeding_rng, deap_random, evaluation_seed, training_seed
from ga_nas.evolution.selection import (
    SELECTIONS,
    LinearRanking,
    Roulette,
    Selection,
    Tournament,
    linear_ranking_probabilities,
    selection_from_config,
)
from ga_nas.evolution.state import STATE_SCHEMA
from ga_nas.evolution.termination import (
    EpochBudget,
    FitnessGoal,
    MaxGenerations,
    Stagnation,
    Termination,
    terminations_from_config,
)

__all__ = [
    "EpochBudget",
    "CROSSOVERS",
    "MUTATIONS",
    "SELECTIONS",
    "STATE_SCHEMA",
    "Batch",
    "BitFlip",
    "Callback",
    "Crossover",
    "EvaluateFn",
    "EvolutionResult",
    "FitnessGoal",
    "GenerationRecord",
    "GeneticAlgorithm",
    "HallOfFame",
    "HallOfFameEntry",
    "LinearRanking",
    "MaxGenerations",
    "Member",
    "Mutation",
    "OnePoint",
    "Purpose",
    "Roulette",
    "Selection",
    "Stagnation",
    "Termination",
    "Tournament",
    "TwoPoint",
    "Uniform",
    "breeding_rng",
    "crossover_from_config",
    "deap_random",
    "evaluation_seed",
    "training_seed",
    "evolve",
    "linear_ranking_probabilities",
    "mean_pairwise_hamming",
    "mutation_from_config",
    "selection_from_config",
    "terminations_from_config",
]
