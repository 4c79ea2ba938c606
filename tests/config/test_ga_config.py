"""The encoding, fitness and ga config sections, validated the way a run file is."""

from __future__ import annotations

from typing import get_args

import pytest

from ga_nas.config import StrictModel, load_config, validate
from ga_nas.config.ga import ActivationName, EncodingConfig, FitnessConfig, GaConfig
from ga_nas.encoding import ACTIVATIONS
from ga_nas.errors import ConfigError


class _Run(StrictModel):
    """The three sections as they sit in a run configuration."""

    encoding: EncodingConfig = EncodingConfig()
    fitness: FitnessConfig = FitnessConfig()
    ga: GaConfig = GaConfig()


SCHEMA_YAML = """
encoding: {select_inputs: true, hidden1: {max: 16}, hidden2: {max: 8},
           activations: {hidden: [linear, logistic, tanh], output: [linear, logistic, tanh]}}
fitness: {accuracy: inverse_nrmse, INI: 0.0, HNI1: 0.05, HNI2: 0.1}
ga: {population: 20, generations: 20, selection: {kind: tournament, size: 3}, elitism: 1,
     crossover: {kind: one_point, prob: 0.8}, mutation: {bit_prob: 0.05}, immigrants: 0.1,
     stop: {fitness_goal: null, stagnation: null}}
"""


def test_the_documented_schema_loads_and_equals_the_defaults(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text(SCHEMA_YAML)
    run = load_config(path, _Run)
    assert run == _Run()
    assert run.ga.n_immigrants == 2 and run.ga.n_offspring == 17
    assert run.encoding.hidden1.min == 0 and run.encoding.code == "binary"


def test_activation_names_match_the_architecture():
    assert set(get_args(ActivationName)) == set(ACTIVATIONS)


def test_other_kinds_and_overrides(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text("ga: {selection: {kind: rank}, crossover: {kind: uniform}}\n")
    run = load_config(path, _Run, ["ga.selection.pressure=2", "ga.stop.stagnation=5", "encoding.code=gray"])
    assert run.ga.selection.kind == "rank" and run.ga.selection.pressure == 2.0
    assert run.ga.crossover.kind == "uniform" and run.ga.crossover.swap_prob == 0.5
    assert run.ga.stop.stagnation == 5 and run.encoding.code == "gray"


@pytest.mark.parametrize(
    "yaml_text, expected",
    [
        ("ga: {populaton: 20}", r"ga\.populaton: unknown key"),
        ("ga: {population: 1}", r"ga\.population: .*greater than or equal to 2 \(got 1\)"),
        ("ga: {generations: 0}", r"ga\.generations: .*greater than or equal to 1"),
        ("fitness: {HNI1: -0.05}", r"fitness\.HNI1: .*greater than or equal to 0 \(got -0\.05\)"),
        ("fitness: {INI: .nan}", r"fitness\.INI: .*finite"),
        ("fitness: {accuracy: mae}", r"fitness\.accuracy: .*'inverse_nrmse', 'inverse_mse' or 'r2'"),
        (
            "ga: {population: 10, elitism: 10}",
            r"ga\.elitism: .*smaller than ga\.population \(10\) \(got 10\)",
        ),
        ("ga: {elitism: -1}", r"ga\.elitism: .*greater than or equal to 0"),
        ("ga: {population: 10, elitism: 5, immigrants: 0.6}", r"ga\.immigrants: .*6 immigrants and 5 elites"),
        (
            "encoding: {activations: {hidden: [tanh, relu]}}",
            r"encoding\.activations\.hidden\.1: .*'tanh' \(got 'relu'\)",
        ),
        ("encoding: {activations: {output: []}}", r"encoding\.activations\.output: .*at least 1 item"),
        (
            "encoding: {activations: {output: [tanh, tanh]}}",
            r"encoding\.activations\.output: .*repeated: tanh",
        ),
        ("encoding: {hidden1: {max: -1}}", r"encoding\.hidden1\.max: .*greater than or equal to 0"),
        ("encoding: {hidden1: {min: 4, max: 3}}", r"encoding\.hidden1\.max: .*must be >= min \(4\)"),
        ("encoding: {hidden2: {min: 1}}", r"encoding\.hidden2\.max: Field required"),
        ("ga: {selection: {kind: best}}", r"ga\.selection: .*'best'.*'tournament', 'roulette', 'rank'"),
        (
            "ga: {selection: {kind: tournament, size: 0}}",
            r"ga\.selection\.size: .*greater than or equal to 1",
        ),
        (
            "ga: {selection: {kind: rank, pressure: 2.5}}",
            r"ga\.selection\.pressure: .*less than or equal to 2",
        ),
        ("ga: {crossover: {kind: one_point, prob: 1.2}}", r"ga\.crossover\.prob: .*less than or equal to 1"),
        ("ga: {mutation: {bit_prob: -0.1}}", r"ga\.mutation\.bit_prob: .*greater than or equal to 0"),
        ("ga: {stop: {stagnation: 0}}", r"ga\.stop\.stagnation: .*greater than or equal to 1"),
    ],
)
def test_bad_configs_name_the_key(tmp_path, yaml_text, expected):
    path = tmp_path / "run.yaml"
    path.write_text(yaml_text + "\n")
    with pytest.raises(ConfigError, match=expected) as info:
        load_config(path, _Run)
    assert str(path) in str(info.value)


def test_validate_without_a_file_names_the_key():
    with pytest.raises(ConfigError, match=r"^ga\.elitism: "):
        validate(_Run, {"ga": {"population": 2, "elitism": 2}})
