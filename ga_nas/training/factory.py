"""``make_trainer(config)``: the trainer of a ``training`` configuration."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ga_nas.config.training import AdamConfig, LMConfig, parse_training_config
from ga_nas.training.base import BatchedTrainer


def make_trainer(config: LMConfig | AdamConfig | Mapping[str, Any] | None = None) -> BatchedTrainer:
    """The trainer for ``config`` (a validated config, or a mapping with ``kind``; ``None``: LM defaults)."""
    from ga_nas.training.adam import AdamTrainer
    from ga_nas.training.lm import LMTrainer

    if config is None:
        config = LMConfig()
    elif isinstance(config, Mapping):
        config = parse_training_config(dict(config))
    if isinstance(config, LMConfig):
        return LMTrainer(config)
    if isinstance(config, AdamConfig):
        return AdamTrainer(config)
    raise TypeError(f"make_trainer: expected an LMConfig or AdamConfig, got {type(config).__name__}")
