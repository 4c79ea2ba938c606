from __future__ import annotations

import pytest

from ga_nas.config.training import AdamConfig, LMConfig, parse_training_config
from ga_nas.errors import ConfigError
from ga_nas.training import AdamTrainer, LMTrainer, make_trainer


def test_lm_defaults_are_trainlms():
    cfg = LMConfig()
    assert (cfg.mu, cfg.mu_dec, cfg.mu_inc, cfg.mu_max) == (1e-3, 0.1, 10.0, 1e10)
    assert (cfg.epochs, cfg.goal, cfg.min_grad, cfg.max_fail) == (1000, 0.0, 1e-7, 6)
    assert (cfg.device, cfg.dtype, cfg.scaling, cfg.restarts) == ("cpu", "float64", "minmax", 1)


def test_kind_picks_the_trainer():
    assert isinstance(make_trainer({"kind": "adam", "learning_rate": 0.1}), AdamTrainer)
    assert isinstance(make_trainer({"epochs": 5}), LMTrainer)  # lm by default
    assert isinstance(make_trainer(None), LMTrainer)
    assert make_trainer(AdamConfig(patience=3)).config.patience == 3


@pytest.mark.parametrize(
    "data, message",
    [
        ({"kind": "lm", "learning_rate": 0.1}, "training.learning_rate: unknown key"),
        ({"kind": "adam", "mu": 0.1}, "training.mu: unknown key"),
        ({"kind": "lm", "mu_inc": 0.5}, "training.mu_inc: Input should be greater than 1"),
        ({"kind": "lm", "epochs": 0}, "training.epochs"),
        ({"kind": "lm", "mu": 1e11}, "below mu_max"),
        ({"kind": "sgd"}, "training"),
        ({"kind": "adam", "device": "tpu"}, "cpu, cuda or cuda:N"),
        ({"kind": "lm", "scaling": "zscore"}, "training.scaling"),
    ],
)
def test_bad_settings_name_the_key(data, message):
    with pytest.raises(ConfigError, match=message):
        parse_training_config(data)


def test_configs_are_frozen():
    cfg = LMConfig()
    with pytest.raises(Exception, match="frozen"):
        cfg.mu = 1.0  # type: ignore[misc]
