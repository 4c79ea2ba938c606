"""Faults end cleanly: one `ga-nas: error:` line, exit 2, no traceback, nothing half-written.

A read-only output folder for every command that writes, a full disk (a small tmpfs; skipped
where this test may not mount one), `--run-dir` naming a file, `training.device=cuda` without
CUDA; and records that were damaged or edited: each is named, none accepted silently.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import subprocess
import sys

import pytest
import yaml
from run_helpers import SMALL_RUN, history_rows_without_timing

TINY_SPEC = {
    "name": "tiny", "seed": 3,
    "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3"},
    "parts": [{"kind": "sweep", "alpha": [-0.2, 0.2], "n": 21, "Fz": [2000, 4000, 6000], "friction": [1.0, 0.4]}],
    "split": {"kind": "by_value", "column": "Fz", "test": [4000], "val_fraction": 0.2},
}


def _mount_tmpfs(path, size="16m"):
    path.mkdir(parents=True, exist_ok=True)
    if sys.platform != "linux":
        pytest.skip("tmpfs mounts need Linux")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN): {done.stderr.strip()}")


def _remount(path, options):
    subprocess.run(["mount", "-o", f"remount,{options}", str(path)], check=True)


def _umount(path):
    subprocess.run(["umount", "-l", str(path)], check=False)


def _one_error_line(code, err):
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert code == 2, err
    assert "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error: "), err
    return lines[0]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A config, a finished run, a stopped run, a dataset, an exported model: all writable."""
    from ga_nas.cli import main
    from ga_nas.config import validate
    from ga_nas.config.run import RunConfig
    from ga_nas.runner import start_run

    root = tmp_path_factory.mktemp("faults")
    doc = json.loads(json.dumps(SMALL_RUN))
    doc["ga"]["generations"] = 2
    doc["runner"]["backend"] = "inline"
    config = root / "small.yaml"
    config.write_text(yaml.safe_dump(doc))
    finished = root / "finished"
    start_run(validate(RunConfig, doc, "small"), finished, handle_signals=False)
    stopped = root / "stopped"
    shutil.copytree(finished, stopped)
    info = json.loads((stopped / "run.json").read_text())
    info.update(status="stopped", finished=None)
    (stopped / "run.json").write_text(json.dumps(info))
    spec = root / "spec.yaml"
    spec.write_text(yaml.safe_dump(TINY_SPEC))
    data = root / "tiny.parquet"
    model = root / "export"
    for argv in (["dataset", "make", spec, "--out", data], ["export", finished, "--out", model]):
        with contextlib.suppress(SystemExit):
            main([str(a) for a in argv])
    assert (model / "model.json").is_file() and data.is_file()
    return {"root": root, "config": config, "finished": finished, "stopped": stopped, "spec": spec,
            "data": data, "model": model}


@pytest.fixture
def readonly(tmp_path, inputs):
    """A read-only file system holding a copy of the stopped and the finished run."""
    mount = tmp_path / "ro"
    _mount_tmpfs(mount)
    try:
        for name in ("stopped", "finished"):
            shutil.copytree(inputs[name], mount / name)
        _remount(mount, "ro")
        yield mount
    finally:
        _umount(mount)


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_read_only_output_folder_is_one_error_line_for_every_command_that_writes(readonly, inputs, cli):
    i = inputs
    commands = {
        "run": ["run", i["config"], "--run-dir", readonly / "run", "-q"],
        "resume": ["resume", readonly / "stopped", "-q"],
        "export": ["export", i["finished"], "--out", readonly / "export"],
        "report": ["report", i["finished"], "--out", readonly / "report"],
        "report (into the run)": ["report", readonly / "finished"],
        "estimate": ["estimate", i["model"], i["data"], "--out", readonly / "est.csv"],
        "evaluate": ["evaluate", i["model"], i["data"], "--out", readonly / "eval"],
        "train --save": ["train", "--data", i["data"], "--inputs", "Fy,Mz,Fz", "--outputs", "alpha,mu_u",
                         "--hidden", "2", "--epochs", "3", "--threads", "1", "--save", readonly / "model"],
        "lookup build": ["lookup", "build", "builtin:tvd3", "--out", readonly / "table.npz"],
        "dataset make": ["dataset", "make", i["spec"], "--out", readonly / "made.parquet"],
    }
    before = _listing(readonly)
    for name, argv in commands.items():
        code, _, err = cli(*argv)
        line = _one_error_line(code, err)
        assert str(readonly) in line and ("read-only" in line.lower() or "Read-only" in line), (name, line)
    assert _listing(readonly) == before


