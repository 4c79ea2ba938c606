"""The TorchScript export: ``model.pt``, a scripted module that maps raw inputs to outputs in
original units (the min-max or standard scaling of ``model.json`` built in), in float64.

Load it anywhere torch runs, without ga-nas::

    module = torch.jit.load("model.pt")
    y = module(x)            # x: (n, n_inputs) in module.input_names order, any float dtype
    module.input_names, module.output_names

The metadata of the network (names, units, scaling, key) travels inside the file as the extra
file ``ga_nas.json`` (``torch.jit.load(path, _extra_files={"ga_nas.json": ""})``).
"""

# No `from __future__ import annotations`: TorchScript reads the class annotations at run time.
import io
import json
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
from torch import nn

from ga_nas.models import Network

EXTRA_FILE = "ga_nas.json"


class _Dense(nn.Module):
    """``activation(x @ weight.T + bias)``, the activation as the elementwise steps of its entry
    in the activation table (:data:`ga_nas.activations.ACTIVATION_TABLE`, ``steps``): the same
    operations in the same order as in training (the logistic as ``0.5 (1 + tanh(z / 2))``)."""

    ops: list[str]
    constants: list[float]

    def __init__(self, weight: np.ndarray, bias: np.ndarray, activation: str) -> None:
        from ga_nas.activations import activation as entry

        super().__init__()
        self.register_buffer("weight", torch.tensor(np.asarray(weight, dtype=np.float64)))
        self.register_buffer("bias", torch.tensor(np.asarray(bias, dtype=np.float64)))
        steps = entry(activation).steps
        self.ops = [op for op, _ in steps]
        self.constants = [0.0 if c is None else float(c) for _, c in steps]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        z = torch.nn.functional.linear(x, self.weight, self.bias)
        for i in range(len(self.ops)):
            op = self.ops[i]
            if op == "mul":
                z = z * self.constants[i]
            elif op == "add":
                z = z + self.constants[i]
            else:
                z = torch.tanh(z)
        return z


class ExportedMLP(nn.Module):
    """Raw inputs ``(n, n_inputs)`` -> outputs in original units ``(n, n_outputs)``, float64."""

    input_names: list[str]
    output_names: list[str]

    def __init__(self, network: Network) -> None:
        super().__init__()
        arch = network.architecture
        self.input_names = list(arch.inputs)
        self.output_names = list(arch.outputs)
        in_gain, in_bias = network.input_scaler.affine()
        out = network.output_scaler
        for name, value in (
            ("in_gain", in_gain),
            ("in_bias", in_bias),
            ("out_gain", out.unit_factor),
            ("out_bias", out.inverse(np.zeros((1, out.n_columns)))[0]),
        ):
            self.register_buffer(name, torch.tensor(np.asarray(value, dtype=np.float64)))
        self.layers = nn.ModuleList(_Dense(layer.weight, layer.bias, layer.activation) for layer in network.layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.dim() != 2 or x.size(1) != len(self.input_names):
            raise ValueError(
                "expected inputs of shape (n, " + str(len(self.input_names)) + "), columns "
                + ", ".join(self.input_names)
            )
        a = x.to(torch.float64) * self.in_gain + self.in_bias
        for layer in self.layers:
            a = layer(a)
        return a * self.out_gain + self.out_bias


def torchscript_bytes(network: Network, metadata: Mapping[str, Any]) -> bytes:
    """The scripted :class:`ExportedMLP` of ``network`` as the bytes of a ``.pt`` file."""
    module = ExportedMLP(network).eval()
    with warnings.catch_warnings():
        # torch 2.9+ marks TorchScript as deprecated; it is still the format that loads in
        # plain C++ (libtorch) and in any Python with torch, which is what this export is for.
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)
        scripted = torch.jit.script(module)
        buf = io.BytesIO()
        torch.jit.save(scripted, buf, _extra_files={EXTRA_FILE: json.dumps(dict(metadata), allow_nan=False)})
    return buf.getvalue()


def run_torchscript(data: bytes, x: np.ndarray) -> np.ndarray:
    """Load ``.pt`` bytes and evaluate them on ``x`` (float64); for the export's self-check."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)
        module = torch.jit.load(io.BytesIO(data), map_location="cpu")
    with torch.no_grad():
        return module(torch.from_numpy(np.ascontiguousarray(x, dtype=np.float64))).numpy()
