"""The contract every trainer keeps, as a pytest suite a new trainer joins by a fixture.

As Optuna's sampler tests (``optuna.testing``): subclass :class:`TrainerContract` in a test module
(a class named ``Test...``) and give it a ``trainer`` fixture that returns the trainer to check,
configured for a small problem (a few dozen epochs, ``restarts >= 2``)::

    from ga_nas.testing.trainer_contract import TrainerContract

    class TestMyTrainer(TrainerContract):
        @pytest.fixture
        def trainer(self):
            return MyTrainer(MyConfig(epochs=40, restarts=3))

The suite checks the :class:`~ga_nas.training.Trainer` protocol and the result it fills, that
only the architecture's columns are used, bitwise repeatability (same seed, another process),
that global random state is left alone, training without a validation split, refusal of a bad
seed and device, and that the trainer is registered under its kind (``make_trainer`` builds it
from its config). It needs pytest, which only the test extra installs.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

import ga_nas
from ga_nas.config.training import parse_training_config
from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError, DataError
from ga_nas.training import STOP_REASONS, BatchedTrainer, Trainer, TrainingData, TrainResult, make_trainer

INPUTS = ("Fy", "Mz", "Fz")
OUTPUTS = ("alpha", "mu")
#: The network the suite trains: two of the data's three inputs, both outputs.
ARCH = Architecture(("Fy", "Mz"), OUTPUTS, (6,), ("tanh",))


def smooth_training_data(
    n_train: int = 200, n_val: int = 60, n_test: int = 60, seed: int = 0, noise: float = 0.0
) -> TrainingData:
    """A smooth map ``(Fy, Mz, Fz) -> (alpha, mu)``, inputs uniform in [-1, 1], plus ``noise``."""
    rng = np.random.default_rng(seed)

    def part(n: int) -> tuple[np.ndarray, np.ndarray] | None:
        if n == 0:
            return None
        x = rng.uniform(-1, 1, size=(n, 3))
        y = np.column_stack([np.sin(x @ [1.0, 2.0, 0.5]), x[:, 0] * x[:, 1] + 0.3 * x[:, 2]])
        return x, y + noise * rng.normal(size=(n, 2))

    return TrainingData.from_arrays(INPUTS, OUTPUTS, part(n_train), part(n_val), part(n_test))


def parameter_digest(trainer: BatchedTrainer, seed: int) -> str:
    """SHA-256 of the parameters ``trainer`` returns for :data:`ARCH` on a fixed problem (one
    torch thread), the value the other-process check compares."""
    torch.set_num_threads(1)
    data = smooth_training_data(n_train=150, n_val=40, n_test=0, seed=7)
    result = trainer.train(ARCH, data, seed=seed)
    return hashlib.sha256(result.network.parameters().tobytes()).hexdigest()


_CHILD = textwrap.dedent(
    """
    import importlib, json, sys
    sys.path.insert(0, {path!r})
    cls = getattr(importlib.import_module({module!r}), {name!r})
    from ga_nas.testing.trainer_contract import parameter_digest
    print(parameter_digest(cls(cls.config_class.model_validate(json.loads({config!r}))), seed=77))
    """
)


def _import_root(cls: type) -> str:
    """The ``sys.path`` entry from which ``cls.__module__`` imports (a test module included)."""
    module = sys.modules[cls.__module__]
    return str(Path(module.__file__ or ".").resolve().parents[len(cls.__module__.split(".")) - 1])


class TrainerContract:
    """The trainer contract; subclasses provide the ``trainer`` fixture (see the module docstring)."""

    @pytest.fixture
    def trainer(self) -> Any:  # pragma: no cover - a subclass provides it
        raise NotImplementedError("a TrainerContract subclass must define the trainer fixture")

    def test_follows_the_protocol_and_fills_the_result(self, trainer: BatchedTrainer) -> None:
        assert isinstance(trainer, Trainer)
        data = smooth_training_data(noise=0.05)
        result = trainer.train(ARCH, data, seed=5)
        n_restarts = trainer.config.restarts
        assert isinstance(result, TrainResult) and result.trainer == trainer.name
        assert result.status == "ok" and result.stop_reason in STOP_REASONS
        assert result.n_params == ARCH.n_params == result.network.n_params
        assert len(result.restarts) == n_restarts and 0 <= result.best_restart < n_restarts
        assert [r.restart for r in result.restarts] == list(range(n_restarts))
        assert result.epochs == result.restarts[result.best_restart].epochs
        assert result.time_per_epoch_s > 0 and result.wall_time_s >= result.train_time_s > 0
        assert len(result.history.train_mse) == result.epochs + 1
        assert len(result.history.val_mse) == result.epochs + 1
        for name, series in result.history.extra.items():
            assert len(series) == result.epochs + 1, name
        for split in ("train", "val", "test"):
            errors = result.errors[split]
            assert set(errors.rmse) == set(OUTPUTS) and errors.n == getattr(data, split).n
            # the reported error is the returned network's, in original units
            pred = result.network.predict(getattr(data, split).X[:, :2])
            rmse = np.sqrt(np.mean((pred - getattr(data, split).Y) ** 2, axis=0))
            assert np.allclose([errors.rmse[o] for o in OUTPUTS], rmse, rtol=1e-12)
        summary = result.to_dict()
        json.dumps(summary, allow_nan=False)
        assert summary["train"] == result.rmse("train")

    def test_uses_only_the_architectures_inputs(self, trainer: BatchedTrainer) -> None:
        data = smooth_training_data()  # three inputs in the data, two in the architecture
        result = trainer.train(ARCH, data, seed=0)
        assert result.network.architecture.inputs == ("Fy", "Mz")
        with pytest.raises(DataError, match="unknown input column"):
            trainer.train(ARCH.with_inputs(("Fy", "kappa")), data, seed=0)
        with pytest.raises(DataError, match="not outputs of the data"):
            trainer.train(Architecture(("Fy",), ("trail",)), data, seed=0)

    def test_same_seed_same_bits_other_seed_other_result(self, trainer: BatchedTrainer) -> None:
        data = smooth_training_data()
        a = trainer.train(ARCH, data, seed=3)
        b = trainer.train(ARCH, data, seed=3)
        c = trainer.train(ARCH, data, seed=4)
        assert a.network.same_as(b.network) and a.history == b.history
        assert not a.network.same_as(c.network)

    def test_global_random_state_is_left_alone(self, trainer: BatchedTrainer) -> None:
        data = smooth_training_data()
        torch_state, np_state = torch.random.get_rng_state(), np.random.get_state()[1].copy()
        trainer.train(ARCH, data, seed=1)
        assert torch.equal(torch.random.get_rng_state(), torch_state)
        assert np.array_equal(np.random.get_state()[1], np_state)

    def test_no_validation_split_is_fine(self, trainer: BatchedTrainer) -> None:
        result = trainer.train(ARCH, smooth_training_data(n_val=0, n_test=0), seed=2)
        assert result.status == "ok" and result.errors["val"] is None and result.errors["test"] is None
        assert result.history.val_mse == ()
        assert result.stop_reason not in ("max_fail", "patience")

    def test_bad_seed_and_device_are_refused(self, trainer: BatchedTrainer) -> None:
        with pytest.raises(ConfigError, match="seed"):
            trainer.train(ARCH, smooth_training_data(), seed=-3)
        if not torch.cuda.is_available():
            cfg = trainer.config.model_copy(update={"device": "cuda"})
            with pytest.raises(ConfigError, match="no CUDA device"):
                type(trainer)(cfg).train(ARCH, smooth_training_data(), seed=0)

    def test_is_registered_under_its_kind(self, trainer: BatchedTrainer) -> None:
        config = trainer.config
        assert config.kind == trainer.name and isinstance(config, type(trainer).config_class)
        assert parse_training_config(config.model_dump()) == config  # the config round-trips by kind
        rebuilt = make_trainer(config.model_dump())
        assert type(rebuilt) is type(trainer) and rebuilt.config == config

    def test_bitwise_identical_in_another_process(self, trainer: BatchedTrainer) -> None:
        cls = type(trainer)
        code = _CHILD.format(path=_import_root(cls), module=cls.__module__, name=cls.__qualname__,
                             config=json.dumps(trainer.config.model_dump()))
        from ga_nas.machine import KERNEL_VARIABLES

        # a clean environment but for the kernel variables (ga_nas.machine): those every process of ga-nas has
        env = {"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin", "PYTHONPATH": str(Path(ga_nas.__file__).parents[1]),
               **{k: os.environ[k] for k in KERNEL_VARIABLES if k in os.environ}}
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == parameter_digest(trainer, seed=77)


__all__ = ["ARCH", "TrainerContract", "parameter_digest", "smooth_training_data"]
