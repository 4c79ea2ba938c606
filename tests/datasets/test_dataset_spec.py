"""The dataset spec models: shorthands, bounds, and errors that name the key."""

from __future__ import annotations

import copy

import pytest

from ga_nas.config import validate
from ga_nas.config.dataset import DatasetSpec
from ga_nas.config.distributions import MAX_ROWS, Distribution, Values
from ga_nas.config.splits import ByValueSplit, FixedSplit, RandomSplit
from ga_nas.errors import ConfigError

BASE = {
    "name": "t",
    "seed": 3,
    "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3"},
    "parts": [
        {
            "name": "train",
            "kind": "random",
            "n": 10,
            "alpha": {"uniform": [0.0, 0.25]},
            "Fz": 4000,
            "friction": {"uniform": [0.1, 1.2]},
        },
        {"name": "test", "kind": "grid", "alpha": {"linspace": [0.01, 0.25, 5]}, "Fz": [2000, 4000], "split": "test"},
        {"kind": "sweep", "alpha": [-0.2, 0.2], "n": 11, "Fz": [2000, 6000], "friction": [1.0, 0.3]},
    ],
}


def spec_with(change) -> dict:
    data = copy.deepcopy(BASE)
    change(data)
    return data


def error_of(change) -> str:
    with pytest.raises(ConfigError) as info:
        validate(DatasetSpec, spec_with(change), "spec.yaml")
    return str(info.value)


def test_shorthands_and_defaults():
    spec = validate(DatasetSpec, BASE)
    train, test, sweep = spec.parts
    assert train.Fz == Distribution(constant=4000.0)
    assert train.gamma.constant == 0.0 and train.kappa.constant == 0.0
    assert test.split == FixedSplit(kind="fixed", label="test")
    assert test.Fz == Values(values=[2000.0, 4000.0])
    assert spec.split == RandomSplit(kind="random", fractions=(0.7, 0.15, 0.15))
    assert spec.part_names == ["train", "test", "sweep"]
    assert [p.n_rows for p in spec.parts] == [10, 5 * 2, (2 * 11 - 1) * 2 * 2]
    assert spec.n_rows == 10 + 10 + 84


def test_resolved_dump_loads_back_to_the_same_spec():
    spec = validate(DatasetSpec, BASE)
    dumped = spec.model_dump(mode="json")
    assert dumped["parts"][0]["Fz"] == 4000.0  # constants dump compactly
    assert dumped["parts"][1]["alpha"] == {"linspace": [0.01, 0.25, 5]}
    assert validate(DatasetSpec, dumped) == spec


@pytest.mark.parametrize(
    ("change", "key", "text"),
    [
        (lambda d: d["parts"][0].update(alpha={"uniform": [0.3, 0.1]}), "parts.0.alpha.uniform", "min 0.3 > max 0.1"),
        (lambda d: d["parts"][0].update(Fz={"loguniform": [6000, 2000]}), "parts.0.Fz.loguniform", "min 6000"),
        (lambda d: d["parts"][1].update(alpha={"linspace": [0.25, 0.0, 5]}), "parts.1.alpha.linspace", "min 0.25 > max"),
        (lambda d: d["parts"][2].update(alpha=[0.2, -0.2]), "parts.2.alpha", "min 0.2 > max -0.2"),
        (lambda d: d["parts"][0].update(alpha={"normal": {"mean": 0, "std": 1, "min": 1, "max": 0}}),
         "parts.0.alpha.normal", "min 1"),
    ],
)
def test_reversed_ranges_are_refused_naming_the_key(change, key, text):
    message = error_of(change)
    assert message.startswith("spec.yaml: ")
    assert f"{key}:" in message and text in message


def test_unknown_keys_are_named():
    assert "parts.0.alpah: unknown key" in error_of(lambda d: d["parts"][0].update(alpah=0.1))
    assert "nosie: unknown key" in error_of(lambda d: d.update(nosie={}))
    assert "tyre.tyr: unknown key" in error_of(lambda d: d["tyre"].update(tyr="x"))


@pytest.mark.parametrize(
    ("change", "key", "text"),
    [
        (lambda d: d["parts"][0].update(Fz={"uniform": [-100, 4000]}), "parts.0.Fz", "(0, inf) N"),
        (lambda d: d["parts"][0].update(Fz={"normal": {"mean": 4000, "std": 100}}), "parts.0.Fz", "min and max"),
        (lambda d: d["parts"][1].update(friction=[0.0, 1.0]), "parts.1.friction", "(0, inf)"),
        (lambda d: d["parts"][2].update(alpha=[-2.0, 0.2]), "parts.2.alpha", "(-1.5708, 1.5708) rad"),
        (lambda d: d["parts"][2].update(kappa=-1.5), "parts.2.kappa", "[-1, inf)"),
    ],
)
def test_values_outside_the_physical_domain_are_refused(change, key, text):
    message = error_of(change)
    assert f"{key}:" in message and text in message


