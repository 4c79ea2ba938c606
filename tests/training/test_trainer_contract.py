"""Every registered trainer keeps the trainer contract (ga_nas.testing.trainer_contract)."""

from __future__ import annotations

import pytest

from ga_nas.config.training import AdamConfig, LMConfig
from ga_nas.testing.trainer_contract import TrainerContract
from ga_nas.training import TRAINERS, make_trainer

CONFIGS = {
    "lm": LMConfig(epochs=30, restarts=3),
    "adam": AdamConfig(epochs=60, restarts=3, learning_rate=0.02),
}


def test_every_registered_trainer_is_in_the_contract_suite():
    assert set(CONFIGS) == set(TRAINERS)


class TestBuiltinTrainers(TrainerContract):
    @pytest.fixture(params=sorted(CONFIGS))
    def trainer(self, request):
        return make_trainer(CONFIGS[request.param])
