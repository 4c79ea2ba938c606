"""The penalised fitness of thesis Eq. 4.14 (Eq. 5.12 in Sec. 5.4.5)::

    F = acc * (1 + INI  * (1 - in  / in_max)
                 + HNI1 * (1 - hn1 / hn1_max)
                 + HNI2 * (1 - hn2 / hn2_max))

``acc`` is the validation accuracy (:mod:`ga_nas.fitness.accuracy`), ``in`` the number of inputs
the network uses, ``hn1``/``hn2`` its hidden node counts (0 for an absent layer: a network
without hidden layers has ``hn1 = hn2 = 0``), and the ``max`` values the largest counts the
search space allows (``in_max`` = number of candidate inputs, ``hn_max`` = the layout's node
maximum). The influence factors INI, HNI1, HNI2 (>= 0, usually << 1) reward small networks.

**A maximum of 0** (a layer the search space never has, or no candidate to leave out) makes
``hn / hn_max`` a 0/0. Its term is defined as 0: where the GA has no choice, no member earns a
bonus, so the fitness is what it would be with that factor set to 0. (Any constant would leave
the ranking unchanged; 0 also keeps the fitness scale independent of factors that cannot act.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

from ga_nas.encoding import Architecture
from ga_nas.fitness.accuracy import ACCURACY_MEASURES, accuracy, nrmse

if TYPE_CHECKING:  # pragma: no cover
    from ga_nas.config.ga import FitnessConfig
    from ga_nas.encoding import GenomeLayout


@dataclass(frozen=True)
class ComplexityLimits:
    """The ``max`` values of Eq. 4.14: candidate inputs and the node maximum of each hidden layer."""

    in_max: int
    hidden_max: tuple[int, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "hidden_max", tuple(int(h) for h in self.hidden_max))
        if self.in_max < 1 or any(h < 0 for h in self.hidden_max):
            raise ValueError(f"limits must be in_max >= 1 and hidden_max >= 0, got {self}")

    @classmethod
    def from_layout(cls, layout: GenomeLayout) -> ComplexityLimits:
        return cls(in_max=len(layout.inputs), hidden_max=layout.hidden_max)


@dataclass(frozen=True)
class PenaltyFactors:
    """The influence factors of Eq. 4.14: ``input`` = INI, ``hidden`` = (HNI1, HNI2, ...)."""

    input: float = 0.0
    hidden: tuple[float, ...] = (0.05, 0.1)

    def __post_init__(self) -> None:
        object.__setattr__(self, "hidden", tuple(float(h) for h in self.hidden))
        if not all(f >= 0 for f in (self.input, *self.hidden)):  # also refuses NaN
            raise ValueError(f"influence factors must be >= 0, got {self}")

    @classmethod
    def from_config(cls, config: FitnessConfig) -> PenaltyFactors:
        return cls(input=config.INI, hidden=(config.HNI1, config.HNI2))


def _term(factor: float, count: int, maximum: int) -> float:
    if maximum == 0:
        return 0.0  # 0/0: no choice, no bonus (module docstring)
    return factor * (1.0 - count / maximum)


def complexity_bonus(architecture: Architecture, limits: ComplexityLimits, factors: PenaltyFactors) -> float:
    """The bracket of Eq. 4.14 minus one: ``INI (1 - in/in_max) + sum_i HNI_i (1 - hn_i/hn_i_max)``.

    Raises ``ValueError`` when the architecture exceeds a limit or has more hidden layers than
    there are factors (the bonus would turn into a penalty without anyone asking for one).
    """
    n_layers = len(limits.hidden_max)
    if len(factors.hidden) != n_layers:
        raise ValueError(f"{len(factors.hidden)} hidden influence factors for {n_layers} hidden layer limits")
    if len(architecture.hidden) > n_layers:
        raise ValueError(f"{architecture.describe()}: more hidden layers than the limits {limits.hidden_max}")
    counts = (*architecture.hidden, *([0] * (n_layers - len(architecture.hidden))))
    n_in = len(architecture.inputs)
    if n_in > limits.in_max or any(c > m for c, m in zip(counts, limits.hidden_max, strict=True)):
        raise ValueError(f"{architecture.describe()} exceeds the limits {limits}")
    bonus = _term(factors.input, n_in, limits.in_max)
    for factor, count, maximum in zip(factors.hidden, counts, limits.hidden_max, strict=True):
        bonus += _term(factor, count, maximum)
    return bonus


def penalised_fitness(
    acc: float, architecture: Architecture, limits: ComplexityLimits, factors: PenaltyFactors
) -> float:
    """Eq. 4.14: ``acc * (1 + complexity_bonus(...))``."""
    return float(acc) * (1.0 + complexity_bonus(architecture, limits, factors))


@dataclass(frozen=True)
class FitnessScore:
    """A member's fitness with its parts: ``fitness = accuracy * (1 + bonus)``.

    ``nrmse`` is per output, on the validation set; test-set figures are not part of a score.
    """

    fitness: float
    accuracy: float
    bonus: float
    nrmse: tuple[float, ...]

    def to_dict(self) -> dict[str, float | list[float | None]]:
        """JSON-ready; a diverged output's infinite NRMSE becomes ``None`` (JSON has no inf)."""
        return {
            "fitness": self.fitness,
            "accuracy": self.accuracy,
            "bonus": self.bonus,
            "nrmse": [v if math.isfinite(v) else None for v in self.nrmse],
        }


