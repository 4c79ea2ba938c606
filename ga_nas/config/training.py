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
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from ga_nas.config.base import StrictModel
from ga_nas.config.loading import validate

_DEVICE = re.compile(r"^(cpu|cuda(:\d+)?)$")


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


TrainingConfig = Annotated[LMConfig | AdamConfig, Field(discriminator="kind")]

TRAINER_KINDS: tuple[str, ...] = ("lm", "adam")


def parse_training_config(data: dict[str, Any], source: str | None = None) -> LMConfig | AdamConfig:
    """Validate a ``training`` mapping (``kind`` defaults to ``lm``); errors name the key."""
    data = dict(data)
    data.setdefault("kind", "lm")
    return validate(_TrainingSection, {"training": data}, source).training


class _TrainingSection(StrictModel):
    training: TrainingConfig


__all__ = [
    "TRAINER_KINDS",
    "AdamConfig",
    "LMConfig",
    "TrainerSettings",
    "TrainingConfig",
    "parse_training_config",
]
