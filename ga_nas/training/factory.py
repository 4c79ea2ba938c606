"""``make_trainer(config)``: the trainer of a ``training`` configuration (from the registry)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ga_nas.config.training import LMConfig, TrainerSettings, parse_training_config
from ga_nas.training.base import BatchedTrainer
from ga_nas.training.registry import TRAINERS


def make_trainer(config: TrainerSettings | Mapping[str, Any] | None = None) -> BatchedTrainer:
    """The trainer for ``config`` (a validated config, or a mapping with ``kind``; ``None``: LM defaults)."""
    import ga_nas.training.adam  # noqa: F401 - the built-in trainers register themselves on import
    import ga_nas.training.lm  # noqa: F401

    if config is None:
        config = LMConfig()
    elif isinstance(config, Mapping):
        config = parse_training_config(dict(config))
    trainer = TRAINERS.get(getattr(config, "kind", None))  # type: ignore[arg-type]
    if trainer is None or not isinstance(config, trainer.config_class):
        raise TypeError(
            f"make_trainer: expected the config of a registered trainer ({', '.join(TRAINERS)}), "
            f"got {type(config).__name__}"
        )
    return trainer(config)
