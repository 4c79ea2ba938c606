"""Unknown keys: the nearest allowed key (difflib) and the section's allowed keys; --set named."""

from __future__ import annotations

import re

import pytest

from ga_nas.cli.app import flag_of
from ga_nas.config import load_config
from ga_nas.config.run import RunConfig
from ga_nas.config.suggest import allowed_keys, unknown_key_message
from ga_nas.errors import ConfigError

BASE = "name: x\nseed: 1\ndata: {path: d.csv, inputs: [a], outputs: [b]}\nencoding: {hidden1: {max: 2}, hidden2: {max: 0}}\n"


@pytest.mark.parametrize(
    "extra, key, suggestion",
    [
        ("ga: {populaton: 4}", "ga.populaton", "population"),
        ("training: {kind: adam, lerning_rate: 0.1}", "training.lerning_rate", "learning_rate"),
        ("training: {epohcs: 3}", "training.epohcs", "epochs"),
        ("ga: {selection: {kind: rank, presure: 1.2}}", "ga.selection.presure", "pressure"),
        ("runner: {worker: 2}", "runner.worker", "workers"),
    ],
)
def test_a_misspelt_key_suggests_the_right_one(tmp_path, extra, key, suggestion):
    path = tmp_path / "c.yaml"
    path.write_text(BASE + extra + "\n")
    with pytest.raises(ConfigError) as info:
        load_config(path, RunConfig)
    message = str(info.value)
    assert f"{key}: unknown key; did you mean {suggestion!r}?" in message
    assert str(path) in message and "allowed here:" in message


def test_the_allowed_keys_follow_the_kind_of_a_union():
    data = {"training": {"kind": "adam"}, "ga": {"selection": {"kind": "rank"}}}
    adam = allowed_keys(RunConfig, ["training"], data)
    assert "learning_rate" in adam and "mu_max" not in adam
    assert allowed_keys(RunConfig, ["ga", "selection"], data) == ["kind", "pressure"]
    # no kind given: the union's default kind (lm, tournament)
    assert "mu_max" in allowed_keys(RunConfig, ["training"], {"training": {}})
    assert allowed_keys(RunConfig, ["ga", "selection"], {"ga": {"selection": {}}}) == ["kind", "size"]
    assert allowed_keys(RunConfig, ["nothing"], {}) is None


def test_no_suggestion_for_a_key_like_none_of_them():
    message = unknown_key_message("zzzz", ["population", "generations"])
    assert "did you mean" not in message and "allowed here: population, generations" in message


def test_a_bad_set_is_blamed_on_the_set_not_the_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(BASE)
    with pytest.raises(ConfigError) as info:
        load_config(path, RunConfig, ["ga.populaton=4"])
    message = info.value.render(flag_of)  # as the command line shows it
    assert message.startswith("--set ga.populaton=4: ga.populaton: unknown key; did you mean 'population'?")
    assert str(path) not in message
    assert str(info.value).startswith("'overrides' ga.populaton=4: ")  # as Python shows it
    with pytest.raises(ConfigError) as info:
        load_config(path, RunConfig, ["ga.population=1"])
    assert re.match(r"^--set ga.population=1: ga.population: Input should be greater", info.value.render(flag_of))
    # a problem of the file itself still names the file
    path.write_text(BASE + "ga: {population: 1}\n")
    with pytest.raises(ConfigError, match=rf"^{path}: ga.population"):
        load_config(path, RunConfig, ["ga.generations=2"])
