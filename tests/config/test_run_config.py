"""The run config: the contract's shorthands and cross-field rules."""

from __future__ import annotations

import pytest

from ga_nas.config import validate
from ga_nas.config.run import RunConfig
from ga_nas.errors import ConfigError

BASE = {
    "name": "x", "seed": 1,
    "data": {"path": "d.csv", "inputs": ["Fy", "Mz"], "outputs": ["mu"]},
    "encoding": {"hidden1": {"max": 4}, "hidden2": {"max": 2}},
}


def config(**data_changes):
    doc = {**BASE, "data": {**BASE["data"], **data_changes}}
    return validate(RunConfig, doc, "c.yaml")


def test_split_shorthands_of_the_contract():
    assert config(split={"column": "split"}).data.split.kind == "column"
    assert config(split={"fractions": [0.7, 0.15, 0.15]}).data.split.fractions == (0.7, 0.15, 0.15)
    assert config(split={"kind": "by_value", "column": "Fz", "test": [4000]}).data.split.test == [4000]


def test_bad_fractions_name_the_users_key():
    with pytest.raises(ConfigError, match=r"c\.yaml: data\.split\.fractions: .*sum to 1"):
        config(split={"fractions": [0.7, 0.15, 0.1]})


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"path": None}, "exactly one of data.path or data.generate"),
        ({"inputs": ["Fy", "Fy"]}, "lists Fy more than once"),
        ({"inputs": ["Fy", "mu"]}, "both an input and an output"),
        ({"every": 0}, "data.every"),
    ],
)
def test_data_section_rules(changes, message):
    with pytest.raises(ConfigError, match=message):
        config(**changes)


def test_scaling_lives_under_data():
    doc = {**BASE, "data": {**BASE["data"], "scaling": "standard"}, "training": {"epochs": 5}}
    cfg = validate(RunConfig, doc)
    assert cfg.trainer_config().scaling == "standard" and cfg.training.kind == "lm"
    doc["training"] = {"kind": "lm", "scaling": "minmax"}
    with pytest.raises(ConfigError, match="contradicts data.scaling"):
        validate(RunConfig, doc)


def test_generate_takes_a_spec_file_and_inlines_it(tmp_path, monkeypatch):
    from testpaths import REPO_ROOT

    monkeypatch.chdir(REPO_ROOT)
    doc = {**BASE, "data": {"generate": "configs/datasets/tvd3_sweeps.yaml", "inputs": ["Fy", "Mz"], "outputs": ["mu"]}}
    cfg = validate(RunConfig, doc)
    assert cfg.data.generate.name == "tvd3_sweeps"
    doc["data"]["generate"] = "configs/datasets/manoeuvres_small.yaml"
    assert type(validate(RunConfig, doc).data.generate).__name__ == "ManoeuvreDatasetSpec"
