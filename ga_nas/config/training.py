"""Configuration of the trainers: one model per trainer, a discriminated union on ``kind``.

```yaml
training:
  kind: lm            # or adam
  epochs: 1000
  restarts: 5
```

The settings every trainer shares (epochs, restarts, device, dtype, scaling, initialisation,
goal, time limit) sit in :class:`TrainerSettings`; the Levenberg-Marquardt damping factors
live only in :class:`LMConfig`, Adam's step settings only in :class:`AdamConfig`.

Each trainer's config class joins the registry with :func:`trainer_config`; the ``kind`` union
(:data:`TrainingConfig`), :data:`TRAINER_KINDS` and :func:`parse_training_config` are derived
from it, and the trainer of a kind is found in ``ga_nas.training.registry``. A new trainer is
one module in ``ga_nas/training/`` plus its config class here.
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal, TypeVar, Union, get_args

from pydantic import Field, create_model, field_validator, model_validator

from ga_nas.config.base import StrictModel
from ga_nas.config.loading import validate

_DEVICE = re.compile(r"^(cpu|cuda(:\d+)?)$")

#: kind -> config class of every registered trainer, in registration order (``lm`` first: the default).
TRAINER_CONFIGS: dict[str, type[TrainerSettings]] = {}

_C = TypeVar("_C", bound="type[TrainerSettings]")


def trainer_config(cls: _C) -> _C:
    """Register a trainer's config class (a :class:`TrainerSettings` with a ``kind: Literal[...]``
    field and a default for it) under its kind; returns the class (usable as a decorator)."""
    field = cls.model_fields.get("kind")
    kinds = get_args(field.annotation) if field is not None else ()
    if not (isinstance(cls, type) and issubclass(cls, TrainerSettings)) or len(kinds) != 1 or field.default != kinds[0]:
        raise TypeError(f"trainer_config: {cls!r} needs a field kind: Literal['name'] = 'name' on a TrainerSettings")
    kind = kinds[0]
    if TRAINER_CONFIGS.get(kind, cls) is not cls:
        raise ValueError(f"trainer_config: kind {kind!r} is already registered by {TRAINER_CONFIGS[kind].__name__}")
    TRAINER_CONFIGS[kind] = cls
    return cls


def trainer_kinds() -> tuple[str, ...]:
    """The kinds registered now (those of :data:`TRAINER_KINDS` plus any registered later)."""
    return tuple(TRAINER_CONFIGS)


class TrainerSettings(StrictModel):
    """Settings shared by every trainer."""

    epochs: int = Field(1000, ge=1, description="maximum number of epochs (full passes over the training split)")
    restarts: int = Field(1, ge=1, le=1000, description="seeded random initialisations; the best on validation is kept")
    device: str = Field("cpu", description="torch device: cpu, cuda or cuda:N (nothing requires a GPU)")
    dtype: Literal["float64", "float32"] = Field("float64", description="floating-point type of training")
    scaling: Literal["minmax", "standard"] = Field(
        "minmax", description="input/output scaling: min-max to [-1, 1] (mapminmax) or standardisation"
    )
    init: Literal["nguyen_widrow", "uniform"] = Field(
        "nguyen_widrow",
        description="initial weights: Nguyen-Widrow for sigmoid layers (MATLAB initnw) or small uniform everywhere",
    )
    goal: float = Field(0.0, ge=0.0, description="stop when the training MSE (scaled outputs) is at or below this")
    max_time_s: float | None = Field(
        None, gt=0.0, description="wall-clock limit of one training call [s]; none by default (breaks bitwise repeatability)"
    )
    chunk_rows: int | None = Field(
        None, ge=1, description="samples per chunk of the forward/Jacobian passes; default: 16 MiB of Jacobian per network"
    )
    restart_batch: int | None = Field(
        None, ge=1,
        description="restarts trained together in one batch; default: all on a GPU, on the CPU as many as fit 16 MiB "
        "of workspace (results do not depend on it)",
    )

    @field_validator("device")
    @classmethod
    def _device(cls, value: str) -> str:
        if not _DEVICE.match(value):
            raise ValueError("must be cpu, cuda or cuda:N")
        return value


@trainer_config
class LMConfig(TrainerSettings):
    """Levenberg-Marquardt, as MATLAB's ``trainlm`` (defaults are trainlm's)."""

    kind: Literal["lm"] = "lm"
    mu: float = Field(1e-3, gt=0.0, description="initial damping factor")
    mu_dec: float = Field(0.1, gt=0.0, lt=1.0, description="damping multiplier after an accepted step")
    mu_inc: float = Field(10.0, gt=1.0, description="damping multiplier after a rejected step")
    mu_max: float = Field(1e10, gt=0.0, description="stop when the damping factor reaches this")
    min_grad: float = Field(1e-7, ge=0.0, description="stop when |gradient of the training MSE| is at or below this")
    max_fail: int = Field(6, ge=1, description="validation checks: stop after this many epochs without improvement")

    @model_validator(mode="after")
    def _mu_below_max(self) -> LMConfig:
        if self.mu >= self.mu_max:
            raise ValueError(f"mu ({self.mu}) must be below mu_max ({self.mu_max})")
        return self


@trainer_config
class AdamConfig(TrainerSettings):
    """Adam (decoupled weight decay, as AdamW), full batch or mini-batch, early stopping."""

    kind: Literal["adam"] = "adam"
    learning_rate: float = Field(1e-2, gt=0.0, description="step size")
    beta1: float = Field(0.9, ge=0.0, lt=1.0, description="decay of the first-moment estimate")
    beta2: float = Field(0.999, ge=0.0, lt=1.0, description="decay of the second-moment estimate")
    eps: float = Field(1e-8, gt=0.0, description="added to the root of the second moment")
    weight_decay: float = Field(0.0, ge=0.0, description="decoupled weight decay per step (times the learning rate)")
    batch_size: int | None = Field(None, ge=1, description="samples per step; none: full batch (one step per epoch)")
    patience: int = Field(50, ge=1, description="stop after this many epochs without a better validation MSE")


def _union(configs: tuple[type[TrainerSettings], ...]) -> Any:
    return Annotated[Union[configs], Field(discriminator="kind")]  # noqa: UP007 - built from a tuple


#: The ``training`` section: a union of the built-in trainers' configs, discriminated by ``kind``
#: (what a run config accepts; built when this module is imported).
TrainingConfig = _union(tuple(TRAINER_CONFIGS.values()))

#: The built-in trainer kinds (:func:`trainer_kinds` also lists those registered later).
TRAINER_KINDS: tuple[str, ...] = trainer_kinds()

_SECTIONS: dict[tuple[type[TrainerSettings], ...], type[StrictModel]] = {}


def _section() -> type[StrictModel]:
    configs = tuple(TRAINER_CONFIGS.values())
    if configs not in _SECTIONS:
        _SECTIONS[configs] = create_model("TrainingSection", __base__=StrictModel, training=(_union(configs), ...))
    return _SECTIONS[configs]


def parse_training_config(data: dict[str, Any], source: str | None = None) -> TrainerSettings:
    """Validate a ``training`` mapping against the registered trainers (``kind`` defaults to
    ``lm``); errors name the key."""
    data = dict(data)
    data.setdefault("kind", "lm")
    return validate(_section(), {"training": data}, source).training


__all__ = [
    "TRAINER_CONFIGS",
    "TRAINER_KINDS",
    "AdamConfig",
    "LMConfig",
    "TrainerSettings",
    "TrainingConfig",
    "parse_training_config",
    "trainer_config",
    "trainer_kinds",
]
