"""With the outputs scaled into the range of the output activation (Sec. 4.3.5) a logistic, a
tanh and a linear output learn the inverse mapping of Sec. 4.3.3 about equally well. Before,
with every output scaled to [-1, 1], the logistic output could not reach the lower half of
its targets (test RMSE of mu 0.22 against 0.014 linear)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ga_nas.config.training import LMConfig
from ga_nas.encoding import Architecture
from ga_nas.training import LMTrainer, TrainingData

SPEC = Path(__file__).resolve().parents[2] / "configs" / "datasets" / "thesis_inverse_mapping.yaml"


@pytest.mark.slow
def test_logistic_tanh_and_linear_outputs_reach_a_test_rmse_within_a_factor_2():
    from ga_nas.datasets.make import load_dataset_spec, make_dataset

    frame, _ = make_dataset(load_dataset_spec(SPEC), spec_path=SPEC)
    data = TrainingData.from_frame(frame, ["Fy", "Mz"], ["mu"])
    rmse = {}
    for output in ("linear", "tanh", "logistic"):
        arch = Architecture(("Fy", "Mz"), ("mu",), (8,), ("logistic",), output)
        result = LMTrainer(LMConfig(restarts=12, epochs=100)).train(arch, data, seed=2)
        rmse[output] = result.errors["test"].rmse["mu"]
        assert result.network.output_scaler.range == {"linear": (-1, 1), "tanh": (-0.8, 0.8), "logistic": (0.1, 0.9)}[output]
    print(rmse)
    assert max(rmse.values()) <= 2.0 * min(rmse.values()), rmse
    assert max(rmse.values()) < 0.05  # all three learn it (the old logistic output: 0.22)
