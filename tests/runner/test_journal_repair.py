"""A journal that lost records of checkpointed generations (a torn tail, an edited line moved
aside, a journal emptied or cut short) loses no evaluation for good: a resume writes back what
the checkpoint holds, and ``ga-nas status`` counts them and warns (issue 24: 20 records
instead of 21 for good, and "evaluated 0 network(s)" without a word for an emptied journal)."""

from __future__ import annotations

import json

import pytest

from ga_nas.runner import resume_run, run_status, start_run
from ga_nas.storage.journal import CHECKSUM_FIELD
from ga_nas.storage.records import HOW_FIELDS

INLINE = {"runner.backend": "inline", "runner.workers": 1}
#: Fields of a record that say where and how long it ran, not what it is.
HOW = (*HOW_FIELDS, CHECKSUM_FIELD)


def _lines(run_dir):
    return (run_dir / "evaluations.jsonl").read_text().splitlines()


def _what(run_dir):
    return sorted(json.dumps({k: v for k, v in json.loads(line).items() if k not in HOW}, sort_keys=True)
                  for line in _lines(run_dir))


@pytest.fixture(params=[True, False], ids=["cache", "no-cache"])
def runs(request, tmp_path, make_config):
    """A straight run of 3 generations, and the same run stopped after 2 (to be damaged)."""
    changes = {**INLINE, "fitness.cache": request.param, "ga.population": 4 if not request.param else 6}
    straight = tmp_path / "straight"
    start_run(make_config(**changes, **{"ga.generations": 3}), straight, handle_signals=False)
    split = tmp_path / "split"
    start_run(make_config(**changes, **{"ga.generations": 2}), split, handle_signals=False)
    return straight, split


def test_a_torn_tail_and_an_edited_line_of_checkpointed_generations_are_written_back(runs):
    straight, split = runs
    lines = _lines(split)
    n = len(lines)
    edited = json.loads(lines[0])
    edited["fitness"] = 0.999  # an edit without ga-nas: its checksum no longer matches
    lines[0] = json.dumps(edited)
    torn = lines[-1][: len(lines[-1]) // 2]  # a record cut short (a kill, a full disk, a copy)
    (split / "evaluations.jsonl").write_text("\n".join([*lines[:-1], torn]))

    status = run_status(split).to_json()
    assert status["evaluations"] == n  # the two lost records are counted from the checkpoint
    assert status["journal_warnings"] and "lacks 2 of the" in status["journal_warnings"][0]

    messages = []

    class Shown:
        def message(self, text):
            messages.append(text)

        def __getattr__(self, name):
            return lambda *a, **k: None

    resume_run(split, generations=3, progress=Shown(), handle_signals=False)
    assert any("wrote back 2 record(s) of the checkpointed generations" in m for m in messages), messages
    assert _what(split) == _what(straight)  # every evaluation, as the straight run journaled it
    assert json.loads((split / "evaluations.jsonl.damaged").read_text())["fitness"] == 0.999  # kept aside
    assert run_status(split).to_json()["evaluations"] == len(_lines(straight))
    assert run_status(split).to_json()["journal_warnings"] == []


def test_status_warns_on_an_emptied_journal_and_a_resume_rebuilds_it(runs, cli):
    straight, split = runs
    held = len(_lines(split))
    (split / "evaluations.jsonl").write_text("")
    code, out, err = cli("status", split)
    assert code == 0, err
    assert f"evaluated  {held} " in out  # before: "evaluated 0 network(s)", no word
    assert err == (f"warning: {split / 'evaluations.jsonl'}: is empty: it lacks {held} of the {held} record(s) "
                   "that gen-000002.json holds; they are counted from the checkpoint, and `ga-nas resume` "
                   "writes them back\n")
    resume_run(split, generations=3, handle_signals=False)
    assert _what(split) == _what(straight)
    code, out, err = cli("status", split)
    assert code == 0 and err == "" and f"evaluated  {len(_lines(straight))} " in out
    # with fitness.cache off a network is trained in several generations: the trainings of how many networks
    networks = len({json.loads(line)["key"] for line in _lines(straight)})
    word = "network(s)" if networks == len(_lines(straight)) else f"training(s) of {networks} network(s)"
    assert f"evaluated  {len(_lines(straight))} {word}" in out
