"""Small problems for the trainer tests: a random teacher network and a smooth 3 -> 2 map."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ga_nas.encoding import Architecture
from ga_nas.models import ParameterLayout, batched_forward
from ga_nas.training import TrainingData

INPUTS = ("Fy", "Mz", "Fz")


def _smooth(x: np.ndarray) -> np.ndarray:
    return np.column_stack([np.sin(x @ [1.0, 2.0, 0.5]), x[:, 0] * x[:, 1] + 0.3 * x[:, 2]])


@pytest.fixture
def smooth_data():
    """``make(n_train, n_val, n_test, seed)``: a smooth 3 -> 2 map, inputs in [-1, 1]."""

    def make(n_train: int = 200, n_val: int = 60, n_test: int = 60, seed: int = 0, noise: float = 0.0):
        rng = np.random.default_rng(seed)

        def part(n):
            if n == 0:
                return None
            x = rng.uniform(-1, 1, size=(n, 3))
            return x, _smooth(x) + noise * rng.normal(size=(n, 2))

        return TrainingData.from_arrays(INPUTS, ("alpha", "mu"), part(n_train), part(n_val), part(n_test))

    return make


@pytest.fixture
def teacher():
    """``make(arch, n, seed)``: data from a random network of ``arch`` (scaled exactly: inputs
    span [-1, 1] and the outputs are min-max scaled by the trainer, so the teacher is in reach)."""

    def make(arch: Architecture, n: int = 300, seed: int = 0) -> TrainingData:
        rng = np.random.default_rng(seed)
        layout = ParameterLayout.of(arch)
        theta = torch.as_tensor(rng.normal(size=(1, layout.n_params)))
        x = rng.uniform(-1, 1, size=(n, len(arch.inputs)))
        x[0], x[1] = -1.0, 1.0  # the scaling is then the identity on the inputs
        y = batched_forward(layout, theta, torch.as_tensor(x))[0].numpy()
        return TrainingData.from_arrays(arch.inputs, arch.outputs, (x, y))

    return make
