"""``build_report`` / ``ga-nas report``: a finished run, a run in progress, a run with no finished generation."""

from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys

import pytest

from ga_nas.errors import CheckpointError, OutputExistsError
from ga_nas.report import REPORT_FILES, build_report, read_run

PNG = b"\x89PNG\r\n\x1a\n"


def page_text(folder):
    return (folder / "index.html").read_text(encoding="utf-8")


def check_page(folder):
    """index.html and its PNGs: every image it shows is there, no script, no external resource."""
    html = page_text(folder)
    assert html.startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")
    assert "<script" not in html.lower()
    sources = re.findall(r'<img src="([^"]+)"', html)
    assert sorted(sources) == sorted(["fitness.png", "parameters.png", "accuracy_vs_size.png", "pareto_front.png"])
    for name in sources:
        assert (folder / name).read_bytes()[:8] == PNG
    assert not re.search(r'(href|src)="(https?:)?//', html)
    return html


def set_lock(run_dir, pid):
    """A lock file naming ``pid``; with ``pid`` this process, the lock is really held (flock)."""
    (run_dir / "run.lock").write_text(json.dumps({"pid": pid, "host": socket.gethostname()}))
    if pid == os.getpid():
        from ga_nas.storage import RunDirectory

        lock = RunDirectory(run_dir).lock()
        lock.acquire()
        return lock
    return None


def set_status(run_dir, **changes):
    info = json.loads((run_dir / "run.json").read_text())
    info.update(changes)
    (run_dir / "run.json").write_text(json.dumps(info))


def test_report_of_a_finished_run(run_copy, cli):
    code, out, err = cli("report", run_copy)
    assert code == 0, err
    folder = run_copy / "report"
    assert "Finished after 3 generation(s)" in out and str(folder / "index.html") in out
    html = check_page(folder)
    snapshot = read_run(run_copy)
    ranking = snapshot.ranking()
    assert "Finished after 3 generation(s) (stop: generations)." in html
    assert "<tr><th>generations finished</th><td>3 of 3</td></tr>" in html
    # the best-members table: every trained network up to --top, best first, with its errors
    rows = re.findall(r'<tr><td class="num">(\d+)</td><td title="([^"]+)">', html)
    assert [int(r) for r, _ in rows[: len(ranking[:10])]] == list(range(1, len(ranking[:10]) + 1))
    assert [k.replace("&#x27;", "'") for _, k in rows[: len(ranking[:10])]] == [r.key for r in ranking[:10]]
    best = ranking[0]
    assert f"{best.errors['test']['alpha']:.4f}".rstrip("0") in html
    assert "val RMSE alpha [rad]" in html and "test RMSE mu_u [-]" in html
    # the history table: one row per generation
    assert len(re.findall(r"<tr><td class=\"num\">\d+</td><td class=\"num\">0\.\d+</td>", html)) >= 3
    # rewriting the report is allowed (the folder holds a ga-nas report)
    assert cli("report", run_copy)[0] == 0


