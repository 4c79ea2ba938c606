"""A training paused at its epoch cap and continued equals the straight training, bit for bit
(ga_nas/training/resume.py; issue 22: a promoted member continues its training, not only its weights)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from ga_nas.config.training import AdamConfig, LMConfig
from ga_nas.errors import TrainingError
from ga_nas.testing.trainer_contract import ARCH, smooth_training_data
from ga_nas.training import make_trainer
from ga_nas.training.resume import TrainingState

DATA = smooth_training_data(n_train=150, n_val=40, n_test=20, seed=7)
NO_VAL = smooth_training_data(n_train=150, n_val=0, n_test=0, seed=7)


@pytest.fixture(autouse=True)
def _one_thread():
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def _train(config, epochs, data=DATA, state=None):
    trainer = make_trainer(config.model_copy(update={"epochs": epochs}))
    return trainer.train(ARCH, data, seed=3) if state is None else trainer.resume(ARCH, data, state)


def _through_json(state):
    return TrainingState.from_json(json.loads(json.dumps(state.to_json(), allow_nan=False)))


def _same(a, b):
    """Every figure of two results but the clock's."""
    assert np.array_equal(a.network.parameters(), b.network.parameters())
    assert (a.status, a.stop_reason, a.epochs, a.best_epoch, a.best_restart) == (
        b.status, b.stop_reason, b.epochs, b.best_epoch, b.best_restart)
    assert a.restarts == b.restarts and a.history == b.history
    assert {k: v and v.rmse for k, v in a.errors.items()} == {k: v and v.rmse for k, v in b.errors.items()}


CASES = {
    "lm": LMConfig(restarts=2),
    "lm, max_fail 3, 3 restarts": LMConfig(restarts=3, max_fail=3),
    "lm, float32": LMConfig(restarts=2, dtype="float32"),
    "lm, one restart per batch": LMConfig(restarts=3, restart_batch=1),
    "adam, full batch": AdamConfig(restarts=2),
    "adam, mini-batches": AdamConfig(restarts=2, batch_size=32),
    "adam, mini-batches, patience 3": AdamConfig(restarts=2, batch_size=32, patience=3, weight_decay=0.01),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize(("caps", "full"), [((5,), 40), ((2, 7, 19), 60)])
def test_a_paused_training_continued_equals_the_straight_one(name, caps, full):
    config = CASES[name]
    straight = _train(config, full)
    state = None
    for cap in caps:
        paused = _train(config, cap, state=state)
        assert paused.epochs <= cap and (paused.state is None) == (straight.epochs <= cap and all(
            r.epochs <= cap and r.stop_reason != "epochs" for r in paused.restarts))
        if paused.state is None:  # every restart ended on its own rules before the cap
            _same(paused, straight)
            return
        state = _through_json(paused.state)
        assert state.epochs_run == sum(r.epochs for r in paused.restarts)
    _same(_train(config, full, state=state), straight)


def test_without_a_validation_split_too():
    for config in (LMConfig(restarts=2), AdamConfig(restarts=2, batch_size=50)):
        straight = _train(config, 30, NO_VAL)
        paused = _train(config, 6, NO_VAL)
        assert paused.state is not None
        _same(_train(config, 30, NO_VAL, _through_json(paused.state)), straight)


def test_restarts_that_ended_before_the_cap_stay_as_they_ended():
    """max_fail 2 stops some restarts early: those stay ended (no weights to continue), the
    others continue; the winner is chosen over all of them, as the straight training does."""
    config = LMConfig(restarts=4, max_fail=2)
    cap = next(c for c in range(2, 40) if (lambda r: 0 < sum(x.stop_reason == "epochs" for x in r.restarts) < 4)(
        _train(config, c)))
    paused = _train(config, cap)
    ended = [r for r in paused.state.restarts if not r.paused]
    assert ended and all(r.theta is None and r.optimiser == {} and r.reason == "max_fail" for r in ended)
    _same(_train(config, 200, state=paused.state), _train(config, 200))


def test_a_complete_training_has_no_state_and_the_epochs_spent_add_up():
    config = LMConfig(restarts=2)
    full = _train(config, 200)
    assert full.state is None  # nothing paused: the cap was not reached
    paused = _train(config, 4)
    rest = _train(config, 200, state=paused.state)
    assert rest.state is None
    assert paused.state.epochs_run + (sum(r.epochs for r in rest.restarts) - paused.state.epochs_run) == sum(
        r.epochs for r in full.restarts)


def test_the_state_holds_the_optimisers_own_state():
    lm = _train(LMConfig(restarts=1), 3).state.restarts[0]
    assert set(lm.optimiser) == {"mu", "sse", "vperf"} and lm.theta.shape == lm.best_theta.shape
    adam = _train(AdamConfig(restarts=1, batch_size=32), 3).state.restarts[0]
    assert set(adam.optimiser) == {"m", "v", "steps", "shuffler"} and adam.optimiser["steps"] == 3 * 5
    assert adam.optimiser["shuffler"].dtype == np.uint8 and np.any(adam.optimiser["m"] != 0)


def test_a_state_of_another_trainer_or_network_is_refused():
    state = _train(LMConfig(restarts=1), 3).state
    with pytest.raises(TrainingError, match="a lm training of .* this is a adam trainer"):
        make_trainer(AdamConfig(epochs=9)).resume(ARCH, DATA, state)
    from ga_nas.encoding import Architecture

    other = Architecture(ARCH.inputs, ARCH.outputs, (3,), ("tanh",), "linear")
    with pytest.raises(TrainingError, match="has 17"):
        make_trainer(LMConfig(epochs=9)).resume(other, DATA, state)


@pytest.mark.parametrize(
    ("damage", "message"),
    [(lambda d: d.pop("format"), "not a ga-nas-training-state document"),
     (lambda d: d.update(restarts=[]), "restarts must be a non-empty list"),
     (lambda d: d["restarts"][0].pop("best_theta"), r"restarts\[0\]: missing or malformed field"),
     (lambda d: d["restarts"][0].update(theta={"f8": "%%%"}), r"restarts\[0\]\.theta: not base64"),
     (lambda d: d["restarts"][0].update(epochs=-1), "epochs = -1; expected an integer >= 0"),
     (lambda d: d["restarts"][0].update(theta={"f8": "AAAAAAAAAAA="}), "do not have n_params"),
     (lambda d: d["restarts"][0]["optimiser"].update(mu={"f": "AAAA"}), "is not one float64"),
     (lambda d: d["restarts"][0]["optimiser"].update(mu={"x": 1}), "expected one of")],
)
def test_a_damaged_state_is_refused_naming_the_field(damage, message):
    doc = _train(LMConfig(restarts=1), 3).state.to_json()
    damage(doc)
    with pytest.raises(TrainingError, match=message):
        TrainingState.from_json(doc, where="the state")
