from __future__ import annotations

from typing import Literal

import pytest
from pydantic import Field

from ga_nas.config import StrictModel, apply_overrides, load_config
from ga_nas.errors import ConfigError


class _Lm(StrictModel):
    kind: Literal["lm"] = "lm"
    epochs: int = Field(100, ge=1)


class _Adam(StrictModel):
    kind: Literal["adam"]
    lr: float = Field(1e-3, gt=0)


class _Ga(StrictModel):
    population: int = Field(20, ge=2)


class _Cfg(StrictModel):
    name: str
    ga: _Ga = _Ga()
    training: _Lm | _Adam = Field(default_factory=_Lm, discriminator="kind")


def test_overrides_nested_and_yaml_values():
    data = apply_overrides({"ga": {"population": 3}}, ["ga.population=30", "training.kind=adam", "x.y=[1, 2]"])
    assert data == {"ga": {"population": 30}, "training": {"kind": "adam"}, "x": {"y": [1, 2]}}


def test_override_needs_equals_sign():
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        apply_overrides({}, ["ga.population"])


def test_unknown_key_is_named_with_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("name: x\nga: {populaton: 3}\n")
    with pytest.raises(ConfigError) as info:
        load_config(path, _Cfg)
    assert str(path) in str(info.value)
    assert "ga.populaton" in str(info.value)
    assert "unknown key" in str(info.value)


def test_bound_violation_names_key_and_value(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("name: x\nga: {population: 1}\n")
    with pytest.raises(ConfigError, match=r"ga\.population: .*greater than or equal to 2.*\(got 1\)"):
        load_config(path, _Cfg)


def test_union_member_error_uses_the_users_path(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("name: x\ntraining: {kind: lm, epochs: 0}\n")
    with pytest.raises(ConfigError) as info:
        load_config(path, _Cfg)
    assert "training.epochs" in str(info.value)


def test_not_a_mapping(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_config(path, _Cfg)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no such"):
        load_config(tmp_path / "nope.yaml", _Cfg)


class _Fractions(StrictModel):
    kind: Literal["fractions"]
    fractions: list[float] = Field(min_length=3, max_length=3)


class _Column(StrictModel):
    kind: Literal["column"]
    column: str = "split"


class _SplitCfg(StrictModel):
    split: _Fractions | _Column = Field(discriminator="kind")


def test_tag_equal_to_a_field_name_is_not_doubled():
    from ga_nas.config import validate

    with pytest.raises(ConfigError) as info:
        validate(_SplitCfg, {"split": {"kind": "fractions", "fractions": [0.5, 0.5]}}, "c.yaml")
    assert "c.yaml: split.fractions:" in str(info.value)
    assert "fractions.fractions" not in str(info.value)


def test_cli_version(cli):
    from ga_nas import __version__

    code, out, _ = cli("--version")
    assert code == 0 and out.strip() == f"ga-nas {__version__}"


def test_a_config_that_is_not_utf8_gets_one_line_naming_the_file(tmp_path, cli):
    """Before issue 24: a UnicodeDecodeError traceback (exit 1) from read_yaml."""
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: café\nseed: 1\n".encode("latin-1"))
    code, out, err = cli("run", path, "--run-dir", tmp_path / "run", "-q")
    assert code == 2
    assert err == f"ga-nas: error: {path}: not UTF-8 text (byte 0xe9 at offset 9); save the file as UTF-8\n"
    assert not (tmp_path / "run").exists()
    code, _, err = cli("dataset", "make", path)  # every reader of a YAML file goes through read_yaml
    assert code == 2 and err.startswith(f"ga-nas: error: {path}: not UTF-8 text") and err.count("\n") == 1


def test_a_run_directorys_config_yaml_that_is_not_utf8_is_named(tmp_path):
    from ga_nas.errors import CheckpointError
    from ga_nas.storage.reader import RunReader

    (tmp_path / "config.yaml").write_bytes(b"name: caf\xe9\n")
    with pytest.raises(CheckpointError, match=r"config.yaml: not UTF-8 text \(offset 9\)"):
        RunReader(tmp_path).config_document()
