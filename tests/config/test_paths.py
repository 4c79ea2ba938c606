"""Paths inside a config are relative to the config file; --set paths to the working folder;
a missing file is reported under the key that names it."""

from __future__ import annotations

import pytest
from testpaths import REPO_ROOT

from ga_nas.config import load_config
from ga_nas.config.run import RunConfig
from ga_nas.errors import ConfigError, DataError

REST = "encoding: {hidden1: {max: 2}, hidden2: {max: 0}}\n"


def _config(folder, data_line):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "run.yaml"
    path.write_text(f"name: x\nseed: 1\ndata: {{{data_line}, inputs: [a], outputs: [b]}}\n{REST}")
    return path


def test_the_thesis_config_loads_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = load_config(REPO_ROOT / "configs" / "thesis_run1.yaml", RunConfig)
    assert config.data.generate.name == "manoeuvres_thesis"
    assert config.data.generate.vehicle == "builtin:midsize_fwd"


def test_data_path_is_relative_to_the_config_file(tmp_path, monkeypatch):
    (tmp_path / "data.csv").write_text("a,b\n1,2\n")
    path = _config(tmp_path / "cfg", "path: ../data.csv")
    monkeypatch.chdir(tmp_path / "cfg")  # any folder
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    config = load_config(path, RunConfig)
    assert config.data.path == (tmp_path / "data.csv").resolve()
    # a --set path is relative to the working folder
    (elsewhere / "mine.csv").write_text("a,b\n1,2\n")
    config = load_config(path, RunConfig, ["data.path=mine.csv"])
    assert config.data.path == (elsewhere / "mine.csv").resolve()


def test_a_spec_file_is_relative_to_the_config_and_inlined_with_its_own_paths(tmp_path, monkeypatch):
    spec_dir = tmp_path / "cfg" / "specs"
    spec_dir.mkdir(parents=True)
    tir = REPO_ROOT / "ga_nas" / "data" / "tyres" / "pacejka2012_tvd3_reference_205_60R15_MF61.tir"
    (spec_dir / "my.tir").write_text(tir.read_text())
    (spec_dir / "s.yaml").write_text(
        "name: s\nseed: 1\ntyre: {kind: magic_formula, tir: my.tir}\n"
        "parts: [{kind: random, n: 10, alpha: {uniform: [0, 0.2]}, Fz: 4000}]\n"
    )
    path = _config(tmp_path / "cfg", "generate: specs/s.yaml")
    monkeypatch.chdir(tmp_path)
    config = load_config(path, RunConfig)
    assert config.data.generate.tyre.tir == str((spec_dir / "my.tir").resolve())


def test_a_missing_spec_file_names_the_key_and_what_to_write(tmp_path, monkeypatch):
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "s.yaml").write_text("name: s\n")
    path = _config(tmp_path / "cfg", "generate: specs/s.yaml")
    monkeypatch.chdir(tmp_path)  # the file exists relative to the working folder, not to the config
    with pytest.raises(ConfigError) as info:
        load_config(path, RunConfig)
    message = str(info.value)
    assert message.startswith("data.generate: 'specs/s.yaml': no such file relative to")
    assert "write '../specs/s.yaml'" in message


def test_a_missing_data_file_is_named_under_data_path(tmp_path):
    from ga_nas.runner.data import load_run_data

    config = load_config(_config(tmp_path, "path: nothing.csv"), RunConfig)
    with pytest.raises(DataError, match=r"^data.path: .*nothing.csv: no such file"):
        load_run_data(config.data, seed=1)


# --------------------------------------------------------------------------- one resolver


TVD3 = REPO_ROOT / "ga_nas" / "data" / "tyres" / "pacejka2012_tvd3_reference_205_60R15_MF61.tir"


def _doc(generate=None, path=None):
    data = {"inputs": ["Fy"], "outputs": ["mu"]}
    data.update({"generate": generate} if generate is not None else {"path": path})
    return {"name": "x", "seed": 1, "data": data, "encoding": {"hidden1": {"max": 2}, "hidden2": {"max": 0}}}


def _spec(tir="builtin:tvd3"):
    return {"name": "s", "seed": 1, "tyre": {"kind": "magic_formula", "tir": tir},
            "parts": [{"kind": "random", "n": 10, "alpha": {"uniform": [0, 0.2]}, "Fz": 4000}]}


def test_validate_inlines_a_spec_file_relative_to_the_working_folder_with_its_own_paths(tmp_path, monkeypatch):
    import yaml

    from ga_nas.config import validate

    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "my.tir").write_text(TVD3.read_text())
    (tmp_path / "specs" / "s.yaml").write_text(yaml.safe_dump(_spec("my.tir")))
    monkeypatch.chdir(tmp_path)
    config = validate(RunConfig, _doc("specs/s.yaml"))
    assert config.data.generate.tyre.tir == str((tmp_path / "specs" / "my.tir").resolve())
    with pytest.raises(ConfigError, match=r"^data\.generate: 'specs/none\.yaml': no such file relative to the working folder"):
        validate(RunConfig, _doc("specs/none.yaml"))


def test_the_model_reads_no_files(tmp_path, monkeypatch):
    # a spec path that reaches the model, bypassing load_config and validate, is refused without
    # being opened: the same message whether the file exists or not
    from pydantic import ValidationError

    (tmp_path / "s.yaml").write_text("name: s\n")
    monkeypatch.chdir(tmp_path)
    for name in ("s.yaml", "missing.yaml"):
        with pytest.raises(ValidationError, match=rf"a spec file \({name}\) is read by ga_nas.config.load_config"):
            RunConfig.model_validate(_doc(name))


def test_resolve_run_paths_makes_a_validated_config_absolute(tmp_path, monkeypatch):
    from ga_nas.config import validate
    from ga_nas.config.run import resolve_run_paths

    monkeypatch.chdir(tmp_path)
    base = tmp_path / "configs"
    # data.path: against the working folder, where it would be read from
    config = resolve_run_paths(validate(RunConfig, _doc(path="data/d.csv")), base)
    assert config.data.path == (tmp_path / "data" / "d.csv").resolve()
    # tyre.tir and vehicle of a generated dataset: against base; builtin and absolute ones kept
    config = resolve_run_paths(validate(RunConfig, _doc(_spec("tyres/my.tir"))), base)
    assert config.data.generate.tyre.tir == str((base / "tyres" / "my.tir").resolve())
    manoeuvres = {"kind": "manoeuvres", "name": "m", "seed": 1, "vehicle": "cars/v.yaml",
                  "manoeuvres": [{"name": "a", "kind": "constant_steer", "speed": 20, "friction": 0.8,
                                  "steer": 0.01, "duration": 3}]}
    config = resolve_run_paths(validate(RunConfig, _doc(manoeuvres)), base)
    assert config.data.generate.vehicle == str((base / "cars" / "v.yaml").resolve())
    for ref in ("builtin:tvd3", str(TVD3)):
        same = validate(RunConfig, _doc(_spec(ref)))
        assert resolve_run_paths(same, base) is same  # nothing to change: the config itself
    assert resolve_run_paths(config, tmp_path / "elsewhere") is config  # already absolute
