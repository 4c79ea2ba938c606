"""A lean forward pass of a trained MLP for the estimator: float64 numpy, no torch.

The layer sum ``z_i = b_i + sum_k W_ik a_k`` is evaluated as an explicit left fold
``((W_i0 a_0 + W_i1 a_1) + ...) + b_i`` of elementwise IEEE operations -- never by BLAS, whose
blocking and FMA use depend on the batch size. Every row's result is therefore the same
whether it is computed in a batch of a million rows (:meth:`LeanMLP.forward`) or alone
(:meth:`LeanMLP.forward_one`), which is what lets the on-line stream reproduce the batch bit
for bit. The batch form works feature-major on chunks that stay in cache, with preallocated
buffers and in-place activations; it is faster than a BLAS matmul with its temporaries for
the narrow layers of these networks.

Scaling: inputs are mapped ``s = x * in_gain + in_bias`` (the min-max or standard scaling of
the saved model as an affine map) and outputs ``y = z * out_gain + out_bias``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ga_nas.activations import ACTIVATION_TABLE

#: The activations a layer may use (those of the activation table, ``ga_nas.activations``).
ACTIVATIONS = tuple(ACTIVATION_TABLE)


def _activate_inplace(name: str, z: np.ndarray) -> None:
    """``f(z)`` in place: the in-place numpy form of the activation table (logistic as
    ``0.5 (1 + tanh(z / 2))``, as in training)."""
    ACTIVATION_TABLE[name].numpy_(z)


@dataclass(frozen=True, eq=False)
class LeanMLP:
    """A feed-forward network as float64 arrays.

    Attributes:
        weights: per layer, shape ``(n_out, n_in)``, input side first.
        biases: per layer, shape ``(n_out,)``.
        activations: per layer, ``linear``, ``logistic`` or ``tanh``.
        in_gain, in_bias: input scaling, shape ``(n_inputs,)``.
        out_gain, out_bias: output unscaling, shape ``(n_outputs,)``.
        chunk_rows: rows per chunk of the batch forward pass.
    """

    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    activations: tuple[str, ...]
    in_gain: np.ndarray
    in_bias: np.ndarray
    out_gain: np.ndarray
    out_bias: np.ndarray
    chunk_rows: int = 2048
    _columns: tuple[tuple[np.ndarray, ...], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        weights = tuple(np.array(w, dtype=np.float64, order="C") for w in self.weights)
        biases = tuple(np.array(b, dtype=np.float64) for b in self.biases)
        acts = tuple(self.activations)
        if not weights or len(weights) != len(biases) or len(weights) != len(acts):
            raise ValueError("LeanMLP: weights, biases and activations must be non-empty and of one length")
        n_in = weights[0].shape[1] if weights[0].ndim == 2 else -1
        for i, (w, b, a) in enumerate(zip(weights, biases, acts, strict=True)):
            if w.ndim != 2 or w.shape[1] != n_in or b.shape != (w.shape[0],):
                raise ValueError(f"LeanMLP: layer {i} has weight {w.shape} and bias {b.shape}, after {n_in} inputs")
            if a not in ACTIVATIONS:
                raise ValueError(f"LeanMLP: layer {i} has unknown activation {a!r}; allowed: {', '.join(ACTIVATIONS)}")
            n_in = w.shape[0]
        vectors = {}
        for name, n in (("in_gain", weights[0].shape[1]), ("in_bias", weights[0].shape[1]),
                        ("out_gain", n_in), ("out_bias", n_in)):
            v = np.array(getattr(self, name), dtype=np.float64).reshape(-1)
            if v.shape != (n,):
                raise ValueError(f"LeanMLP: {name} has shape {v.shape}, expected ({n},)")
            vectors[name] = v
        if self.chunk_rows < 1:
            raise ValueError("LeanMLP: chunk_rows must be >= 1")
        for name, value in (("weights", weights), ("biases", biases), ("activations", acts), *vectors.items()):
            object.__setattr__(self, name, value)
        # column k of each weight matrix as an (n_out, 1) array, ready to broadcast over a chunk
        object.__setattr__(
            self, "_columns", tuple(tuple(w[:, k : k + 1].copy() for k in range(w.shape[1])) for w in weights)
        )

    @classmethod
    def from_network(cls, network: Any, *, chunk_rows: int = 2048) -> LeanMLP:
        """From a :class:`ga_nas.models.Network` (its layers and scalers, public API only)."""
        in_gain, in_bias = network.input_scaler.affine()
        out_scaler = network.output_scaler
        n_out = len(network.architecture.outputs)
        out_bias = out_scaler.inverse(np.zeros((1, n_out)))[0]
        out_gain = np.asarray(out_scaler.unit_factor, dtype=np.float64)
        return cls(
            tuple(layer.weight for layer in network.layers),
            tuple(layer.bias for layer in network.layers),
            tuple(layer.activation for layer in network.layers),
            in_gain,
            in_bias,
            out_gain,
            out_bias,
            chunk_rows=chunk_rows,
        )

    @property
    def n_inputs(self) -> int:
        return int(self.weights[0].shape[1])

    @property
    def n_outputs(self) -> int:
        return int(self.weights[-1].shape[0])

    @property
    def hidden(self) -> tuple[int, ...]:
        return tuple(int(w.shape[0]) for w in self.weights[:-1])

    # ------------------------------------------------------------------ batch

    def forward(self, x: np.ndarray | Sequence[np.ndarray], out: np.ndarray | None = None) -> np.ndarray:
        """Outputs ``(n, n_outputs)`` in original units for inputs in original units: an array
        ``(n, n_inputs)`` or a sequence of ``n_inputs`` column vectors of shape ``(n,)``."""
        columns = self._input_columns(x)
        n = columns[0].shape[0]
        if out is None:
            out = np.empty((n, self.n_outputs), dtype=np.float64)
        elif out.shape != (n, self.n_outputs) or out.dtype != np.float64:
            raise ValueError(f"LeanMLP.forward: out must be float64 of shape {(n, self.n_outputs)}")
        chunk = min(self.chunk_rows, max(n, 1))
        sizes = [w.shape[0] for w in self.weights]
        acts = [np.empty((s, chunk)) for s in sizes]
        tmps = [np.empty((s, chunk)) for s in sizes]
        scaled = np.empty((self.n_inputs, chunk))
        in_bias = self.in_bias[:, None]
        biases = [b[:, None] for b in self.biases]
        for start in range(0, n, chunk):
            stop = min(n, start + chunk)
            m = stop - start
            s = scaled[:, :m]
            for k, col in enumerate(columns):
                np.multiply(col[start:stop], self.in_gain[k], out=s[k])
            np.add(s, in_bias, out=s)
            a_prev = s
            for li, cols in enumerate(self._columns):
                z = acts[li][:, :m]
                t = tmps[li][:, :m]
                np.multiply(cols[0], a_prev[0], out=z)
                for k in range(1, len(cols)):
                    np.multiply(cols[k], a_prev[k], out=t)
                    z += t
                z += biases[li]
                _activate_inplace(self.activations[li], z)
                a_prev = z
            # (n_out, m) -> rows of out, unscaled
            block = out[start:stop]
            np.multiply(a_prev.T, self.out_gain, out=block)
            block += self.out_bias
        return out

    def _input_columns(self, x: np.ndarray | Sequence[np.ndarray]) -> list[np.ndarray]:
        if isinstance(x, np.ndarray):
            if x.ndim != 2 or x.shape[1] != self.n_inputs:
                raise ValueError(f"LeanMLP.forward: expected shape (n, {self.n_inputs}), got {x.shape}")
            return [np.asarray(x[:, k], dtype=np.float64) for k in range(self.n_inputs)]
        columns = [np.asarray(c, dtype=np.float64).reshape(-1) for c in x]
        if len(columns) != self.n_inputs or len({c.shape for c in columns}) > 1:
            raise ValueError(f"LeanMLP.forward: expected {self.n_inputs} column vectors of one length")
        return columns

    # ------------------------------------------------------------------ one sample

    def forward_one(self, x: Sequence[float]) -> list[float]:
        """The outputs (original units) for one sample ``x`` (``n_inputs`` floats), equal bit for
        bit to the same row of :meth:`forward`."""
        a = np.array(x, dtype=np.float64) * self.in_gain + self.in_bias
        for w, b, act in zip(self.weights, self.biases, self.activations, strict=True):
            z = np.add.accumulate(w * a, axis=1)[:, -1] + b  # left fold over k, then the bias
            _activate_inplace(act, z)
            a = z
        return (a * self.out_gain + self.out_bias).tolist()


__all__ = ["LeanMLP"]
