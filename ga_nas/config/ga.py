"""Configuration of the architecture search: the ``encoding``, ``fitness`` and ``ga`` sections.

The schema is a contract with the run files (keys may be added, never renamed)::

    encoding: {select_inputs: true, hidden1: {max: 16}, hidden2: {max: 8},
               activations: {hidden: [linear, logistic, tanh], output: [linear, logistic, tanh]}}
    fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1, cache: true, fidelity: {kind: full}}
    ga: {population: 20, generations: 20, selection: {kind: tournament, size: 3}, elitism: 1,
         hall_of_fame: 10, crossover: {kind: one_point, prob: 0.8}, mutation: {bit_prob: 0.05},
         immigrants: 0.1, stop: {fitness_goal: null, stagnation: null, max_epochs: null}}

The defaults are the first GA run of thesis Sec. 5.4.5 (population 20, 20 generations, at most
16 and 8 hidden nodes, INI = 0, HNI1 = 0.05, HNI2 = 0.1). The candidate inputs and outputs come
from the ``data`` section; :class:`ga_nas.encoding.GenomeLayout` combines them with this one.

Every bound sits on its field, or in a validator of the field it constrains, so that a bad value
is reported under its own key (``ga.elitism: ...``) by :func:`ga_nas.config.load_config`.

This module is part of a leaf package and imports nothing of ga_nas: the activation names are
repeated here as a ``Literal`` (a test keeps them equal to ``ga_nas.encoding.ACTIVATIONS``).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, ValidationInfo, field_validator

from ga_nas.config.base import StrictModel

#: The activation functions a layer may choose from (thesis Eqs. 4.6-4.8).
ActivationName = Literal["linear", "logistic", "tanh"]

#: The validation-accuracy measures that can enter Eq. 4.14 (see ``ga_nas.fitness.accuracy``).
AccuracyMeasure = Literal["inverse_nrmse", "inverse_mse", "r2"]

_FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
_Probability = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)]


# --------------------------------------------------------------------------------------------
# encoding
# --------------------------------------------------------------------------------------------


class HiddenLayerRange(StrictModel):
    """The node counts a hidden layer may take: ``min`` .. ``max`` inclusive.

    A count of 0 means the layer is absent (for the first hidden layer: no hidden layer at all;
    for the second: a single hidden layer). ``min: 1`` therefore makes the layer mandatory, and
    ``max: 0`` rules it out (it then takes no bits in the genome).
    """

    min: int = Field(0, ge=0, description="smallest node count; 0 allows the layer to be absent")
    max: int = Field(ge=0, description="largest node count (inclusive)")

    @field_validator("max")
    @classmethod
    def _max_not_below_min(cls, value: int, info: ValidationInfo) -> int:
        low = info.data.get("min")
        if low is not None and value < low:
            raise ValueError(f"must be >= min ({low})")
        return value


def _unique_activations(value: list[str]) -> list[str]:
    repeated = sorted({name for name in value if value.count(name) > 1})
    if repeated:
        # A repeat would give that activation extra genome codes (more than twice as many as
        # another), so the search would be biased without saying so.
        raise ValueError(f"each activation may be listed once; repeated: {', '.join(repeated)}")
    return value


_ActivationList = Annotated[list[ActivationName], Field(min_length=1), AfterValidator(_unique_activations)]


class ActivationChoices(StrictModel):
    """The activations the GA may choose from: one list for every hidden layer, one for the output.

    A single choice takes no bits in the genome (thesis Sec. 5.4.5, second run: ``hidden: [tanh],
    output: [linear]``).
    """

    hidden: _ActivationList = Field(
        default_factory=lambda: ["linear", "logistic", "tanh"],
        description="activations a hidden layer may take",
    )
    output: _ActivationList = Field(
        default_factory=lambda: ["linear", "logistic", "tanh"],
        description="activations the output layer may take",
    )


class EncodingConfig(StrictModel):
    """What the genome encodes (thesis Table 4.2): input selection, hidden sizes, activations.

    With ``hidden1.max: 0`` the networks have no hidden layer and ``hidden2`` is moot: the genome
    then gives it no bits, whatever its range says.
    """

    select_inputs: bool = Field(True, description="one bit per candidate input; false: use them all")
    code: Literal["binary", "gray"] = Field(
        "binary",
        description="how a field's bits read as a number: plain binary (thesis Table 4.2) or "
        "reflected Gray code (neighbouring values differ in one bit)",
    )
    activation_codes: Literal["spread", "equal"] = Field(
        "spread",
        description="what the surplus codes of an activation field mean when the number of choices is not a "
        "power of two: spread (thesis Table 4.2: every bitstring decodes, the first listed of three "
        "activations gets two of the four codes) or equal (each activation the same share of the genome "
        "space: surplus codes are left out of it and the GA keeps its genomes inside; docs/study.md)",
    )
    hidden1: HiddenLayerRange = Field(default_factory=lambda: HiddenLayerRange(max=16))
    hidden2: HiddenLayerRange = Field(default_factory=lambda: HiddenLayerRange(max=8))
    activations: ActivationChoices = Field(default_factory=ActivationChoices)


# --------------------------------------------------------------------------------------------
# fitness
# --------------------------------------------------------------------------------------------


class FullFidelity(StrictModel):
    """Every member trained to the full ``training.epochs`` (the thesis's evaluation, the default)."""

    kind: Literal["full"] = "full"


class SuccessiveHalvingFidelity(StrictModel):
    """Multi-fidelity evaluation by synchronous successive halving within each generation:
    the generation's new trainings run ``min_epochs`` epochs (rung 0); the best ``ceil(n / eta)``
    of a rung's ``n`` continue their trainings to ``min_epochs * eta**r`` epochs (the last rung
    is ``training.epochs``). A member's fitness is taken at the fidelity it reached, and members
    are compared at equal fidelity first (``docs/multi_fidelity.md``)."""

    kind: Literal["successive_halving"]
    min_epochs: int = Field(ge=1, description="epochs of rung 0 (at most training.epochs)")
    eta: int = Field(3, ge=2, description="reduction factor: a rung keeps the best 1/eta and multiplies the epochs by eta")

    def rungs(self, full_epochs: int) -> tuple[int, ...]:
        """The rungs' epoch caps, counted from the start of a training: ``min_epochs * eta**r``
        below ``full_epochs``, then ``full_epochs``."""
        caps, cap = [], self.min_epochs
        while cap < full_epochs:
            caps.append(cap)
            cap *= self.eta
        return (*caps, full_epochs)


Fidelity = Annotated[FullFidelity | SuccessiveHalvingFidelity, Field(discriminator="kind")]


class FitnessConfig(StrictModel):
    """Eq. 4.14: ``F = acc (1 + INI (1 - in/in_max) + HNI1 (1 - hn1/hn1_max) + HNI2 (1 - hn2/hn2_max))``."""

    accuracy: AccuracyMeasure = Field(
        "inverse_nrmse", description="validation accuracy measure: inverse_nrmse | inverse_mse | r2"
    )
    INI: float = Field(0.0, ge=0.0, allow_inf_nan=False, description="input node influence factor")
    HNI1: float = Field(0.05, ge=0.0, allow_inf_nan=False, description="hidden node influence, layer 1")
    HNI2: float = Field(0.1, ge=0.0, allow_inf_nan=False, description="hidden node influence, layer 2")
    cache: bool = Field(
        True,
        description="true: a network is trained once per run and keeps that fitness; false (thesis "
        "Sec. 4.3.6): every member of every generation is trained anew, seeded by (seed, key, generation)",
    )
    fidelity: Fidelity = Field(
        default_factory=FullFidelity,
        description="how long a member is trained before it is scored: {kind: full} (the thesis) or "
        "{kind: successive_halving, min_epochs, eta} (short trainings first, the best continue)",
    )


# --------------------------------------------------------------------------------------------
# ga
# --------------------------------------------------------------------------------------------


class TournamentSelection(StrictModel):
    """The best of ``size`` members drawn at random (with replacement); ``size: 1`` is random choice."""

    kind: Literal["tournament"] = "tournament"
    size: int = Field(3, ge=1, description="members drawn per tournament")


class RouletteSelection(StrictModel):
    """Fitness-proportionate selection (the thesis' "biased roulette wheel"); needs fitness >= 0."""

    kind: Literal["roulette"]


class RankSelection(StrictModel):
    """Linear ranking (Baker 1985): the best gets ``pressure`` times, the worst ``2 - pressure`` times
    the average selection probability."""

    kind: Literal["rank"]
    pressure: float = Field(
        1.5, ge=1.0, le=2.0, allow_inf_nan=False,
        description="selection pressure: expected copies of the best member (2 - pressure for the worst)",
    )


class Nsga2Selection(StrictModel):
    """Multi-objective search (Deb et al. 2002, DEAP's ``selNSGA2``) over ``ga.objectives``.

    The parents of each generation are the ``population`` best of the previous parents and the
    last generation together, by non-domination rank and then crowding distance; they are drawn
    for breeding by binary tournaments on the same order. Elites are the first of that order.
    """

    kind: Literal["nsga2"]


Selection = Annotated[
    TournamentSelection | RouletteSelection | RankSelection | Nsga2Selection, Field(discriminator="kind")
]

#: What multi-objective search may optimise: ``accuracy`` (Eq. 4.14's validation accuracy, maximised),
#: ``n_params`` (weights and biases) and ``n_inputs`` (input signals used), both minimised.
ObjectiveName = Literal["accuracy", "n_params", "n_inputs"]
#: ``ga.objectives`` when a config does not say.
DEFAULT_OBJECTIVES = ("accuracy", "n_params")


def _valid_objectives(value: list[str]) -> list[str]:
    repeated = sorted({name for name in value if value.count(name) > 1})
    if repeated:
        raise ValueError(f"each objective may be listed once; repeated: {', '.join(repeated)}")
    if "accuracy" not in value:
        raise ValueError(f"must include accuracy (got {value}); allowed: accuracy, n_params, n_inputs")
    return value


class OnePointCrossover(StrictModel):
    """Swap the tails after one random cut point (thesis Fig. 4.10)."""

    kind: Literal["one_point"] = "one_point"
    prob: _Probability = Field(0.8, description="probability that a pair of parents is crossed")


class TwoPointCrossover(StrictModel):
    """Swap the segment between two random cut points."""

    kind: Literal["two_point"]
    prob: _Probability = Field(0.8, description="probability that a pair of parents is crossed")


class UniformCrossover(StrictModel):
    """Swap every bit independently with probability ``swap_prob``."""

    kind: Literal["uniform"]
    prob: _Probability = Field(0.8, description="probability that a pair of parents is crossed")
    swap_prob: _Probability = Field(0.5, description="probability that one bit is swapped")


Crossover = Annotated[OnePointCrossover | TwoPointCrossover | UniformCrossover, Field(discriminator="kind")]


class MutationConfig(StrictModel):
    """Bit-flip mutation: every bit of every offspring flips with probability ``bit_prob``."""

    bit_prob: _Probability = Field(0.05, description="probability that one bit of an offspring flips")


class StopConfig(StrictModel):
    """Stopping criteria besides the generation count; ``null`` switches one off."""

    fitness_goal: _FiniteFloat | None = Field(
        None, description="stop once the best fitness of a generation reaches this value"
    )
    stagnation: int | None = Field(
        None, ge=1, description="stop after this many generations without improvement of the best"
    )
    max_epochs: int | None = Field(
        None, ge=1, description="stop at the end of the first generation at which the epochs trained in the run "
        "(every training's restarts together) reach this budget",
    )


def immigrant_count(fraction: float, population: int) -> int:
    """Fresh random members per generation: ``fraction * population`` rounded down.

    The small tolerance keeps products such as ``0.57 * 100 = 56.999...`` at their intended value.
    """
    return math.floor(fraction * population + 1e-9)


class GaConfig(StrictModel):
    """The genetic algorithm (thesis Sec. 4.3.6): population, selection, variation, stopping.

    One generation of ``population`` members is made of the ``elitism`` best distinct members of
    the previous one (copied unchanged), ``immigrant_count(immigrants, population)`` fresh random
    members, and offspring bred by selection, crossover and mutation for the rest. ``generations``
    counts every evaluated population, the random initial one included.
    """

    population: int = Field(20, ge=2, description="members per generation")
    generations: int = Field(20, ge=1, description="generations evaluated, the random initial one included")
    selection: Selection = Field(default_factory=TournamentSelection)
    elitism: int = Field(1, ge=0, description="best members copied unchanged into the next generation")
    hall_of_fame: int = Field(10, ge=1, description="distinct best networks kept over the whole run")
    crossover: Crossover = Field(default_factory=OnePointCrossover)
    mutation: MutationConfig = Field(default_factory=MutationConfig)
    immigrants: _Probability = Field(
        0.1, description="fraction of each new generation made of fresh random members"
    )
    stop: StopConfig = Field(default_factory=StopConfig)
    objectives: Annotated[list[ObjectiveName], Field(min_length=2), AfterValidator(_valid_objectives)] = Field(
        default_factory=lambda: list(DEFAULT_OBJECTIVES),
        description="objectives of selection kind nsga2 and of the run's Pareto front (pareto.csv)",
    )

    @property
    def multiobjective(self) -> bool:
        return isinstance(self.selection, Nsga2Selection)

    @field_validator("elitism")
    @classmethod
    def _elitism_below_population(cls, value: int, info: ValidationInfo) -> int:
        population = info.data.get("population")
        if population is not None and value >= population:
            raise ValueError(f"must be smaller than ga.population ({population})")
        return value

    @field_validator("immigrants")
    @classmethod
    def _room_for_immigrants(cls, value: float, info: ValidationInfo) -> float:
        population = info.data.get("population")
        elitism = info.data.get("elitism")
        if population is not None and elitism is not None:
            count = immigrant_count(value, population)
            if elitism + count > population:
                raise ValueError(
                    f"{count} immigrants and {elitism} elites do not fit into a population of {population}"
                )
        return value

    @property
    def n_immigrants(self) -> int:
        return immigrant_count(self.immigrants, self.population)

    @property
    def n_offspring(self) -> int:
        """Members bred by selection and variation in every generation after the first."""
        return self.population - self.elitism - self.n_immigrants


__all__ = [
    "AccuracyMeasure",
    "ActivationChoices",
    "ActivationName",
    "Crossover",
    "EncodingConfig",
    "FitnessConfig",
    "GaConfig",
    "HiddenLayerRange",
    "MutationConfig",
    "Nsga2Selection",
    "ObjectiveName",
    "OnePointCrossover",
    "RankSelection",
    "RouletteSelection",
    "Selection",
    "StopConfig",
    "TournamentSelection",
    "TwoPointCrossover",
    "UniformCrossover",
    "immigrant_count",
]
