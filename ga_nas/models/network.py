"""The trained network as data: architecture, scalers and float64 weights (numpy only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ga_nas.activations import activation
from ga_nas.encoding import Architecture
from ga_nas.models.layout import ParameterLayout
from ga_nas.models.scaling import Scaler


@dataclass(frozen=True, eq=False)
class Layer:
    """One weight layer: ``a_out = activation(weight @ a_in + bias)``.

    Attributes:
        weight: shape ``(n_out, n_in)``, float64.
        bias: shape ``(n_out,)``, float64.
        activation: ``linear``, ``logistic`` or ``tanh``.
    """

    weight: np.ndarray
    bias: np.ndarray
    activation: str

    def __post_init__(self) -> None:
        w = np.array(self.weight, dtype=np.float64, copy=True)
        b = np.array(self.bias, dtype=np.float64, copy=True)
        if w.ndim != 2 or b.shape != (w.shape[0],):
            raise ValueError(f"layer: weight {w.shape} and bias {b.shape} do not fit (out, in) / (out,)")
        activation(self.activation)  # a ValueError for an unknown name
        w.setflags(write=False)
        b.setflags(write=False)
        object.__setattr__(self, "weight", w)
        object.__setattr__(self, "bias", b)


@dataclass(frozen=True, eq=False)
class Network:
    """A trained MLP in original units: ``predict(X) = unscale(f(scale(X)))``.

    Attributes:
        architecture: inputs, outputs, hidden sizes and activations.
        input_scaler: scaling of the inputs (one column per ``architecture.inputs``).
        output_scaler: scaling of the outputs (one column per ``architecture.outputs``).
        layers: weight layers, input side first.
    """

    architecture: Architecture
    input_scaler: Scaler
    output_scaler: Scaler
    layers: tuple[Layer, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "layers", tuple(self.layers))
        arch = self.architecture
        if self.input_scaler.kind != self.output_scaler.kind and not (
            self.output_scaler.kind == "minmax" and activation(arch.output_activation).bounded
        ):
            raise ValueError(
                "input and output scaling must be of the same kind (a bounded output activation "
                "has minmax output scaling into its range)"
            )
        if self.input_scaler.n_columns != len(arch.inputs):
            raise ValueError(
                f"input scaling has {self.input_scaler.n_columns} columns, the architecture {len(arch.inputs)} inputs"
            )
        if self.output_scaler.n_columns != len(arch.outputs):
            raise ValueError(
                f"output scaling has {self.output_scaler.n_columns} columns, "
                f"the architecture {len(arch.outputs)} outputs"
            )
        sizes = arch.layer_sizes
        if len(self.layers) != len(sizes) - 1:
            raise ValueError(f"architecture {arch.describe()} needs {len(sizes) - 1} layers, got {len(self.layers)}")
        for i, (layer, act) in enumerate(zip(self.layers, arch.layer_activations, strict=True)):
            if layer.weight.shape != (sizes[i + 1], sizes[i]):
                raise ValueError(
                    f"layer {i}: weight shape {layer.weight.shape}, expected {(sizes[i + 1], sizes[i])}"
                )
            if layer.activation != act:
                raise ValueError(f"layer {i}: activation {layer.activation!r}, architecture says {act!r}")

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_parameters(
        cls, architecture: Architecture, input_scaler: Scaler, output_scaler: Scaler, theta: np.ndarray
    ) -> Network:
        """Build from a flat parameter vector in :class:`ParameterLayout` order."""
        layout = ParameterLayout.of(architecture)
        theta = np.asarray(theta, dtype=np.float64)
        if theta.shape != (layout.n_params,):
            raise ValueError(f"expected {layout.n_params} parameters, got shape {theta.shape}")
        layers = tuple(
            Layer(w, b, slot.activation)
            for slot, (w, b) in zip(layout.layers, layout.split(theta), strict=True)
        )
        return cls(architecture, input_scaler, output_scaler, layers)

    def parameters(self) -> np.ndarray:
        """The flat parameter vector (:class:`ParameterLayout` order)."""
        return ParameterLayout.of(self.architecture).join([(l.weight, l.bias) for l in self.layers])

    # -- use ----------------------------------------------------------------------------
    @property
    def n_params(self) -> int:
        return self.architecture.n_params

    @property
    def scaling(self) -> str:
        return self.input_scaler.kind

    def predict_scaled(self, xs: np.ndarray) -> np.ndarray:
        """Scaled inputs ``(n, n_inputs)`` -> scaled outputs ``(n, n_outputs)``."""
        a = np.asarray(xs, dtype=np.float64)
        for layer in self.layers:
            a = activation(layer.activation).numpy(a @ layer.weight.T + layer.bias)
        return a

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Inputs in original units, shape ``(n, n_inputs)`` (columns in ``architecture.inputs``
        order) -> outputs in original units, shape ``(n, n_outputs)``."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != len(self.architecture.inputs):
            raise ValueError(
                f"predict: expected an array of shape (n, {len(self.architecture.inputs)}) with columns "
                f"{list(self.architecture.inputs)}, got shape {x.shape}"
            )
        return self.output_scaler.inverse(self.predict_scaled(self.input_scaler.transform(x)))

    def same_as(self, other: Network) -> bool:
        """Bitwise equality of architecture, scaling and weights."""
        return (
            self.architecture == other.architecture
            and self.input_scaler == other.input_scaler
            and self.output_scaler == other.output_scaler
            and all(
                a.activation == b.activation
                and np.array_equal(a.weight, b.weight)
                and np.array_equal(a.bias, b.bias)
                for a, b in zip(self.layers, other.layers, strict=True)
            )
        )
