"""docs/thesis_comparison.md's tables over ten seeds are those its committed study artefacts give
(issue 20: every number in the doc has its artefact; the tables cannot drift from it)."""

from __future__ import annotations

import importlib.util

from testpaths import REPO_ROOT

DOCS = REPO_ROOT / "docs"
FOLDERS = [DOCS / "thesis_comparison" / "study_run1", DOCS / "thesis_comparison" / "study_run2"]


def _script():
    spec = importlib.util.spec_from_file_location("study_tables", DOCS / "thesis_comparison" / "study_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_pages_study_tables_are_the_artefacts():
    page = (DOCS / "thesis_comparison.md").read_text(encoding="utf-8")
    start, end = "<!-- study tables -->\n", "<!-- /study tables -->"
    assert start in page and end in page
    shown = page.split(start, 1)[1].split(end, 1)[0]
    assert shown == _script().tables(FOLDERS)


def test_the_study_folders_hold_ten_finished_seeds_of_the_thesis_configs():
    import json

    for folder, config in zip(FOLDERS, ("thesis_run1", "thesis_run2"), strict=True):
        study = json.loads((folder / "study.json").read_text(encoding="utf-8"))
        assert study["status"] == "finished" and study["seeds"] == list(range(1, 11))
        assert study["config_path"].endswith(f"{config}.yaml")
        assert sum(1 for line in (folder / "tables" / "winners.csv").read_text().splitlines()[1:] if line) == 10


def test_the_output_activation_without_the_prior_is_what_its_artefact_says():
    import csv

    folder = DOCS / "thesis_comparison" / "study_run1_equal"
    with open(folder / "tables" / "activations.csv", newline="") as fh:
        k = {r["activation"]: int(r["k"]) for r in csv.DictReader(fh) if r["group"] == "winners" and r["layer"] == "output"}
    said = f"linear in {k['linear']}, logistic in {k['logistic']}, tanh in {k['tanh']} of 10"
    assert said in " ".join((DOCS / "thesis_comparison.md").read_text(encoding="utf-8").split())
    import json

    study = json.loads((folder / "study.json").read_text(encoding="utf-8"))
    assert study["config"]["encoding"]["activation_codes"] == "equal" and study["seeds"] == list(range(1, 11))
