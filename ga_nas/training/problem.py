"""A training problem on a device: scaled, bias-augmented tensors of each split."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError, DataError
from ga_nas.models.layout import ParameterLayout
from ga_nas.models.scaling import Scaler, output_scaler
from ga_nas.training.data import SPLIT_NAMES, TrainingData

#: Memory for the per-chunk Jacobian of ONE network; the chunk size (in rows) follows from it
#: and the architecture alone, never from the number of restarts in a batch, so that a
#: restart's arithmetic (and so its result, bit for bit) is the same alone or in a batch.
CHUNK_BYTES_PER_NETWORK = 16 * 2**20


@dataclass(frozen=True, eq=False)
class TensorSplit:
    """A split as tensors: ``x_aug`` ``(N, n_in + 1)`` (scaled inputs and a column of ones),
    ``y`` ``(N, n_out)`` (scaled targets)."""

    x_aug: torch.Tensor
    y: torch.Tensor

    @property
    def n(self) -> int:
        return int(self.y.shape[0])

    @property
    def n_errors(self) -> int:
        return int(self.y.numel())

    @property
    def x(self) -> torch.Tensor:
        return self.x_aug[:, :-1]


def resolve_device(name: str) -> torch.device:
    if name.startswith("cuda"):
        if not torch.cuda.is_available():
            raise ConfigError(f"device {name!r} requested, but torch finds no CUDA device; use device: cpu")
        device = torch.device(name)
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise ConfigError(f"device {name!r}: only {torch.cuda.device_count()} CUDA device(s) present")
        return device
    return torch.device("cpu")


def resolve_dtype(name: str) -> torch.dtype:
    return {"float64": torch.float64, "float32": torch.float32}[name]


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a trainer's inner loop needs, on one device in one dtype."""

    architecture: Architecture
    data: TrainingData
    layout: ParameterLayout
    input_scaler: Scaler
    output_scaler: Scaler
    train: TensorSplit
    val: TensorSplit | None
    test: TensorSplit | None
    chunk_rows: int
    device: torch.device
    dtype: torch.dtype

    @classmethod
    def prepare(
        cls,
        architecture: Architecture,
        data: TrainingData,
        *,
        scaling: str = "minmax",
        device: str = "cpu",
        dtype: str = "float64",
        chunk_rows: int | None = None,
    ) -> Problem:
        """Select the architecture's inputs and outputs from ``data``, fit the scalers on the
        training split (the outputs into the range of the output activation) and move the
        scaled splits to ``device``."""
        missing_out = [n for n in architecture.outputs if n not in data.output_names]
        if missing_out:
            raise DataError(
                f"architecture outputs {missing_out} are not outputs of the data ({list(data.output_names)})"
            )
        data = data.select_inputs(architecture.inputs).select_outputs(architecture.outputs)
        in_scaler = Scaler.fit(scaling, data.train.X)  # type: ignore[arg-type]
        # outputs into the range of the output activation (Sec. 4.3.5), see ga_nas.models.scaling
        out_scaler = output_scaler(scaling, data.train.Y, architecture.output_activation)  # type: ignore[arg-type]
        dev, dt = resolve_device(device), resolve_dtype(dtype)

        def tensors(name: str) -> TensorSplit | None:
            split = data.split(name)
            if split.n == 0:
                return None
            xs = in_scaler.transform(split.X)
            x_aug = np.concatenate([xs, np.ones((split.n, 1))], axis=1)
            return TensorSplit(
                torch.as_tensor(x_aug, dtype=dt, device=dev).contiguous(),
                torch.as_tensor(out_scaler.transform(split.Y), dtype=dt, device=dev).contiguous(),
            )

        splits = {name: tensors(name) for name in SPLIT_NAMES}
        layout = ParameterLayout.of(architecture)
        if chunk_rows is None:
            chunk_rows = default_chunk_rows(layout, dt)
        assert splits["train"] is not None  # TrainingData guarantees a non-empty train split
        return cls(architecture, data, layout, in_scaler, out_scaler, splits["train"], splits["val"], splits["test"],
                   int(chunk_rows), dev, dt)


def default_chunk_rows(layout: ParameterLayout, dtype: torch.dtype) -> int:
    """Rows per chunk so that one network's Jacobian chunk fits :data:`CHUNK_BYTES_PER_NETWORK`."""
    itemsize = torch.finfo(dtype).bits // 8
    n_out = layout.output.n_out
    hidden_params = layout.output.start
    width = n_out * max(hidden_params, 1) + sum(s.n_out + 1 for s in layout.layers) + n_out * (layout.output.n_in + 1)
    return max(256, CHUNK_BYTES_PER_NETWORK // (itemsize * width))
