from __future__ import annotations

import math

import numpy as np
import pytest

from ga_nas.errors import DataError
from ga_nas.fitness import ACCURACY_MEASURES, accuracy, inverse_mse, inverse_nrmse, nrmse, r2


def test_nrmse_is_rmse_over_target_std_per_output():
    assert nrmse([0.1, 0.5], [0.2, 0.5]).tolist() == [0.5, 1.0]
    assert nrmse(0.3, 0.6).tolist() == [0.5]


def test_known_values_of_every_measure():
    rmse, std = [0.1, 0.5], [0.2, 0.5]  # NRMSE 0.5 and 1.0
    assert inverse_nrmse(rmse, std) == pytest.approx(1 / (1 + 0.75))
    assert inverse_mse(rmse, std) == pytest.approx(1 / (1 + (0.25 + 1.0) / 2))
    assert r2(rmse, std) == pytest.approx(((1 - 0.25) + (1 - 1.0)) / 2)
    assert accuracy("inverse_nrmse", rmse, std) == inverse_nrmse(rmse, std)
    assert set(ACCURACY_MEASURES) == {"inverse_nrmse", "inverse_mse", "r2"}


def test_r2_equals_the_coefficient_of_determination_of_actual_predictions():
    rng = np.random.default_rng(0)
    y = rng.normal(size=(500, 2)) * [1.0, 30.0] + [0.0, 100.0]
    prediction = y + rng.normal(size=y.shape) * [0.3, 12.0]
    rmse = np.sqrt(((prediction - y) ** 2).mean(axis=0))
    std = y.std(axis=0)  # ddof = 0
    sse = ((prediction - y) ** 2).sum(axis=0)
    sst = ((y - y.mean(axis=0)) ** 2).sum(axis=0)
    assert r2(rmse, std) == pytest.approx(float(np.mean(1 - sse / sst)), rel=1e-12)


def test_measures_are_invariant_to_affine_scaling_of_an_output():
    rmse, std = np.array([0.2, 3.0]), np.array([0.5, 7.0])
    scale = np.array([4.0, 0.01])
    for measure in ACCURACY_MEASURES:
        assert accuracy(measure, rmse * scale, std * scale) == pytest.approx(accuracy(measure, rmse, std))


def test_perfect_fit_scores_one_and_bounds_hold():
    for measure in ACCURACY_MEASURES:
        assert accuracy(measure, [0.0, 0.0], [1.0, 2.0]) == 1.0
        assert 0.0 <= accuracy(measure, [5.0, 0.1], [1.0, 2.0]) <= 1.0


def test_r2_is_floored_at_zero():
    assert r2([2.0], [1.0]) == 0.0  # worse than predicting the mean


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_diverged_networks_score_zero(bad):
    for measure in ACCURACY_MEASURES:
        assert accuracy(measure, [0.1, bad], [1.0, 1.0]) == 0.0


def test_constant_validation_target_is_a_data_error():
    with pytest.raises(DataError, match="output 1 has standard deviation 0.0"):
        inverse_nrmse([0.1, 0.1], [1.0, 0.0])


def test_shape_and_sign_errors():
    with pytest.raises(ValueError, match="equal-length"):
        inverse_nrmse([0.1, 0.2], [1.0])
    with pytest.raises(ValueError, match=">= 0"):
        inverse_nrmse([-0.1], [1.0])
    with pytest.raises(ValueError, match="unknown accuracy measure 'mae'"):
        accuracy("mae", [0.1], [1.0])
