"""Small problems for the trainer tests: a random teacher network and a smooth 3 -> 2 map."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ga_nas.encoding import Architecture
from ga_nas.models import ParameterLayout, batched_forward
from ga_nas.testing.trainer_contract import smooth_training_data
from ga_nas.training import TrainingData


@pytest.fixture
def smooth_data():
    """``make(n_train, n_val, n_test, seed, noise)``: a smooth 3 -> 2 map, inputs in [-1, 1]
    (the data of the trainer contract suite)."""
    return smooth_training_data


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
