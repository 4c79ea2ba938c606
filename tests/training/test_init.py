from __future__ import annotations

import numpy as np
import pytest
import torch

from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError
from ga_nas.models import ParameterLayout
from ga_nas.training import initial_parameters_batch

ARCH = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (30, 8), ("tanh", "logistic"))


def test_a_restart_depends_only_on_seed_and_index():
    layout = ParameterLayout.of(ARCH)
    five = initial_parameters_batch(layout, "nguyen_widrow", 7, 5)
    assert torch.equal(initial_parameters_batch(layout, "nguyen_widrow", 7, [3])[0], five[3])
    assert torch.equal(initial_parameters_batch(layout, "nguyen_widrow", 7, 2), five[:2])
    assert not torch.equal(initial_parameters_batch(layout, "nguyen_widrow", 8, 1)[0], five[0])
    assert len({tuple(row.tolist()) for row in five}) == 5


def test_no_global_random_state_is_used_or_changed():
    layout = ParameterLayout.of(ARCH)
    torch_state, np_state = torch.random.get_rng_state(), np.random.get_state()
    a = initial_parameters_batch(layout, "uniform", 1, 2)
    torch.manual_seed(123)
    np.random.seed(123)
    torch_state, np_state = torch.random.get_rng_state(), np.random.get_state()
    b = initial_parameters_batch(layout, "uniform", 1, 2)
    assert torch.equal(a, b)
    assert torch.equal(torch.random.get_rng_state(), torch_state)
    assert np.array_equal(np.random.get_state()[1], np_state[1])


def test_nguyen_widrow_rows_have_matlabs_magnitude():
    layout = ParameterLayout.of(ARCH)
    theta = initial_parameters_batch(layout, "nguyen_widrow", 0, 1)[0].numpy()
    (w1, b1), (w2, b2), (w3, b3) = layout.split(theta)
    # initnw: |row| = 0.7 * S^(1/R), times the active-range half-width (tansig: 2)
    assert np.allclose(np.linalg.norm(w1, axis=1), 2 * 0.7 * 30 ** (1 / 3))
    # biases spread evenly over +-magnitude (times 2), signed by the first weight
    assert np.allclose(np.abs(b1), np.abs(2 * 0.7 * 30 ** (1 / 3) * np.linspace(-1, 1, 30)))
    # logistic layer (active range [-4, 4]) fed by tanh outputs in [-1, 1]
    assert np.allclose(np.linalg.norm(w2, axis=1), 4 * 0.7 * 8 ** (1 / 30))
    # the linear output layer: small uniform weights
    assert np.all(np.abs(w3) <= 1 / np.sqrt(8)) and np.all(np.abs(b3) <= 1 / np.sqrt(8))


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_bad_seeds_are_refused(seed):
    from ga_nas.training.init import check_seed

    with pytest.raises(ConfigError, match="seed must be a non-negative integer"):
        check_seed(seed)
