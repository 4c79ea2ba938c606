"""The trainer registry: kind -> trainer class, the source of :func:`make_trainer`.

A trainer joins with :func:`register_trainer` (a class decorator); its config class, registered
in :mod:`ga_nas.config.training` with ``trainer_config``, must carry the same ``kind``. The config
union, ``TRAINER_KINDS`` and the factory all follow from these two registrations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TypeVar

from ga_nas.config.training import TRAINER_CONFIGS

if TYPE_CHECKING:
    from ga_nas.training.base import BatchedTrainer

#: kind -> trainer class of every registered trainer.
TRAINERS: dict[str, type[BatchedTrainer]] = {}

_T = TypeVar("_T", bound="type[BatchedTrainer]")


def register_trainer(cls: _T) -> _T:
    """Register ``cls`` under ``cls.name``; its ``config_class`` must be the config class
    registered for that kind. Returns ``cls`` (usable as a decorator)."""
    kind = getattr(cls, "name", None)
    config_class = getattr(cls, "config_class", None)
    if not isinstance(kind, str) or config_class is None:
        raise TypeError(f"register_trainer: {cls!r} needs class attributes name and config_class")
    if TRAINER_CONFIGS.get(kind) is not config_class:
        raise ValueError(
            f"register_trainer: {cls.__name__}.config_class {config_class.__name__} is not the config registered "
            f"for kind {kind!r} (register it with ga_nas.config.training.trainer_config)"
        )
    if TRAINERS.get(kind, cls) is not cls:
        raise ValueError(f"register_trainer: kind {kind!r} is already registered by {TRAINERS[kind].__name__}")
    TRAINERS[kind] = cls
    return cls


def unregister_trainer(kind: str) -> None:
    """Remove a trainer and its config class (for tests that register a trainer of their own)."""
    TRAINERS.pop(kind, None)
    TRAINER_CONFIGS.pop(kind, None)


__all__ = ["TRAINERS", "register_trainer", "unregister_trainer"]
