"""docs/configuration.md is generated from the models and matches them; every key has a meaning."""

from __future__ import annotations

import json

from testpaths import REPO_ROOT

from ga_nas.config.ga import GaConfig
from ga_nas.config.run import RunConfig
from ga_nas.config.schema_doc import REGENERATE, collect_sections, schema_json, schema_markdown


def test_docs_configuration_md_matches_the_models():
    committed = (REPO_ROOT / "docs" / "configuration.md").read_text(encoding="utf-8")
    assert committed == schema_markdown(), f"docs/configuration.md is out of date; regenerate it: {REGENERATE}"


def test_every_key_of_a_run_config_is_documented_with_a_meaning():
    sections = collect_sections(RunConfig)
    documented = {(s.path, k.key) for s in sections for k in s.keys}
    assert ("ga", "population") in documented and ("data.split", "column") in documented
    assert ("ga.selection", "size") in documented and ("training", "mu_max") in documented
    missing = [(s.path, k.key) for s in sections for k in s.keys if not k.meaning.strip()]
    assert not missing, missing
    # every field of every section visited is in its table
    for s in sections:
        assert [k.key for k in s.keys] == [i.alias or n for n, i in s.model.model_fields.items()]


def test_a_row_gives_type_default_and_bounds():
    (ga,) = [s for s in collect_sections(GaConfig, "ga") if s.path == "ga"]
    row = {k.key: k for k in ga.keys}["population"]
    assert (row.type, row.default, row.allowed) == ("int", "`20`", ">= 2")
    markdown = schema_markdown()
    assert "| `bit_prob` | number | `0.05` | >= 0.0, <= 1.0 |" in markdown
    assert "| `scaling` | string | `\"minmax\"` | `minmax` \\| `standard` |" in markdown


def test_cli_prints_the_schema_and_the_json_schema(cli):
    code, out, err = cli("config", "schema")
    assert code == 0 and out == schema_markdown(), err
    code, out, err = cli("config", "schema", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc == schema_json() and "population" in json.dumps(doc)