class FitnessFunction:
    """Validation result -> fitness, for one search space and one ``fitness`` config section.

    ``FitnessFunction(measure, limits, factors)``, or ``FitnessFunction.from_config(config,
    layout)``; then ``score(architecture, validation_rmse, validation_target_std)``. It takes
    validation figures only, by design: selection must never see the test set.
    """

    def __init__(self, measure: str, limits: ComplexityLimits, factors: PenaltyFactors) -> None:
        if measure not in ACCURACY_MEASURES:
            raise ValueError(f"unknown accuracy measure {measure!r}; allowed: {', '.join(ACCURACY_MEASURES)}")
        if len(factors.hidden) < len(limits.hidden_max):
            raise ValueError(
                f"{len(factors.hidden)} hidden influence factors for {len(limits.hidden_max)} layers"
            )
        self.measure = measure
        self.limits = limits
        # A layout with fewer hidden layers than factors: the extra factors have nothing to act on.
        self.factors = PenaltyFactors(factors.input, factors.hidden[: len(limits.hidden_max)])

    @classmethod
    def from_config(cls, config: FitnessConfig, layout: GenomeLayout) -> FitnessFunction:
        return cls(config.accuracy, ComplexityLimits.from_layout(layout), PenaltyFactors.from_config(config))

    def score(
        self, architecture: Architecture, validation_rmse: ArrayLike, validation_target_std: ArrayLike
    ) -> FitnessScore:
        """Score a trained network from its per-output validation RMSE and target std (ddof=0)."""
        acc = accuracy(self.measure, validation_rmse, validation_target_std)
        bonus = complexity_bonus(architecture, self.limits, self.factors)
        return FitnessScore(
            fitness=acc * (1.0 + bonus),
            accuracy=acc,
            bonus=bonus,
            nrmse=tuple(float(v) for v in nrmse(validation_rmse, validation_target_std)),
        )

    def __call__(
        self, architecture: Architecture, validation_rmse: ArrayLike, validation_target_std: ArrayLike
    ) -> float:
        return self.score(architecture, validation_rmse, validation_target_std).fitness


def fitness_from_validation(
    config: FitnessConfig,
    layout: GenomeLayout,
    architecture: Architecture,
    validation_rmse: Sequence[float] | ArrayLike,
    validation_target_std: Sequence[float] | ArrayLike,
) -> FitnessScore:
    """One-call form of :class:`FitnessFunction` (``config`` is the ``fitness`` section)."""
    return FitnessFunction.from_config(config, layout).score(
        architecture, validation_rmse, validation_target_std
    )
