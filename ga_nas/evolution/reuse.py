"""Whether a network's fitness, once told, stays its fitness: the GA's side of the evaluation
policy (the runner's side decides what to train: :mod:`ga_nas.runner.policies`).

- :class:`ByKey` (``fitness.cache: true``, the default): fitness belongs to the network, not
  the bitstring; a member whose canonical key was evaluated before carries that fitness, the
  elites keep theirs, and only new keys are pending.
- :class:`EveryMember` (``fitness.cache: false``; thesis Sec. 4.3.6, "each network in the
  population of each generation has to be trained"): every member of every generation, elites
  included, is pending, and each telling is the member's new fitness.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import ClassVar

from ga_nas.evolution.members import Member


class FitnessReuse(ABC):
    """See the module docstring."""

    #: The GA state's ``cache`` entry.
    cache: ClassVar[bool]

    @abstractmethod
    def carried(self, key: str, evaluated: Mapping[str, float]) -> float | None:
        """The fitness a newly bred member of network ``key`` carries (``None``: pending)."""

    @abstractmethod
    def elite(self, member: Member) -> float | None:
        """The fitness an elite copy of ``member`` carries into the next generation."""

    @abstractmethod
    def check_told(self, key: str, fitness: float, evaluated: Mapping[str, float]) -> None:
        """Refuse (``ValueError``) a fitness told for ``key`` that this policy does not allow."""


class ByKey(FitnessReuse):
    cache: ClassVar[bool] = True

    def carried(self, key: str, evaluated: Mapping[str, float]) -> float | None:
        return evaluated.get(key)

    def elite(self, member: Member) -> float | None:
        return member.fitness

    def check_told(self, key: str, fitness: float, evaluated: Mapping[str, float]) -> None:
        known = evaluated.get(key)
        if known is not None and fitness != known:
            raise ValueError(
                f"tell(): {key!r} already has fitness {known!r} in this run, got {fitness!r} "
                "(a network's fitness is fixed by its evaluation seed)"
            )

    def __repr__(self) -> str:
        return "ByKey()"


class EveryMember(FitnessReuse):
    cache: ClassVar[bool] = False

    def carried(self, key: str, evaluated: Mapping[str, float]) -> float | None:
        return None

    def elite(self, member: Member) -> float | None:
        return None

    def check_told(self, key: str, fitness: float, evaluated: Mapping[str, float]) -> None:
        return None

    def __repr__(self) -> str:
        return "EveryMember()"


def reuse_from(cache: bool) -> FitnessReuse:
    """:class:`ByKey` for ``fitness.cache: true``, :class:`EveryMember` otherwise."""
    return ByKey() if cache else EveryMember()


__all__ = ["ByKey", "EveryMember", "FitnessReuse", "reuse_from"]
