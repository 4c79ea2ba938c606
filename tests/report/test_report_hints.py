"""The report's export hint: a command that works as written, and what the export really does."""

from __future__ import annotations

import html
import re
import shlex
import shutil

from ga_nas.report import read_run
from ga_nas.storage import RunDirectory


def export_hint(page: str) -> tuple[str, list[str]]:
    """The paragraph of the hint (plain text) and its command as the shell would split it."""
    paragraph = next(p for p in re.findall(r"<p>(.*?)</p>", page, re.S) if p.startswith("Export the best member"))
    command = html.unescape(re.search(r"<code>(ga-nas export [^<]+)</code>", paragraph).group(1))
    return html.unescape(re.sub(r"<[^>]+>", "", paragraph)), shlex.split(command)


def test_the_export_hint_is_a_command_that_works_as_written(run_copy, cli):
    code, _, err = cli("report", run_copy)
    assert code == 0, err
    text, argv = export_hint((run_copy / "report" / "index.html").read_text(encoding="utf-8"))
    assert argv == ["ga-nas", "export", str(run_copy), "--out", str(run_copy / "export")]
    # what export does with a member whose weights were not kept: it refuses it without --retrain
    assert "another one by adding --member RANK" in text
    assert "a member whose weights were not kept is refused unless --retrain is added" in text
    assert "trained again" not in text

    code, out, err = cli(*argv[1:])
    assert code == 0, err
    best = read_run(run_copy).ranking()[0]
    assert f"key        {best.key}" in out and "weights    weights/" in out
    assert (run_copy / "export" / "model.json").is_file()


def test_without_the_best_members_weights_the_hint_adds_retrain(run_copy, cli):
    best = read_run(run_copy).ranking()[0]
    shutil.rmtree(RunDirectory(run_copy).weights_of(best.key))
    code, _, err = cli("report", run_copy)
    assert code == 0, err
    text, argv = export_hint((run_copy / "report" / "index.html").read_text(encoding="utf-8"))
    assert argv == ["ga-nas", "export", str(run_copy), "--out", str(run_copy / "export"), "--retrain"]
    assert "the best member's weights were not kept, so this command has --retrain" in text

    # without it the export refuses the member, and writes nothing
    code, _, err = cli(*argv[1:-1])
    assert code == 2 and "--member 1: ranks with kept weights: 2-3 of" in err and "others need --retrain" in err
    assert not (run_copy / "export").exists()
    code, out, err = cli(*argv[1:])
    assert code == 0, err
    assert "weights    retrained" in out and "reproduces the recorded errors and fitness exactly" in out
    assert (run_copy / "export" / "model.json").is_file()
