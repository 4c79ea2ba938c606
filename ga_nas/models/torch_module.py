"""Torch modules of an :class:`~ga_nas.encoding.Architecture`: the trained map on scaled
signals (:class:`MLP`) and the same with the scaling built in (:class:`ScaledMLP`), for
inference, TorchScript and ONNX export."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch
from torch import nn

from ga_nas.activations import activation
from ga_nas.encoding import Architecture

if TYPE_CHECKING:  # pragma: no cover
    from ga_nas.models.network import Network


class _Activation(nn.Module):
    """A layer's activation as a module: the torch form of the activation table (as in training)."""

    def __init__(self, name: str) -> None:
        super().__init__()
        self.name = activation(name).name

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return activation(self.name).torch(z)

    def extra_repr(self) -> str:
        return self.name


class MLP(nn.Module):
    """``nn.Sequential``-like MLP on scaled inputs -> scaled outputs, shape ``(n, n_in) -> (n, n_out)``."""

    def __init__(self, architecture: Architecture, *, dtype: torch.dtype = torch.float64) -> None:
        super().__init__()
        self.architecture = architecture
        sizes = architecture.layer_sizes
        self.linears = nn.ModuleList(
            nn.Linear(sizes[i], sizes[i + 1], dtype=dtype) for i in range(len(sizes) - 1)
        )
        self.acts = nn.ModuleList(_Activation(a) for a in architecture.layer_activations)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for linear, act in zip(self.linears, self.acts, strict=True):
            x = act(linear(x))
        return x

    @classmethod
    def from_network(cls, network: Network, *, dtype: torch.dtype | None = None) -> MLP:
        dtype = dtype or torch.float64
        module = cls(network.architecture, dtype=dtype)
        with torch.no_grad():
            for linear, layer in zip(module.linears, network.layers, strict=True):
                linear.weight.copy_(torch.tensor(layer.weight))
                linear.bias.copy_(torch.tensor(layer.bias))
        return module


class ScaledMLP(nn.Module):
    """Original units in, original units out: ``inverse(MLP(transform(x)))``."""

    def __init__(self, mlp: MLP, in_gain, in_bias, out_gain, out_bias) -> None:
        super().__init__()
        self.mlp = mlp
        dtype = mlp.linears[0].weight.dtype
        for name, value in (("in_gain", in_gain), ("in_bias", in_bias), ("out_gain", out_gain), ("out_bias", out_bias)):
            self.register_buffer(name, torch.tensor(np.array(value, dtype=np.float64), dtype=dtype))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.mlp(x * self.in_gain + self.in_bias) * self.out_gain + self.out_bias

    @classmethod
    def from_network(cls, network: Network, *, dtype: torch.dtype | None = None) -> ScaledMLP:
        in_gain, in_bias = network.input_scaler.affine()
        # inverse: x = (s - target_offset) * inv_gain + first = s * inv_gain + (first - target_offset * inv_gain)
        out = network.output_scaler
        out_gain = out.unit_factor
        out_bias = out.inverse(np.zeros((1, out.n_columns)))[0]
        return cls(MLP.from_network(network, dtype=dtype), in_gain, in_bias, out_gain, out_bias)
