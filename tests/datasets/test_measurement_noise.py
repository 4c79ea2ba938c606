"""Measurement noise and bias: only the named columns, the right size, reproducible from the seed."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ga_nas.config.dataset import Bias, GaussianNoise
from ga_nas.datasets.noise import apply_measurement_errors, resolve_measurement_errors
from ga_nas.errors import ConfigError
from ga_nas.streams import derive

N = 20_000


@pytest.fixture
def clean() -> pd.DataFrame:
    x = np.linspace(0.0, 1.0, N)
    return pd.DataFrame(
        {
            "alpha": 0.25 * x,
            "Fz": np.full(N, 4000.0),
            "Fy": -5000.0 * np.sin(3 * x),
            "Mz": 80.0 * x * (1 - x),
            "mu": 0.1 + 1.1 * x[::-1],
            "split": np.where(x < 0.7, "train", "test"),
        }
    )


def noisy(frame, noise=None, bias=None, seed=7):
    noise = {k: GaussianNoise.model_validate(v) for k, v in (noise or {}).items()}
    bias = {k: Bias.model_validate(v) for k, v in (bias or {}).items()}
    errors = resolve_measurement_errors(frame, noise, bias, source="spec.yaml")
    return apply_measurement_errors(frame, errors, derive(seed, 1)), errors


def test_only_the_named_columns_change(clean):
    out, _ = noisy(clean, noise={"Fy": {"std": 20}}, bias={"Mz": 0.5})
    for name in ("alpha", "Fz", "mu", "split"):
        pd.testing.assert_series_equal(out[name], clean[name])
    assert not np.array_equal(out["Fy"], clean["Fy"])
    assert np.array_equal(out["Mz"], clean["Mz"] + 0.5)
    assert clean["Fy"].iloc[0] == 0.0  # the input frame is left alone


def test_absolute_and_relative_std(clean):
    out, errors = noisy(clean, noise={"Fy": {"std": 20}, "Mz": {"std": 0.01, "relative": True}})
    span = clean["Mz"].max() - clean["Mz"].min()  # 20
    assert errors["Fy"].std == 20.0 and errors["Mz"].std == pytest.approx(0.01 * span)
    d_fy = out["Fy"] - clean["Fy"]
    d_mz = out["Mz"] - clean["Mz"]
    # standard error of a sample std: std / sqrt(2 N) = 0.5 % of the std
    assert d_fy.std() == pytest.approx(20.0, rel=0.03) and abs(d_fy.mean()) < 3 * 20 / np.sqrt(N)
    assert d_mz.std() == pytest.approx(0.01 * span, rel=0.03)


def test_relative_bias(clean):
    out, errors = noisy(clean, bias={"Fy": {"value": 0.01, "relative": True}})
    span = clean["Fy"].max() - clean["Fy"].min()
    assert errors["Fy"].bias == pytest.approx(0.01 * span)
    assert np.allclose(out["Fy"] - clean["Fy"], 0.01 * span, rtol=0, atol=1e-9)


def test_same_seed_same_noise_other_seed_other_noise(clean):
    a, _ = noisy(clean, noise={"Fy": {"std": 20}}, seed=7)
    b, _ = noisy(clean, noise={"Fy": {"std": 20}}, seed=7)
    c, _ = noisy(clean, noise={"Fy": {"std": 20}}, seed=8)
    pd.testing.assert_frame_equal(a, b)
    assert not np.array_equal(a["Fy"], c["Fy"])


def test_noise_on_another_column_leaves_this_columns_noise_alone(clean):
    a, _ = noisy(clean, noise={"Fy": {"std": 20}})
    b, _ = noisy(clean, noise={"Fy": {"std": 20}, "Mz": {"std": 1}, "Fz": {"std": 10}})
    assert np.array_equal(a["Fy"], b["Fy"])
    # and columns do not share their draws
    assert not np.allclose((b["Mz"] - clean["Mz"]) / 1, (b["Fz"] - clean["Fz"]) / 10)


@pytest.mark.parametrize(
    ("noise", "bias", "text"),
    [
        ({"Fyy": {"std": 1}}, {}, "noise.Fyy: the dataset has no column 'Fyy'"),
        ({}, {"split": 1.0}, "bias.split: column 'split' holds labels"),
        ({"Fz": {"std": 0.01, "relative": True}}, {}, "noise.Fz: relative to the range of 'Fz', but its values do not vary"),
    ],
)
def test_bad_columns_are_named(clean, noise, bias, text):
    with pytest.raises(ConfigError) as info:
        noisy(clean, noise=noise, bias=bias)
    assert str(info.value).startswith("spec.yaml: ") and text in str(info.value)
