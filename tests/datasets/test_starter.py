"""ga-nas config init: a valid, commented starter config; bad input refused, nothing written."""

from __future__ import annotations

import pandas as pd
import yaml

from ga_nas.config import load_config
from ga_nas.config.run import RunConfig


def _csv(path, split=False):
    frame = pd.DataFrame({"u": [0.1, 0.2, 0.3, 0.4], "v": [1.0, 2.0, 3.0, 4.0], "w": [4.0, 3.0, 2.0, 1.0]})
    if split:
        frame["split"] = ["train", "train", "val", "test"]
    frame.to_csv(path, index=False)


def test_init_writes_a_config_that_loads_and_picks_the_split(cli, tmp_path):
    _csv(tmp_path / "with split.csv", split=True)
    (tmp_path / "cfg").mkdir()
    code, out, err = cli("config", "init", "--data", tmp_path / "with split.csv", "--inputs", "u, v",
                         "--outputs", "w", "--out", tmp_path / "cfg" / "a.yaml")
    assert code == 0, err
    assert "its split column" in out
    text = (tmp_path / "cfg" / "a.yaml").read_text()
    assert text.startswith("# A starter run configuration") and "# Eq. 4.14" in text
    doc = yaml.safe_load(text)
    assert doc["data"]["path"] == "../with split.csv" and doc["data"]["split"] == {"column": "split"}
    config = load_config(tmp_path / "cfg" / "a.yaml", RunConfig)
    assert config.data.inputs == ["u", "v"] and config.data.path == (tmp_path / "with split.csv").resolve()
    assert config.name == "with-split" and config.fitness.INI > 0

    _csv(tmp_path / "plain.csv")
    code, out, err = cli("config", "init", "--data", tmp_path / "plain.csv", "--inputs", "u,v", "--outputs", "w",
                         "--out", tmp_path / "b.yaml", "--name", "mine")
    assert code == 0, err
    config = load_config(tmp_path / "b.yaml", RunConfig)
    assert config.data.split.kind == "random" and config.name == "mine"


def test_init_refuses_bad_input_and_writes_nothing(cli, tmp_path):
    _csv(tmp_path / "d.csv")
    out = tmp_path / "c.yaml"
    code, _, err = cli("config", "init", "--data", tmp_path / "d.csv", "--inputs", "u,q", "--outputs", "w", "--out", out)
    assert code == 2 and "missing column 'q'" in err and "d.csv" in err
    code, _, err = cli("config", "init", "--data", tmp_path / "d.csv", "--inputs", "u,w", "--outputs", "w", "--out", out)
    assert code == 2 and "both an input and an output" in err
    code, _, err = cli("config", "init", "--data", tmp_path / "d.csv", "--inputs", "u", "--outputs", "w",
                       "--out", tmp_path / "c.txt")
    assert code == 2 and ".yaml" in err
    assert not out.exists()
    out.write_text("keep")
    code, _, err = cli("config", "init", "--data", tmp_path / "d.csv", "--inputs", "u", "--outputs", "w", "--out", out)
    assert code == 2 and "--force" in err and out.read_text() == "keep"
