"""``fitness_history.csv`` of an export is the run's history.csv; lines of it that do not read
are left out and named in a warning (issue 24: a damaged history.csv was copied without a word)."""

from __future__ import annotations

import json


def test_a_damaged_history_line_is_left_out_and_named(run_copy, tmp_path, cli):
    history = run_copy / "history.csv"
    lines = history.read_text().splitlines(keepends=True)
    assert len(lines) >= 3  # the header and two generations
    cells = lines[2].split(",")
    cells[1] = "abc"  # max_fitness of generation 1
    history.write_text("".join([*lines[:2], ",".join(cells), *lines[3:]]))
    out_dir = tmp_path / "export"
    code, out, err = cli("export", run_copy, "--out", out_dir)
    assert code == 0, err
    assert err == (f"warning: {history}: line 3 skipped (max_fitness = 'abc' is not a number); "
                   "left out of fitness_history.csv\n")
    assert (out_dir / "fitness_history.csv").read_text() == "".join([*lines[:2], *lines[3:]])  # the lines that read
    code, out, err = cli("export", run_copy, "--out", tmp_path / "json", "--json")
    assert code == 0 and json.loads(out)["warnings"] == [err.removeprefix("warning: ").rstrip("\n")]


def test_an_intact_history_is_copied_byte_for_byte_without_a_warning(finished_run, tmp_path, cli):
    code, out, err = cli("export", finished_run, "--out", tmp_path / "export")
    assert code == 0 and err == "", err
    assert (tmp_path / "export" / "fitness_history.csv").read_bytes() == (finished_run / "history.csv").read_bytes()
