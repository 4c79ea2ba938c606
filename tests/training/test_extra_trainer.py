"""A new trainer is one module plus its config class: a plain gradient-descent trainer, defined
and registered here, joins the registry, the ``kind`` union and the trainer contract."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Literal

import numpy as np
import pytest
from pydantic import Field

from ga_nas.config.training import (
    TRAINER_CONFIGS,
    TRAINER_KINDS,
    TrainerSettings,
    parse_training_config,
    trainer_config,
    trainer_kinds,
)
from ga_nas.encoding import Architecture
from ga_nas.testing.trainer_contract import ARCH, TrainerContract, smooth_training_data
from ga_nas.training import TRAINERS, BatchedTrainer, BatchState, make_trainer, register_trainer
from ga_nas.training.kernels import BatchedMLP
from ga_nas.training.registry import unregister_trainer


class GradientDescentConfig(TrainerSettings):
    """Fixed-step gradient descent on the training MSE."""

    kind: Literal["gd"] = "gd"
    learning_rate: float = Field(0.1, gt=0.0)


class _Batch(BatchState):
    def __init__(self, cfg, problem, theta0, book):
        self.cfg, self.book = cfg, book
        self.gn = BatchedMLP(problem.layout, problem.train, problem.chunk_rows)
        self.gn_val = BatchedMLP(problem.layout, problem.val, problem.chunk_rows) if problem.val else None
        self.n_err, self.theta, self.grad = problem.train.n_errors, theta0.clone(), None
        self.n_err_val = problem.val.n_errors if problem.val else 1

    def losses(self) -> tuple[np.ndarray, np.ndarray | None, Mapping[str, np.ndarray]]:
        sse, self.grad = self.gn.sse_and_gradient(self.theta)
        vperf = None if self.gn_val is None else (self.gn_val.sse(self.theta) / self.n_err_val).numpy()
        step = np.full(len(self.book.ids), self.cfg.learning_rate)
        return (sse / self.n_err).numpy(), vperf, {"step": step}

    def keep(self, positions: Sequence[int]) -> None:
        self.theta = self.theta.index_select(0, self.book.rows(positions))
        self.grad = self.grad.index_select(0, self.book.rows(positions))

    def epoch(self) -> None:
        self.theta = self.theta - self.grad * (self.cfg.learning_rate / self.n_err)


class GradientDescentTrainer(BatchedTrainer):
    name = "gd"
    config_class = GradientDescentConfig
    extra_history = ("step",)

    def start(self, problem, theta0, book, *, seed, restart_ids):
        return _Batch(self.config, problem, theta0, book)


@pytest.fixture
def registered():
    """The gradient-descent trainer in the registry for one test, removed afterwards."""
    trainer_config(GradientDescentConfig)
    register_trainer(GradientDescentTrainer)
    yield
    unregister_trainer("gd")
    assert "gd" not in TRAINERS and "gd" not in TRAINER_CONFIGS


def test_registration_adds_the_kind_and_the_factory_builds_it(registered):
    assert trainer_kinds() == (*TRAINER_KINDS, "gd") and TRAINER_KINDS == ("lm", "adam")
    config = parse_training_config({"kind": "gd", "epochs": 20, "learning_rate": 0.5})
    assert isinstance(config, GradientDescentConfig) and config.learning_rate == 0.5
    trainer = make_trainer({"kind": "gd", "epochs": 20})
    assert isinstance(trainer, GradientDescentTrainer)
    result = trainer.train(ARCH, smooth_training_data(), seed=0)
    loss = np.array(result.history.train_mse)
    assert result.trainer == "gd" and loss[-1] < loss[0]
    assert result.history.extra["step"] == (0.1,) * (result.epochs + 1)
    assert "step" in result.to_dict()["history"]


def test_unregistered_kinds_are_refused():
    with pytest.raises(Exception, match="'lm', 'adam'"):
        parse_training_config({"kind": "gd"})
    with pytest.raises(TypeError, match="registered trainer"):
        make_trainer(GradientDescentConfig())


def test_registration_errors_name_the_problem(registered):
    class Other(TrainerSettings):
        kind: Literal["gd"] = "gd"

    with pytest.raises(ValueError, match="already registered by GradientDescentConfig"):
        trainer_config(Other)
    with pytest.raises(TypeError, match="kind: Literal"):
        trainer_config(type("NoKind", (TrainerSettings,), {}))

    class Mismatched(GradientDescentTrainer):
        config_class = Other

    with pytest.raises(ValueError, match="is not the config registered for kind 'gd'"):
        register_trainer(Mismatched)


class TestGradientDescentContract(TrainerContract):
    @pytest.fixture
    def trainer(self, registered):
        return GradientDescentTrainer(GradientDescentConfig(epochs=40, restarts=2, learning_rate=0.2))


def test_the_contract_can_fail():
    """A trainer that ignores its seed fails the suite's seed check."""

    class Unseeded(GradientDescentTrainer):
        def train(self, architecture: Architecture, data, *, seed: int):
            return super().train(architecture, data, seed=0)

    trainer = Unseeded(GradientDescentConfig(epochs=10, restarts=2))
    with pytest.raises(AssertionError):
        TrainerContract().test_same_seed_same_bits_other_seed_other_result(trainer)