def test_uniform_from_zero_is_allowed_where_zero_is_not():
    # (0, 1.2] never draws the excluded lower end
    validate(DatasetSpec, spec_with(lambda d: d["parts"][0].update(friction={"uniform": [0.0, 1.2]})))


@pytest.mark.parametrize(
    ("value", "text"),
    [
        ({}, "exactly one of"),
        ({"uniform": [0, 1], "choice": [1]}, "exactly one of"),
        ([1, 2], "{choice: [...]}"),
        ({"uniform": [0.1, 0.1]}, "min < max"),
        ({"uniform": [0.0, float("inf")]}, "finite"),
        ({"normal": {"mean": 0.1, "std": 0.0}}, "greater than 0"),
        ({"normal": {"mean": 0.0, "std": 0.01, "min": 0.5, "max": 0.6}}, "mass"),
        ({"loguniform": [0.0, 0.2]}, "min > 0"),
    ],
)
def test_bad_distributions(value, text):
    assert text in error_of(lambda d: d["parts"][0].update(alpha=value))


def test_split_specs():
    spec = validate(
        DatasetSpec,
        spec_with(lambda d: d.update(split={"kind": "by_value", "column": "Fz", "test": [4000], "val_fraction": 0.2})),
    )
    assert spec.split == ByValueSplit(kind="by_value", column="Fz", test=[4000.0], val_fraction=0.2)
    assert "fractions: Value error" in error_of(lambda d: d.update(split={"kind": "random", "fractions": [0.5, 0.1, 0]}))
    assert "one of train, val, test" in error_of(lambda d: d["parts"][0].update(split="training"))
    assert "listed under both" in error_of(
        lambda d: d.update(split={"kind": "by_value", "column": "Fz", "train": [4000], "test": [4000]})
    )
    assert "at least one" in error_of(lambda d: d.update(split={"kind": "by_value", "column": "Fz"}))
    assert "no split column" in error_of(lambda d: d.update(split={"kind": "existing"}))
    assert "no split column" in error_of(lambda d: d["parts"][0].update(split={"kind": "existing"}))


def test_part_names_must_be_unique():
    assert "two parts are called 'train'" in error_of(lambda d: d["parts"][1].update(name="train"))
    assert "two parts are called 'random'" in error_of(
        lambda d: d["parts"].extend([{**d["parts"][0], "name": None}, {**d["parts"][0], "name": None}])
    )


def test_row_guard():
    message = error_of(
        lambda d: d["parts"][1].update(alpha={"linspace": [0.01, 0.2, 10_000]}, Fz={"linspace": [1000, 6000, 10_000]})
    )
    assert f"at most {MAX_ROWS:,}" in message


def test_brush_parameter_sets():
    def brush(**params):
        return spec_with(lambda d: d.update(tyre={"kind": "brush", **params}))

    validate(DatasetSpec, brush(c_p=6e6, Q=1e-3))
    validate(DatasetSpec, brush(cornering_stiffness=6e4, half_length=0.07, Fz_nominal=4000))
    for params, text in [
        ({"c_p": 6e6}, "Q is missing"),
        ({"c_p": 6e6, "Q": 1e-3, "half_length": 0.07}, "not both"),
        ({"cornering_stiffness": 6e4}, "missing half_length, Fz_nominal"),
        ({}, "give c_p and Q"),
        ({"c_p": -1.0, "Q": 1e-3}, "tyre.c_p"),
    ]:
        with pytest.raises(ConfigError) as info:
            validate(DatasetSpec, brush(**params), "spec.yaml")
        assert text in str(info.value)


def test_output_path_and_format():
    spec = validate(DatasetSpec, BASE)
    assert spec.output.resolved("t") == ("datasets/t.parquet", "parquet")
    spec = validate(DatasetSpec, spec_with(lambda d: d.update(output={"format": "csv"})))
    assert spec.output.resolved("t") == ("datasets/t.csv", "csv")
    spec = validate(DatasetSpec, spec_with(lambda d: d.update(output={"path": "out/x.csv"})))
    assert spec.output.resolved("t") == ("out/x.csv", "csv")
    assert "must end in .parquet" in error_of(lambda d: d.update(output={"path": "x.txt"}))
    assert "but format is parquet" in error_of(lambda d: d.update(output={"path": "x.csv", "format": "parquet"}))
