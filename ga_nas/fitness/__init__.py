"""Fitness of a network architecture: validation accuracy measures and Eq. 4.14.

This ``__init__`` imports only the pure parts (numpy, no torch): the accuracy measures and the
penalised fitness. Evaluating a member (training it, then scoring it) needs torch and lives in
its own module, imported explicitly by the workers that train.
"""

from ga_nas.fitness.accuracy import (
    ACCURACY_MEASURES,
    accuracy,
    inverse_mse,
    inverse_nrmse,
    nrmse,
    r2,
)
from ga_nas.fitness.penalty import (
    ComplexityLimits,
    FitnessFunction,
    FitnessScore,
    PenaltyFactors,
    complexity_bonus,
    fitness_from_validation,
    penalised_fitness,
)

__all__ = [
    "ACCURACY_MEASURES",
    "ComplexityLimits",
    "FitnessFunction",
    "FitnessScore",
    "PenaltyFactors",
    "accuracy",
    "complexity_bonus",
    "fitness_from_validation",
    "inverse_mse",
    "inverse_nrmse",
    "nrmse",
    "penalised_fitness",
    "r2",
]