def test_report_of_a_run_in_progress(run_copy, tmp_path):
    # cut the run back to the moment generation 1 was being evaluated
    history = (run_copy / "history.csv").read_text().splitlines()
    (run_copy / "history.csv").write_text("\n".join(history[:2]) + "\n")
    generations = json.loads((run_copy / "generations.json").read_text())
    (run_copy / "generations.json").write_text(json.dumps(generations[:1]))
    for name in ("gen-000002.json", "gen-000003.json"):
        (run_copy / "checkpoints" / name).unlink()
    lines = (run_copy / "evaluations.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]
    first_gen = [line for line, r in zip(lines, records, strict=True) if r["generation"] == 0]
    second = next(line for line, r in zip(lines, records, strict=True) if r["generation"] == 1)
    # ... with one record of generation 1 written and the next one half written
    (run_copy / "evaluations.jsonl").write_text("\n".join([*first_gen, second]) + "\n" + second[: len(second) // 2])
    set_status(run_copy, status="running", finished=None, stop_reason=None)
    lock = set_lock(run_copy, os.getpid())

    try:
        result = build_report(run_copy, tmp_path / "report")
    finally:
        lock.release()
    assert result.status == "running" and result.generations_done == 1 and result.n_generations == 3
    assert result.problems == ()  # the half-written line is a record being written, not damage
    html = check_page(tmp_path / "report")
    assert "In progress: 1 of 3 generation(s) finished" in html
    assert "1 network(s) of generation 1 were evaluated after it" in html
    assert f"{len(first_gen) + 1} ({len(first_gen) + 1} ok, 0 diverged, 0 failed)" in html
    assert "population of generation 0" in html
    # the generation-1 checkpoint holds generation 0's records only: nothing to add to the journal
    assert len(read_run(run_copy).records) == len(first_gen) + 1


def test_report_before_the_first_generation_ends(run_copy, tmp_path, cli):
    for name in ("history.csv", "generations.json"):
        (run_copy / name).unlink()
    for path in (run_copy / "checkpoints").iterdir():
        path.unlink()
    lines = (run_copy / "evaluations.jsonl").read_text().splitlines()
    (run_copy / "evaluations.jsonl").write_text("\n".join(lines[:2]) + "\n")
    set_status(run_copy, status="running", finished=None, stop_reason=None)
    set_lock(run_copy, 2**22 + 7)  # a process that is gone: the run was killed

    code, out, err = cli("report", run_copy, "--out", tmp_path / "r")
    assert code == 0, err
    assert "Interrupted" in out and "No generation has finished yet" in out
    html = check_page(tmp_path / "r")
    assert "Interrupted (the process that wrote the run is gone) after 0 of 3 generation(s)" in html
    assert f"ga-nas resume {run_copy}" in html
    assert "No generation has finished yet: there is no fitness history and no population to plot; 2 network(s)" in html
    assert len(re.findall(r'<tr><td class="num">(\d+)</td><td title=', html)) == 2
    assert "every network evaluated so far (no generation has finished)" in html

    # and before any network is trained at all
    (run_copy / "evaluations.jsonl").unlink()
    result = build_report(run_copy, tmp_path / "empty")
    assert "No network has been trained yet." in check_page(tmp_path / "empty")
    assert result.generations_done == 0


def test_a_stopped_run_says_how_to_resume(run_copy, tmp_path):
    set_status(run_copy, status="stopped", stop_reason=None)
    result = build_report(run_copy, tmp_path / "r")
    assert result.status == "stopped"
    assert f"Stopped after 3 of 3 generation(s); continue it with <code>ga-nas resume {run_copy}</code>." in page_text(
        tmp_path / "r")


def test_damaged_files_are_listed_not_fatal(run_copy, tmp_path):
    lines = (run_copy / "evaluations.jsonl").read_text().splitlines()
    lines[1] = lines[1][:20]  # a damaged line in the middle
    (run_copy / "evaluations.jsonl").write_text("\n".join(lines) + "\n")
    (run_copy / "generations.json").write_text("[{")
    newest = sorted((run_copy / "checkpoints").iterdir())[-1]
    newest.write_text(newest.read_text()[:100])
    result = build_report(run_copy, tmp_path / "r")
    problems = " | ".join(result.problems)
    assert "evaluations.jsonl: line 2 is not valid JSON; skipped" in problems
    assert "generations.json: cannot be read" in problems and "gen-000003.json" in problems
    html = check_page(tmp_path / "r")
    assert "What could not be read" in html
    snapshot = read_run(run_copy)
    assert len(snapshot.populations) == 2  # from the newest checkpoint that verifies (gen-000002)
    assert len(snapshot.records) == len(lines)  # the checkpoint still held the damaged line's record


def test_a_foreign_folder_is_not_overwritten(three_generations, tmp_path):
    folder = tmp_path / "site"
    folder.mkdir()
    (folder / "index.html").write_text("<html>my page</html>")
    with pytest.raises(OutputExistsError, match="index.html, not written by ga-nas report"):
        build_report(three_generations, folder)
    assert (folder / "index.html").read_text() == "<html>my page</html>"
    assert sorted(p.name for p in folder.iterdir()) == ["index.html"]
    build_report(three_generations, folder, force=True)
    assert sorted(p.name for p in folder.iterdir()) == sorted(REPORT_FILES)


def test_not_a_run_directory(tmp_path, cli):
    with pytest.raises(CheckpointError, match="not a ga-nas run directory"):
        build_report(tmp_path)
    code, _, err = cli("report", tmp_path / "nowhere")
    assert code == 2 and "no such run directory" in err


def test_the_report_package_does_not_import_torch():
    code = "import sys, ga_nas.report; from ga_nas.report import build_report; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