def test_a_full_disk_stops_the_run_cleanly_and_it_resumes_once_space_is_free(tmp_path, inputs, cli):
    from ga_nas.runner import resume_run, run_status

    mount = tmp_path / "full"
    _mount_tmpfs(mount, size="48k")
    try:
        run_dir = mount / "run"
        code, _, err = cli("run", inputs["config"], "--run-dir", run_dir, "-q")
        line = _one_error_line(code, err)
        assert "No space left on the device" in line or "no space left" in line.lower(), line
        if not (run_dir / "run.json").exists():  # the disk was full from the start: nothing left behind
            assert not run_dir.exists()
            return
        status = run_status(run_dir).to_json()
        assert status["state"] == "resumable" and status["status"] != "running"
        assert not [p for p in run_dir.rglob("*.tmp")]  # no temporary file left
        _remount(mount, "size=16m")  # space is free again
        summary = resume_run(run_dir, handle_signals=False)
        assert summary.status == "finished"
        assert history_rows_without_timing((run_dir / "history.csv").read_text()) == history_rows_without_timing(
            (inputs["finished"] / "history.csv").read_text())  # the timing columns differ, nothing else
    finally:
        _umount(mount)


def test_a_run_dir_that_is_a_file_and_cuda_without_cuda(tmp_path, inputs, cli):
    a_file = tmp_path / "notes.txt"
    a_file.write_text("keep me")
    for run_dir in (a_file, a_file / "run"):
        line = _one_error_line(*cli("run", inputs["config"], "--run-dir", run_dir, "-q")[::2])
        assert str(a_file) in line and "not a folder" in line
    assert a_file.read_text() == "keep me"
    import torch

    if torch.cuda.is_available():
        pytest.skip("this machine has CUDA")
    run_dir = tmp_path / "cuda"
    line = _one_error_line(*cli("run", inputs["config"], "--run-dir", run_dir, "--set", "training.device=cuda", "-q")[::2])
    assert "training.device: 'cuda'" in line and "no usable CUDA device" in line
    assert not run_dir.exists()


# ---------------------------------------------------------------------------------------------
# records
# ---------------------------------------------------------------------------------------------
def _edit_line(path, index, edit):
    lines = path.read_text().splitlines()
    record = json.loads(lines[index])
    edit(record)
    lines[index] = json.dumps(record)
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("damage", ["no fitness", "forged"])
def test_a_damaged_journal_line_is_named_and_quarantined(tmp_path, inputs, cli, damage):
    run_dir = tmp_path / "run"
    shutil.copytree(inputs["stopped"], run_dir)
    journal = run_dir / "evaluations.jsonl"
    if damage == "no fitness":
        _edit_line(journal, 1, lambda r: r.pop("fitness"))
        why = "lacks the field 'fitness'"
    else:
        _edit_line(journal, 1, lambda r: r.update(fitness=0.999))
        why = "was altered or damaged (its SHA-256 does not match)"
    code, out, err = cli("status", run_dir)
    assert code == 0 and "Traceback" not in err
    assert f"warning: {journal}: line 2 {why}" in err
    from ga_nas.runner import resume_run

    messages = []

    class Collect:
        def on_generation_start(self, *a): pass
        def on_evaluation(self, r): pass
        def on_generation_end(self, r): pass
        def message(self, text): messages.append(text)

    resume_run(run_dir, progress=Collect(), handle_signals=False)
    assert any(f"{journal}: line 2 {why}" in m and "evaluations.jsonl.damaged" in m for m in messages), messages
    assert len((run_dir / "evaluations.jsonl.damaged").read_text().splitlines()) == 1
    assert all(r.get("fitness") != 0.999 for r in map(json.loads, journal.read_text().splitlines()))


def test_an_edited_checkpoint_header_is_named_and_not_used(tmp_path, inputs, cli):
    run_dir = tmp_path / "run"
    shutil.copytree(inputs["finished"], run_dir)
    newest = sorted((run_dir / "checkpoints").glob("gen-*.json"))[-1]
    doc = json.loads(newest.read_text())
    doc["generation"] = 7
    newest.write_text(json.dumps(doc))
    code, out, err = cli("status", run_dir, "--json")
    assert code == 0
    status = json.loads(out)
    assert status["generations_done"] == 1  # the previous checkpoint, not the edited 7
    assert any(str(newest) in p and "SHA-256 does not match" in p for p in status["damaged_checkpoints"])
    assert str(newest) in err


