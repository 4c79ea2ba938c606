"""Activation functions of the MLP layers (thesis Eqs. 4.6-4.8), for numpy and torch: name-based
access to the activation table :data:`ga_nas.activations.ACTIVATION_TABLE` (which documents the
forms, the derivatives and the ranges)."""

from __future__ import annotations

import numpy as np
import torch

from ga_nas.activations import ACTIVATION_TABLE, activation

#: The output range of each activation, used by the Nguyen-Widrow initialisation of the next
#: layer. A linear layer's range is unbounded; its successor assumes [-1, 1].
OUTPUT_RANGE: dict[str, tuple[float, float]] = {n: a.output_range for n, a in ACTIVATION_TABLE.items()}

#: The active input range (where the derivative is not negligible), as MATLAB's
#: ``tansig('activeInputRange')`` = [-2, 2] and ``logsig`` = [-4, 4]; ``None``: unbounded.
ACTIVE_INPUT_RANGE: dict[str, tuple[float, float] | None] = {
    n: a.active_input_range for n, a in ACTIVATION_TABLE.items()
}


def check_activation(name: str) -> str:
    return activation(name).name


def apply_numpy(name: str, z: np.ndarray) -> np.ndarray:
    """``f(z)`` for a numpy array (any shape)."""
    return activation(name).numpy(z)


def apply_torch(name: str, z: torch.Tensor) -> torch.Tensor:
    """``f(z)`` for a torch tensor (any shape); differentiable."""
    return activation(name).torch(z)


def apply_torch_(name: str, z: torch.Tensor) -> torch.Tensor:
    """``f(z)`` in place (no autograd); returns ``z``."""
    return activation(name).torch_(z)


def derivative_from_output_torch(name: str, a: torch.Tensor) -> torch.Tensor | None:
    """``f'(z)`` from ``a = f(z)``; ``None`` for the linear activation (derivative 1)."""
    derivative = activation(name).derivative
    return None if derivative is None else derivative(a)
