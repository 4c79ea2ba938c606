"""What every trainer promises (the Trainer protocol); each new trainer joins the parametrization."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import torch

from ga_nas.config.training import AdamConfig, LMConfig
from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError, DataError
from ga_nas.training import STOP_REASONS, Trainer, TrainResult, make_trainer

CONFIGS = {
    "lm": LMConfig(epochs=30, restarts=3),
    "adam": AdamConfig(epochs=60, restarts=3, learning_rate=0.02),
}
ARCH = Architecture(("Fy", "Mz"), ("alpha", "mu"), (6,), ("tanh",))


@pytest.fixture(params=sorted(CONFIGS))
def trainer(request):
    return make_trainer(CONFIGS[request.param])


def test_follows_the_protocol_and_fills_the_result(trainer, smooth_data):
    assert isinstance(trainer, Trainer)
    data = smooth_data(noise=0.05)
    result = trainer.train(ARCH, data, seed=5)
    assert isinstance(result, TrainResult) and result.trainer == trainer.name
    assert result.status == "ok" and result.stop_reason in STOP_REASONS
    assert result.n_params == ARCH.n_params == result.network.n_params
    assert len(result.restarts) == 3 and 0 <= result.best_restart < 3
    assert result.epochs == result.restarts[result.best_restart].epochs
    assert result.time_per_epoch_s > 0 and result.wall_time_s >= result.train_time_s > 0
    assert len(result.history.train_mse) == result.epochs + 1
    for split in ("train", "val", "test"):
        errors = result.errors[split]
        assert set(errors.rmse) == {"alpha", "mu"} and errors.n == getattr(data, split).n
        # the reported error is the returned network's, in original units
        net = result.network
        pred = net.predict(getattr(data, split).X[:, :2])
        rmse = np.sqrt(np.mean((pred - getattr(data, split).Y) ** 2, axis=0))
        assert np.allclose([errors.rmse["alpha"], errors.rmse["mu"]], rmse, rtol=1e-12)
    summary = result.to_dict()
    json.dumps(summary, allow_nan=False)
    assert summary["train"] == result.rmse("train")


def test_uses_only_the_architectures_inputs(trainer, smooth_data):
    data = smooth_data()  # three inputs in the data, two in the architecture
    result = trainer.train(ARCH, data, seed=0)
    assert result.network.architecture.inputs == ("Fy", "Mz")
    with pytest.raises(DataError, match="unknown input column"):
        trainer.train(ARCH.with_inputs(("Fy", "kappa")), data, seed=0)
    with pytest.raises(DataError, match="not outputs of the data"):
        trainer.train(Architecture(("Fy",), ("trail",)), data, seed=0)


def test_same_seed_same_bits_other_seed_other_result(trainer, smooth_data):
    data = smooth_data()
    a = trainer.train(ARCH, data, seed=3)
    b = trainer.train(ARCH, data, seed=3)
    c = trainer.train(ARCH, data, seed=4)
    assert a.network.same_as(b.network) and a.history == b.history
    assert not a.network.same_as(c.network)


def test_global_random_state_is_left_alone(trainer, smooth_data):
    data = smooth_data()
    torch_state, np_state = torch.random.get_rng_state(), np.random.get_state()[1].copy()
    trainer.train(ARCH, data, seed=1)
    assert torch.equal(torch.random.get_rng_state(), torch_state)
    assert np.array_equal(np.random.get_state()[1], np_state)


def test_no_validation_split_is_fine(trainer, smooth_data):
    result = trainer.train(ARCH, smooth_data(n_val=0, n_test=0), seed=2)
    assert result.status == "ok" and result.errors["val"] is None and result.errors["test"] is None
    assert result.stop_reason not in ("max_fail", "patience")


def test_bad_seed_and_device_are_refused(trainer, smooth_data):
    with pytest.raises(ConfigError, match="seed"):
        trainer.train(ARCH, smooth_data(), seed=-3)
    if not torch.cuda.is_available():
        cfg = trainer.config.model_copy(update={"device": "cuda"})
        with pytest.raises(ConfigError, match="no CUDA device"):
            make_trainer(cfg).train(ARCH, smooth_data(), seed=0)


_CHILD = textwrap.dedent(
    """
    import hashlib, sys, numpy as np, torch
    torch.set_num_threads(1)
    from ga_nas.config.training import {cfg}
    from ga_nas.encoding import Architecture
    from ga_nas.training import TrainingData, make_trainer
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(150, 2)); y = np.column_stack([np.sin(2 * x[:, 0]), x[:, 0] * x[:, 1]])
    data = TrainingData.from_arrays(("Fy", "Mz"), ("alpha", "mu"), (x, y), (x[:40] + 0.01, y[:40]))
    arch = Architecture(("Fy", "Mz"), ("alpha", "mu"), (6,), ("tanh",))
    result = make_trainer({cfg}(epochs=25, restarts=2)).train(arch, data, seed=77)
    print(hashlib.sha256(result.network.parameters().tobytes()).hexdigest())
    """
)


@pytest.mark.parametrize("cfg", ["LMConfig", "AdamConfig"])
def test_bitwise_identical_in_another_process(cfg):
    import numpy as np_

    from ga_nas.training import TrainingData

    code = _CHILD.format(cfg=cfg)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin",
                              "PYTHONPATH": str(Path(__file__).resolve().parents[2])})
    torch.set_num_threads(1)
    rng = np_.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(150, 2))
    y = np_.column_stack([np_.sin(2 * x[:, 0]), x[:, 0] * x[:, 1]])
    data = TrainingData.from_arrays(("Fy", "Mz"), ("alpha", "mu"), (x, y), (x[:40] + 0.01, y[:40]))
    config = {"LMConfig": LMConfig, "AdamConfig": AdamConfig}[cfg](epochs=25, restarts=2)
    here = make_trainer(config).train(Architecture(("Fy", "Mz"), ("alpha", "mu"), (6,), ("tanh",)), data, seed=77)
    assert out.stdout.strip() == hashlib.sha256(here.network.parameters().tobytes()).hexdigest()
