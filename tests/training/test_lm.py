"""Levenberg-Marquardt: convergence on known answers, trainlm semantics, stop reasons, batching."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ga_nas.config.training import LMConfig
from ga_nas.encoding import Architecture
from ga_nas.models import ParameterLayout
from ga_nas.training import LMTrainer, TrainingData, initial_parameters_batch

ARCH = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (8,), ("tanh",))


@pytest.mark.parametrize("init, seed", [("nguyen_widrow", 1), ("uniform", 0)])
def test_recovers_a_random_teacher_to_machine_precision(teacher, init, seed):
    # 3-5-1 tanh teacher, 300 rows; restarts that do not get there sit in local minima
    # (MSE ~1e-6) where mu climbs to mu_max, as trainlm's would.
    arch = Architecture(("Fy", "Mz", "Fz"), ("mu",), (5,), ("tanh",))
    data = teacher(arch, n=300, seed=3)
    result = LMTrainer(LMConfig(restarts=5, epochs=300, min_grad=0.0, init=init)).train(arch, data, seed=seed)
    best = min(r.train_mse for r in result.restarts)
    assert best < 1e-12
    assert result.history.train_mse[result.best_epoch] == best
    assert result.restarts[result.best_restart].train_mse == best
    assert result.errors["train"].rmse_scaled["mu"] ** 2 < 1e-12


def test_training_loss_never_increases_and_mu_follows_trainlm(smooth_data):
    result = LMTrainer(LMConfig(epochs=60, min_grad=0.0)).train(ARCH, smooth_data(n_val=0), seed=1)
    loss = np.array(result.history.train_mse)
    assert len(loss) == result.epochs + 1
    assert np.all(np.diff(loss) <= 0.0)
    mu = np.array(result.history.extra["mu"])
    assert mu[0] == 1e-3
    ratios = mu[1:] / mu[:-1]
    # an accepted step after k rejections: mu * 10**k * 0.1; never more than mu_max
    exponents = np.log10(ratios)
    assert np.allclose(exponents, np.round(exponents), atol=1e-9) and np.all(exponents >= -1 - 1e-9)
    decreased = np.diff(loss) < 0
    assert np.all(decreased[np.isclose(ratios, 0.1)])


def test_early_stopping_returns_the_best_validation_weights(smooth_data):
    # a large network on few noisy points over-fits: validation error turns up
    data = smooth_data(n_train=40, n_val=40, n_test=40, noise=0.2, seed=3)
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (15,), ("tanh",))
    result = LMTrainer(LMConfig(epochs=500, max_fail=6)).train(arch, data, seed=2)
    assert result.stop_reason == "max_fail"
    val = np.array(result.history.val_mse)
    assert result.best_epoch == int(np.argmin(val)) and result.best_epoch == result.epochs - 6
    net = result.network
    xs = net.input_scaler.transform(data.val.X)
    ys = net.output_scaler.transform(data.val.Y)
    assert np.isclose(np.mean((net.predict_scaled(xs) - ys) ** 2), val.min(), rtol=1e-10)
    assert result.restarts[0].val_mse == pytest.approx(val.min(), rel=1e-12)


def _huge_parameters(arch: Architecture) -> np.ndarray:
    return np.full((1, ParameterLayout.of(arch).n_params), 1e200)


@pytest.mark.parametrize(
    "reason, config, use_val",
    [
        ("epochs", LMConfig(epochs=3), False),
        ("goal", LMConfig(goal=1e-2), False),
        ("min_grad", LMConfig(min_grad=1e6), False),
        ("mu_max", LMConfig(mu=1e-3, mu_max=0.05, min_grad=0.0), False),
        ("max_fail", LMConfig(max_fail=1), True),
        ("time", LMConfig(max_time_s=1e-9), False),
    ],
)
def test_every_stop_reason_is_reachable(smooth_data, reason, config, use_val):
    data = smooth_data(n_val=60 if use_val else 0, noise=0.3 if use_val else 0.0)
    result = LMTrainer(config).train(ARCH, data, seed=4)
    assert result.stop_reason == reason and result.status == "ok"
    if reason == "goal":
        assert result.history.train_mse[-1] <= 1e-2 < result.history.train_mse[-2]
    if reason in ("min_grad", "time"):
        assert result.epochs == 0
    if reason == "mu_max":
        assert result.history.extra["mu"][-1] >= 0.05


def test_divergence_is_a_status_not_an_exception(smooth_data):
    data = smooth_data(n_val=0)
    result = LMTrainer().train_from(ARCH, data, _huge_parameters(ARCH))
    assert result.status == "diverged" and result.stop_reason == "diverged"
    assert result.restarts[0].status == "diverged"


def test_a_diverged_restart_loses_to_one_that_trained(smooth_data):
    data = smooth_data()
    layout = ParameterLayout.of(ARCH)
    theta = np.concatenate([_huge_parameters(ARCH), initial_parameters_batch(layout, "nguyen_widrow", 0, 1).numpy()])
    result = LMTrainer(LMConfig(epochs=20)).train_from(ARCH, data, theta)
    assert result.status == "ok" and result.best_restart == 1
    assert [r.status for r in result.restarts] == ["diverged", "ok"]


def test_restarts_batched_equal_restarts_one_by_one(smooth_data):
    # validation stops end the restarts at different epochs: each keeps its own mu and state
    data = smooth_data(n_train=120, noise=0.2, seed=5)
    trainer = LMTrainer(LMConfig(epochs=80, max_fail=3, chunk_rows=50))
    theta = initial_parameters_batch(ParameterLayout.of(ARCH), "nguyen_widrow", 9, 4)
    batched = trainer.train_from(ARCH, data, theta, seed=9)
    assert len({r.epochs for r in batched.restarts}) > 1
    for i in range(4):
        alone = trainer.train_from(ARCH, data, theta[i : i + 1], seed=9, restart_ids=[i])
        a, b = batched.restarts[i], alone.restarts[0]
        assert (a.epochs, a.stop_reason, a.best_epoch, a.train_mse, a.val_mse) == (
            b.epochs, b.stop_reason, b.best_epoch, b.train_mse, b.val_mse)
        if i == batched.best_restart:
            assert alone.network.same_as(batched.network)


def test_the_winner_is_the_best_on_validation(smooth_data):
    result = LMTrainer(LMConfig(restarts=4, epochs=40)).train(ARCH, smooth_data(noise=0.1), seed=3)
    vals = [r.val_mse for r in result.restarts]
    assert result.best_restart == int(np.argmin(vals))
    assert result.errors["val"].rmse_scaled  # computed on the returned network


def test_without_validation_training_runs_to_the_end(smooth_data):
    result = LMTrainer(LMConfig(epochs=25, max_fail=1)).train(ARCH, smooth_data(n_val=0), seed=0)
    assert result.stop_reason == "epochs" and result.epochs == 25
    assert result.errors["val"] is None and result.history.val_mse == ()
    assert result.best_epoch == result.epochs


def test_chunked_accumulation_matches_one_chunk(smooth_data):
    data = smooth_data(n_train=300)
    one = LMTrainer(LMConfig(epochs=15, chunk_rows=10_000)).train(ARCH, data, seed=1)
    many = LMTrainer(LMConfig(epochs=15, chunk_rows=37)).train(ARCH, data, seed=1)
    assert np.allclose(one.history.train_mse, many.history.train_mse, rtol=1e-8)


def test_float32_trains_too(smooth_data):
    result = LMTrainer(LMConfig(epochs=30, dtype="float32")).train(ARCH, smooth_data(), seed=1)
    assert result.status == "ok" and result.history.train_mse[-1] < 0.01


def test_a_linear_network_is_solved_in_one_step():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(50, 3))
    y = x @ np.array([[1.0, -2.0], [0.5, 0.0], [3.0, 1.0]]) + [0.1, -0.2]
    data = TrainingData.from_arrays(("Fy", "Mz", "Fz"), ("alpha", "mu"), (x, y))
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"))
    result = LMTrainer(LMConfig(epochs=50)).train(arch, data, seed=0)
    # the damped first step is almost the least-squares solution; then min_grad stops it
    assert result.history.train_mse[1] < 1e-7 * result.history.train_mse[0]
    assert result.stop_reason == "min_grad" and result.epochs <= 4
    assert result.errors["train"].max_abs["alpha"] < 1e-6


@pytest.mark.slow
def test_1e5_rows_fit_in_memory_by_chunks(smooth_data):
    import resource

    data = smooth_data(n_train=100_000, n_val=0, n_test=0)
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (32, 8), ("tanh", "tanh"))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    result = LMTrainer(LMConfig(epochs=3, restarts=2)).train(arch, data, seed=0)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert result.status == "ok" and result.epochs == 3
    assert grown_mb < 1024  # a dense J would be 2e5 x 490 x 8 B = 0.8 GB per restart
    assert torch.get_num_threads() >= 1


def test_restart_groups_change_speed_not_results(smooth_data):
    from ga_nas.config.training import AdamConfig
    from ga_nas.training import AdamTrainer

    data = smooth_data(n_train=100, noise=0.2)
    for cls, cfg in ((LMTrainer, LMConfig(epochs=30, restarts=4, max_fail=3)),
                     (AdamTrainer, AdamConfig(epochs=20, restarts=4, batch_size=16))):
        results = [cls(cfg.model_copy(update={"restart_batch": g})).train(ARCH, data, seed=6) for g in (1, 3, 4)]
        for other in results[1:]:
            assert other.network.same_as(results[0].network)
            assert [r.to_dict() for r in other.restarts] == [r.to_dict() for r in results[0].restarts]
