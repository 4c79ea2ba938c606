"""Activation functions of the MLP layers (thesis Eqs. 4.6-4.8), for numpy and torch.

The derivatives are written in terms of the activation's *output* ``a`` (Eqs. 4.10, 4.11),
which the trainers keep from the forward pass: ``logistic' = a (1 - a)``, ``tanh' = 1 - a^2``.

The logistic function is computed everywhere as ``0.5 (1 + tanh(z / 2))`` (Eq. 4.9): it never
overflows, and unlike ``torch.sigmoid`` (whose vectorised and scalar kernels differ in the last
bit, so an element's value depends on where it falls in the tensor) it gives the same bits for
a network trained alone or in a batch of restarts.
"""

from __future__ import annotations

import numpy as np
import torch

from ga_nas.encoding import ACTIVATIONS

#: The output range of each activation, used by the Nguyen-Widrow initialisation of the next
#: layer. A linear layer's range is unbounded; its successor assumes [-1, 1].
OUTPUT_RANGE: dict[str, tuple[float, float]] = {
    "linear": (-1.0, 1.0),
    "logistic": (0.0, 1.0),
    "tanh": (-1.0, 1.0),
}

#: The active input range (where the derivative is not negligible), as MATLAB's
#: ``tansig('activeInputRange')`` = [-2, 2] and ``logsig`` = [-4, 4]; ``None``: unbounded.
ACTIVE_INPUT_RANGE: dict[str, tuple[float, float] | None] = {
    "linear": None,
    "logistic": (-4.0, 4.0),
    "tanh": (-2.0, 2.0),
}


def check_activation(name: str) -> str:
    if name not in ACTIVATIONS:
        raise ValueError(f"unknown activation {name!r}; allowed: {', '.join(ACTIVATIONS)}")
    return name


def apply_numpy(name: str, z: np.ndarray) -> np.ndarray:
    """``f(z)`` for a numpy array (any shape)."""
    if name == "linear":
        return z
    if name == "tanh":
        return np.tanh(z)
    if name == "logistic":
        # 0.5 (1 + tanh(z / 2)) is the logistic function without overflow in exp(-z).
        return 0.5 * (1.0 + np.tanh(0.5 * z))
    raise ValueError(f"unknown activation {name!r}")


def apply_torch(name: str, z: torch.Tensor) -> torch.Tensor:
    """``f(z)`` for a torch tensor (any shape); differentiable."""
    if name == "linear":
        return z
    if name == "tanh":
        return torch.tanh(z)
    if name == "logistic":
        return torch.tanh(z * 0.5).add(1.0).mul(0.5)
    raise ValueError(f"unknown activation {name!r}")


def apply_torch_(name: str, z: torch.Tensor) -> torch.Tensor:
    """``f(z)`` in place (no autograd); returns ``z``."""
    if name == "tanh":
        return z.tanh_()
    if name == "logistic":
        return z.mul_(0.5).tanh_().add_(1.0).mul_(0.5)
    if name == "linear":
        return z
    raise ValueError(f"unknown activation {name!r}")


def derivative_from_output_torch(name: str, a: torch.Tensor) -> torch.Tensor | None:
    """``f'(z)`` from ``a = f(z)``; ``None`` for the linear activation (derivative 1)."""
    if name == "linear":
        return None
    if name == "tanh":
        return torch.addcmul(a.new_ones(()), a, a, value=-1.0)  # 1 - a^2, one pass
    if name == "logistic":
        return a - a * a
    raise ValueError(f"unknown activation {name!r}")
