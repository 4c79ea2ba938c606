"""Pasterkamp (1997) Sec. 4.3.3 on the thesis's terms: the inverse mapping (Fy, Mz) -> mu of the
TVD3 Magic Formula at Fz = 4000 N, alpha in (0, 0.25] rad, mu in (0, 1.2]; 100 random training
points, a regular test grid, no validation set; a 2-5-2-1 network with sigmoid hidden layers (30
parameters). The thesis reports an error standard deviation of 0.0038 (train) and 0.0138 (test).
With 5 LM restarts the test std is 0.0113-0.0192 over seeds 0-9 (bench/inverse_mapping.py,
docs/benchmarks.md); seeds 0-2 give 0.0171, 0.0156, 0.0163."""

from __future__ import annotations

from pathlib import Path

import pytest

from ga_nas.config.training import LMConfig
from ga_nas.encoding import Architecture
from ga_nas.training import LMTrainer, TrainingData

SPEC = Path(__file__).resolve().parents[2] / "configs" / "datasets" / "thesis_inverse_mapping.yaml"
THESIS_TEST_STD = 0.0138
THESIS_TRAIN_STD = 0.0038


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_5_2_network_comes_near_the_thesis_on_the_test_grid(seed):
    from ga_nas.datasets.make import load_dataset_spec, make_dataset

    frame, _ = make_dataset(load_dataset_spec(SPEC), spec_path=SPEC)
    data = TrainingData.from_frame(frame, ["Fy", "Mz"], ["mu"])
    assert (data.train.n, data.val.n, data.test.n) == (100, 0, 240)
    arch = Architecture(("Fy", "Mz"), ("mu",), (5, 2), ("logistic", "logistic"), "linear")
    assert arch.n_params == 30
    result = LMTrainer(LMConfig(restarts=5, epochs=1000)).train(arch, data, seed=seed)
    test_std = result.errors["test"].error_std["mu"]
    train_std = result.errors["train"].error_std["mu"]
    print(f"seed {seed}: train std {train_std:.4f}, test std {test_std:.4f}")
    assert train_std <= THESIS_TRAIN_STD * 1.05
    assert test_std <= 1.5 * THESIS_TEST_STD  # 0.0207: within half again of the thesis
