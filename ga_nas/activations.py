"""The activation table: everything the package knows about each activation function, in one place.

One :class:`Activation` per name of :data:`ga_nas.encoding.ACTIVATIONS` (thesis Eqs. 4.6, 4.7; see
below for ``tanh`` and Eq. 4.8):
its numpy forward (new array and in place), its torch forward (differentiable and in place),
its derivative, its output range (for the Nguyen-Widrow initialisation of the next layer), its
active input range and the target range of the output scaling when it is the output activation
(Sec. 4.3.5). The models, the trainers and the estimator read this table; none of them switches
on the name.

Numpy only at import: the torch forms use tensor methods, so the torch-free estimator can use
the table without importing torch.

``tanh`` is the hyperbolic tangent ``tanh(z) = (e^{2z} - 1) / (e^{2z} + 1)``, output range
[-1, 1]. The thesis's Eq. 4.8 writes its "hyperbolic tangent function" as
``h(x) = (e^x - 1) / (e^x + 1)``, which is ``tanh(x / 2)`` (the function its Eq. 4.9,
``h = 2 l - 1``, relates to the logistic ``l``); the two differ only by the factor 2 in the
argument, which the weights absorb, so a network of either has the same architectures and the
same approximation power. The workbench keeps the standard ``tanh(z)`` (that of numpy, torch,
ONNX and the C export) and documents the departure here and in docs/thesis_comparison.md.

The derivatives are written in terms of the activation's *output* ``a``, which the trainers
keep from the forward pass: ``logistic' = a (1 - a)`` (Eq. 4.10) and ``tanh' = 1 - a^2`` (of
``tanh(z)``; the thesis's Eq. 4.11 prints ``h (1 - h)``, which is not the derivative of its
Eq. 4.8: that is ``(1 - h^2) / 2``). The logistic function is computed everywhere as
``0.5 (1 + tanh(z / 2))`` (Eq. 4.9 with Eq. 4.8's ``h = tanh(x / 2)``): it never
overflows, and unlike ``torch.sigmoid`` (whose vectorised and scalar kernels differ in the last
bit, so an element's value depends on where it falls in the tensor) it gives the same bits for a
network trained alone or in a batch of restarts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ga_nas.encoding import ACTIVATIONS

Tensor = Any  # a torch.Tensor; torch is not imported here


@dataclass(frozen=True)
class Activation:
    """One activation function.

    Attributes:
        name: as in an architecture (``linear``, ``logistic``, ``tanh``).
        numpy: ``f(z)`` for a numpy array (a new array).
        numpy_: ``f(z)`` in place on a float numpy array.
        torch: ``f(z)`` for a tensor, differentiable.
        torch_: ``f(z)`` in place on a tensor (no autograd); returns it.
        derivative: ``f'(z)`` as a tensor from the output ``a = f(z)``; ``None`` when it is 1.
        output_range: the range of ``f``, which the Nguyen-Widrow initialisation of the next
            layer assumes for its inputs; unbounded (linear) counts as ``[-1, 1]``.
        active_input_range: where the derivative is not negligible, as MATLAB's
            ``tansig('activeInputRange')`` = [-2, 2] and ``logsig`` = [-4, 4]; ``None``: unbounded.
        target_range: the range the min-max scaling maps the training targets into when this is
            the output activation: the middle 80 % of a bounded range, ``[-1, 1]`` for linear.
        steps: ``f`` as elementwise steps ``("mul" | "add", constant)`` or ``("tanh", None)``,
            applied in order (the same operations, in the same order, as the forms above): what
            the TorchScript and ONNX exports build their graphs from.
    """

    name: str
    numpy: Callable[[np.ndarray], np.ndarray]
    numpy_: Callable[[np.ndarray], None]
    torch: Callable[[Tensor], Tensor]
    torch_: Callable[[Tensor], Tensor]
    derivative: Callable[[Tensor], Tensor] | None
    output_range: tuple[float, float]
    active_input_range: tuple[float, float] | None
    target_range: tuple[float, float]
    steps: tuple[tuple[str, float | None], ...] = ()

    @property
    def bounded(self) -> bool:
        return self.active_input_range is not None


def _logistic_numpy_(z: np.ndarray) -> None:
    z *= 0.5
    np.tanh(z, out=z)
    z += 1.0
    z *= 0.5


def _tanh_numpy_(z: np.ndarray) -> None:
    np.tanh(z, out=z)


def _nothing(z: np.ndarray) -> None:
    return None


def _identity(z: Any) -> Any:
    return z


ACTIVATION_TABLE: dict[str, Activation] = {
    "linear": Activation(
        name="linear",
        numpy=_identity,
        numpy_=_nothing,
        torch=_identity,
        torch_=_identity,
        derivative=None,
        output_range=(-1.0, 1.0),
        active_input_range=None,
        target_range=(-1.0, 1.0),
    ),
    "logistic": Activation(
        name="logistic",
        numpy=lambda z: 0.5 * (1.0 + np.tanh(0.5 * z)),
        numpy_=_logistic_numpy_,
        torch=lambda z: (z * 0.5).tanh().add(1.0).mul(0.5),
        torch_=lambda z: z.mul_(0.5).tanh_().add_(1.0).mul_(0.5),
        derivative=lambda a: a - a * a,
        output_range=(0.0, 1.0),
        active_input_range=(-4.0, 4.0),
        target_range=(0.1, 0.9),
        steps=(("mul", 0.5), ("tanh", None), ("add", 1.0), ("mul", 0.5)),
    ),
    "tanh": Activation(
        name="tanh",
        numpy=np.tanh,
        numpy_=_tanh_numpy_,
        torch=lambda z: z.tanh(),
        torch_=lambda z: z.tanh_(),
        derivative=lambda a: a.new_ones(()).addcmul(a, a, value=-1.0),  # 1 - a^2, one pass
        output_range=(-1.0, 1.0),
        active_input_range=(-2.0, 2.0),
        target_range=(-0.8, 0.8),
        steps=(("tanh", None),),
    ),
}

if tuple(ACTIVATION_TABLE) != ACTIVATIONS:  # pragma: no cover - a programming error
    raise RuntimeError(f"the activation table {tuple(ACTIVATION_TABLE)} must list ga_nas.encoding.ACTIVATIONS {ACTIVATIONS}")


#: The elementwise operations a step may be.
STEP_OPS = ("mul", "add", "tanh")


def apply_steps(steps: tuple[tuple[str, float | None], ...], z: np.ndarray) -> np.ndarray:
    """``steps`` applied to a numpy array (a new array): the reference for the exported graphs."""
    out = np.array(z, dtype=np.float64, copy=True)
    for op, constant in steps:
        if op == "mul":
            out *= constant
        elif op == "add":
            out += constant
        elif op == "tanh":
            np.tanh(out, out=out)
        else:  # pragma: no cover - a programming error in the table
            raise ValueError(f"unknown step {op!r}; allowed: {', '.join(STEP_OPS)}")
    return out


def activation(name: str) -> Activation:
    """The table entry of ``name``; a :class:`ValueError` naming the allowed ones otherwise."""
    try:
        return ACTIVATION_TABLE[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown activation {name!r}; allowed: {', '.join(ACTIVATION_TABLE)}") from None


__all__ = ["ACTIVATION_TABLE", "STEP_OPS", "Activation", "activation", "apply_steps"]