def test_weights_altered_after_export_are_named_when_loaded(tmp_path, inputs, cli):
    from ga_nas.errors import ModelFileError
    from ga_nas.estimator import FrictionEstimator

    model = tmp_path / "model"
    shutil.copytree(inputs["model"], model)
    FrictionEstimator.load(model)  # as exported: loads
    weights = model / "model.safetensors"
    data = bytearray(weights.read_bytes())
    data[-1] ^= 0x01  # the last bit of the last weight
    weights.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match=r"model\.safetensors: its SHA-256 is .* model\.json records"):
        FrictionEstimator.load(model)
    line = _one_error_line(*cli("estimate", model, inputs["data"], "--out", tmp_path / "e.csv")[::2])
    assert "model.safetensors" in line and not (tmp_path / "e.csv").exists()


@pytest.mark.multiprocess
def test_identical_networks_save_identical_bytes_in_different_processes(tmp_path):
    code = (
        "import sys, numpy as np\n"
        "from ga_nas.models.io import safetensors_bytes\n"
        "t = {f'layers.{i}.{k}': np.arange(6.0).reshape(2, 3) * (i + 1) for i in range(3) for k in ('weight', 'bias')}\n"
        "sys.stdout.buffer.write(safetensors_bytes(t, {'format': 'ga_nas', 'schema_version': '1', 'z': '1', 'a': '2'}))\n"
    )
    blobs = {subprocess.run([sys.executable, "-c", code], capture_output=True, check=True,
                            env={**__import__("os").environ, "PYTHONHASHSEED": str(seed)}).stdout for seed in (1, 2)}
    assert len(blobs) == 1
    from safetensors.numpy import load

    tensors = load(blobs.pop())
    assert sorted(tensors) == sorted(f"layers.{i}.{k}" for i in range(3) for k in ("weight", "bias"))
    assert (tensors["layers.2.bias"] == [[0, 3, 6], [9, 12, 15]]).all()


@pytest.mark.parametrize(
    "argv, names",
    [
        (["run"], ["Missing argument 'config'", "ga-nas run -h"]),
        (["run", "x.yaml", "--out", "y"], ["No such option: --out", "--set", "ga-nas run -h"]),
        (["run", "x.yaml", "--workers", "two"], ["'--workers'", "integer", "(got 'two')"]),
        (["run", "x.yaml", "--workers=0"], ["'--workers'", "greater than or equal to 1", "(got '0')"]),
        (["estimate"], ["Missing argument", "ga-nas estimate -h"]),
        (["no-such-command"], ["No such command 'no-such-command'", "ga-nas -h"]),
        (["run", "x.yaml", "--set"], ["Option '--set' requires an argument", "ga-nas run -h"]),
        (["dataset", "make", "--out"], ["Option '--out' requires an argument", "ga-nas dataset make -h"]),
    ],
)
def test_a_usage_error_is_one_error_line_naming_the_option_exit_2(cli, tmp_path, monkeypatch, argv, names):
    """An unknown command or option, a missing argument, a value of the wrong type or range:
    bad input like any other, so one `ga-nas: error:` line (not click's usage box) naming the
    option, what is allowed and the value given, exit 2."""
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(*argv)
    line = _one_error_line(code, err)
    assert all(name in line for name in names), line
    assert out == "" and list(tmp_path.iterdir()) == []  # nothing printed to stdout, nothing written


def test_help_and_no_arguments_still_show_the_help(cli):
    code, out, err = cli("run", "-h")
    assert code == 0 and "Usage: ga-nas run" in out and err == ""
    code, out, _ = cli()
    assert code == 2 and "Usage: ga-nas" in out  # no command: the help, exit 2 (click's no_args_is_help)


def test_no_command_returns_a_value():
    """ga_nas.cli.app runs click with its standalone mode off (so that usage errors are one line):
    there a command's return value comes back as click's result, and an int would be taken for
    the exit status. So no command function returns one."""
    import ast
    from pathlib import Path

    import ga_nas.cli

    found, commands = [], 0
    for path in sorted(Path(ga_nas.cli.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and any("command" in ast.unparse(d) for d in node.decorator_list):
                commands += 1
                found += [f"{path.name}:{r.lineno} {node.name}" for r in ast.walk(node) if isinstance(r, ast.Return)
                          and r.value is not None and not (isinstance(r.value, ast.Constant) and r.value.value is None)]
    assert commands >= 10 and not found, found
