"""Where each weight and bias lives in the flat parameter vector that the trainers update.

Layer ``l`` (input side first) occupies a contiguous block of ``(n_in + 1) * n_out`` entries,
read row-major as the ``(n_in + 1, n_out)`` matrix ``[W | b]^T``: row ``m < n_in`` holds the
weights from input ``m`` to every neuron, the last row the biases. With this order a layer's
net input is ``[a, 1] @ block`` and the layer's Jacobian (and gradient) block is the outer
product of the layer input ``[a, 1]`` with the neurons' back-propagated sensitivities, the
neuron index running fastest (contiguous, so the outer products vectorise well).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from ga_nas.encoding import Architecture

if TYPE_CHECKING:  # the layout cuts numpy arrays and torch tensors alike; it needs no torch itself
    import torch

    ArrayT = TypeVar("ArrayT", np.ndarray, torch.Tensor)
else:
    ArrayT = TypeVar("ArrayT")


@dataclass(frozen=True)
class LayerSlot:
    """One weight layer: ``n_in -> n_out`` with ``activation``, at ``[start, stop)``."""

    index: int
    n_in: int
    n_out: int
    activation: str
    start: int

    @property
    def size(self) -> int:
        return self.n_out * (self.n_in + 1)

    @property
    def stop(self) -> int:
        return self.start + self.size


@dataclass(frozen=True)
class ParameterLayout:
    """The layers of an architecture and their places in the flat parameter vector."""

    layers: tuple[LayerSlot, ...]

    @classmethod
    def of(cls, architecture: Architecture) -> ParameterLayout:
        sizes = architecture.layer_sizes
        slots = []
        start = 0
        for i, act in enumerate(architecture.layer_activations):
            slot = LayerSlot(i, sizes[i], sizes[i + 1], act, start)
            slots.append(slot)
            start = slot.stop
        return cls(tuple(slots))

    @property
    def n_params(self) -> int:
        return self.layers[-1].stop

    @property
    def output(self) -> LayerSlot:
        return self.layers[-1]

    @property
    def hidden(self) -> tuple[LayerSlot, ...]:
        return self.layers[:-1]

    def block(self, theta: ArrayT, slot: LayerSlot) -> ArrayT:
        """``[W | b]^T`` of ``slot``, shape ``(..., n_in + 1, n_out)`` (a view of ``theta``)."""
        part = theta[..., slot.start : slot.stop]
        shape = (*theta.shape[:-1], slot.n_in + 1, slot.n_out)
        return part.reshape(shape)

    def split(self, theta: ArrayT) -> list[tuple[ArrayT, ArrayT]]:
        """``[(W, b), ...]`` per layer; ``W``: ``(..., n_out, n_in)``, ``b``: ``(..., n_out)`` (views)."""
        out = []
        for slot in self.layers:
            wbt = self.block(theta, slot)
            out.append((wbt[..., : slot.n_in, :].swapaxes(-1, -2), wbt[..., slot.n_in, :]))
        return out

    def join(self, weights: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
        """Inverse of :meth:`split` for one network (numpy, float64)."""
        if len(weights) != len(self.layers):
            raise ValueError(f"expected {len(self.layers)} layers, got {len(weights)}")
        theta = np.empty(self.n_params, dtype=np.float64)
        for slot, (w, b) in zip(self.layers, weights, strict=True):
            w = np.asarray(w, dtype=np.float64)
            b = np.asarray(b, dtype=np.float64)
            if w.shape != (slot.n_out, slot.n_in) or b.shape != (slot.n_out,):
                raise ValueError(
                    f"layer {slot.index}: expected weight {(slot.n_out, slot.n_in)} and bias "
                    f"{(slot.n_out,)}, got {w.shape} and {b.shape}"
                )
            block = np.concatenate([w.T, b[None, :]], axis=0)
            theta[slot.start : slot.stop] = block.reshape(-1)
        return theta
