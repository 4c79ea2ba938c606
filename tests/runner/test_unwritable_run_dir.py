"""A run directory that becomes unwritable while the run goes on is named as such, with what to
do (issue 24: with ``chattr +i`` on the folder the message named run.lock)."""

from __future__ import annotations

import errno
import shutil
import subprocess

import pytest

from ga_nas.errors import CheckpointError
from ga_nas.runner import resume_run, start_run

INLINE = {"runner.backend": "inline", "runner.workers": 1}


def test_an_unwritable_run_directory_is_named_with_what_to_do(tmp_path, make_config, monkeypatch, cli):
    import ga_nas.runner.run_files as run_files

    run_dir = tmp_path / "run"

    def refused(path, rows):
        raise PermissionError(errno.EPERM, "Operation not permitted", str(path))

    monkeypatch.setattr(run_files, "write_history", refused)
    with pytest.raises(CheckpointError) as failed:
        start_run(make_config(**INLINE), run_dir, handle_signals=False)
    assert str(failed.value) == (
        f"{run_dir}: the run directory cannot be written (history.csv: Operation not permitted); make it writable "
        f"again (its permissions, chattr -i, a read-only mount), then continue with `ga-nas resume {run_dir}`"
    )
    monkeypatch.undo()
    assert resume_run(run_dir, handle_signals=False).status == "finished"


def _chattr(flag, path):
    return subprocess.run(["chattr", flag, str(path)], capture_output=True).returncode == 0


@pytest.mark.skipif(shutil.which("chattr") is None, reason="needs chattr")
def test_chattr_immutable_on_the_run_folder_during_a_run_names_the_folder(tmp_path, make_config):
    run_dir = tmp_path / "run"
    probe = tmp_path / "probe"
    probe.mkdir()
    if not _chattr("+i", probe):
        pytest.skip("chattr +i needs root and a file system that supports it")
    _chattr("-i", probe)

    class FreezeAfterFirst:
        def __getattr__(self, name):
            return lambda *a, **k: None

        def on_evaluation(self, record):
            _chattr("+i", run_dir)

    try:
        with pytest.raises(CheckpointError) as failed:
            start_run(make_config(**INLINE), run_dir, progress=FreezeAfterFirst(), handle_signals=False)
    finally:
        _chattr("-i", run_dir)
    text = str(failed.value)
    assert text.startswith(f"{run_dir}: the run directory cannot be written (") and "run.lock" not in text, text
    assert text.endswith(f"then continue with `ga-nas resume {run_dir}`")
    assert resume_run(run_dir, handle_signals=False).status == "finished"
