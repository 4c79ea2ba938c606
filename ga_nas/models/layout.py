"""Where each weight and bias lives in the flat parameter vector that the trainers update.

Layer ``l`` (input side first) occupies a contiguous block of ``n_out * (n_in + 1)`` entries,
read row-major as an ``(n_out, n_in + 1)`` matrix ``[W | b]``: row ``i`` holds the weights of
neuron ``i`` followed by its bias. This order makes a Jacobian row block of a layer the
outer product of the neuron's back-propagated sensitivity with the layer input ``[a, 1]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import torch

from ga_nas.encoding import Architecture

ArrayT = TypeVar("ArrayT", np.ndarray, torch.Tensor)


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
        """``[W | b]`` of ``slot``, shape ``(..., n_out, n_in + 1)`` (a view of ``theta``)."""
        part = theta[..., slot.start : slot.stop]
        shape = (*theta.shape[:-1], slot.n_out, slot.n_in + 1)
        return part.reshape(shape)

    def split(self, theta: ArrayT) -> list[tuple[ArrayT, ArrayT]]:
        """``[(W, b), ...]`` per layer; ``W``: ``(..., n_out, n_in)``, ``b``: ``(..., n_out)``."""
        out = []
        for slot in self.layers:
            wb = self.block(theta, slot)
            out.append((wb[..., : slot.n_in], wb[..., slot.n_in]))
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
            block = np.concatenate([w, b[:, None]], axis=1)
            theta[slot.start : slot.stop] = block.reshape(-1)
        return theta
