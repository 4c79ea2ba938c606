"""Adam: convergence, early stopping with patience, mini-batches, divergence, batching."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.config.training import AdamConfig
from ga_nas.encoding import Architecture
from ga_nas.models import ParameterLayout
from ga_nas.training import AdamTrainer, TrainingData, initial_parameters_batch

ARCH = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (8,), ("tanh",))


def test_fits_a_linear_map():
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(100, 3))
    y = x @ np.array([[1.0, -2.0], [0.5, 0.0], [3.0, 1.0]]) + [0.1, -0.2]
    data = TrainingData.from_arrays(("Fy", "Mz", "Fz"), ("alpha", "mu"), (x, y))
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"))
    result = AdamTrainer(AdamConfig(epochs=1500, learning_rate=0.01)).train(arch, data, seed=0)
    # Adam wanders near the optimum; without validation the lowest training loss is returned
    assert result.restarts[0].train_mse == min(result.history.train_mse) < 1e-20
    assert result.errors["train"].max_abs["alpha"] < 1e-9


def test_patience_returns_the_best_validation_weights(smooth_data):
    data = smooth_data(n_train=40, n_val=40, noise=0.3, seed=3)
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (20,), ("tanh",))
    result = AdamTrainer(AdamConfig(epochs=5000, learning_rate=0.05, patience=30)).train(arch, data, seed=1)
    assert result.stop_reason == "patience"
    val = np.array(result.history.val_mse)
    assert result.best_epoch == int(np.argmin(val)) == result.epochs - 30
    net = result.network
    err = net.predict_scaled(net.input_scaler.transform(data.val.X)) - net.output_scaler.transform(data.val.Y)
    assert np.isclose(np.mean(err**2), val.min(), rtol=1e-10)


@pytest.mark.parametrize(
    "reason, config",
    [
        ("epochs", AdamConfig(epochs=5)),
        ("goal", AdamConfig(goal=0.05, epochs=2000)),
        ("time", AdamConfig(max_time_s=1e-9)),
        ("diverged", AdamConfig(learning_rate=1e200, epochs=200)),
    ],
)
def test_stop_reasons(smooth_data, reason, config):
    result = AdamTrainer(config).train(ARCH, smooth_data(n_val=0), seed=2)
    assert result.stop_reason == reason
    assert result.status == ("diverged" if reason == "diverged" else "ok")


def test_divergence_keeps_the_last_finite_best(smooth_data):
    result = AdamTrainer(AdamConfig(learning_rate=1e200, epochs=200)).train(ARCH, smooth_data(), seed=2)
    assert result.status == "diverged"
    assert np.isfinite(result.restarts[0].val_mse) and np.all(np.isfinite(result.network.parameters()))


def test_mini_batches_are_seeded_and_batched_equals_alone(smooth_data):
    data = smooth_data(n_train=150, noise=0.05)
    trainer = AdamTrainer(AdamConfig(epochs=20, batch_size=32, patience=5))
    theta = initial_parameters_batch(ParameterLayout.of(ARCH), "nguyen_widrow", 4, 3)
    batched = trainer.train_from(ARCH, data, theta, seed=4)
    again = trainer.train_from(ARCH, data, theta, seed=4)
    assert batched.network.same_as(again.network)
    other = trainer.train_from(ARCH, data, theta, seed=5)  # other shuffles
    assert not other.network.same_as(batched.network)
    for i in range(3):
        alone = trainer.train_from(ARCH, data, theta[i : i + 1], seed=4, restart_ids=[i])
        assert alone.restarts[0].train_mse == batched.restarts[i].train_mse
        assert alone.restarts[0].epochs == batched.restarts[i].epochs


def test_weight_decay_shrinks_the_weights(smooth_data):
    data = smooth_data(n_val=0)
    plain = AdamTrainer(AdamConfig(epochs=300)).train(ARCH, data, seed=0)
    decayed = AdamTrainer(AdamConfig(epochs=300, weight_decay=0.5)).train(ARCH, data, seed=0)
    assert np.linalg.norm(decayed.network.parameters()) < 0.8 * np.linalg.norm(plain.network.parameters())
