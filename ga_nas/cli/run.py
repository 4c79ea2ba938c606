"""``ga-nas run``, ``ga-nas resume`` and ``ga-nas status`` (of a run, or of a study folder)."""

from __future__ import annotations

import contextlib
import json
import shlex
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ga_nas.cli.app import app

if TYPE_CHECKING:  # pragma: no cover
    from ga_nas.storage.pareto import ParetoMember

#: Exit status of a run stopped by SIGINT/SIGTERM at a safe point (resumable); see docs/operations.md.
EXIT_STOPPED = 3


@contextlib.contextmanager
def _abort_hint(run_dir: Path) -> Iterator[None]:
    """A second Ctrl-C aborts the running evaluations: say how to continue."""
    try:
        yield
    except KeyboardInterrupt:
        from ga_nas.storage import RunDirectory

        if RunDirectory(run_dir).exists():
            print(f"ga-nas: aborted; continue with: ga-nas resume {shlex.quote(str(run_dir))}", file=sys.stderr)
        else:
            print("ga-nas: interrupted before the run started; nothing was written", file=sys.stderr)
        raise SystemExit(130) from None


def _print_summary(summary: Any) -> None:
    """The run's last lines: how it ended, the best member, and the commands to go on with (the
    report, then the export of the winner; a stopped run's last line is how to continue it)."""
    from ga_nas.cli.app import flag_of
    from ga_nas.errors import render_options
    from ga_nas.report.commands import export_command, report_command, resume_command

    best = summary.best
    typer.echo(f"run {summary.status} ({summary.stop_reason or 'stopped'}) after {summary.generations} generation(s), "
               f"{summary.evaluations} evaluation(s): {summary.run_dir}")
    if best is not None:
        typer.echo(f"best: {best.key}  fitness {best.fitness:.6f}  ({best.n_params} parameters)")
    if summary.status == "stopped":
        typer.echo(f"report so far: {report_command(summary.run_dir)}")
        typer.echo(f"continue with: {resume_command(summary.run_dir)}")
        raise typer.Exit(EXIT_STOPPED)
    typer.echo(f"write the report with: {report_command(summary.run_dir)}")
    if best:
        typer.echo(f"export the winner with: {render_options(export_command(summary.run_dir), flag_of)}")


@app.command("run")
def run_command(
    config: Annotated[Path, typer.Argument(help="run config (YAML)")],
    run_dir: Annotated[Path | None, typer.Option("--run-dir", help="run directory (default: runs/<name>-<time>)")] = None,
    workers: Annotated[int | None, typer.Option("--workers", min=1, help="worker processes (runner.workers)")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="override a config value: KEY=VALUE (repeatable)")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress display")] = False,
) -> None:
    """Run the GA architecture search of CONFIG."""
    from ga_nas.cli.progress import make_progress
    from ga_nas.config import load_config
    from ga_nas.config.run import RunConfig
    from ga_nas.runner import start_run

    overrides = list(set_ or ())
    if workers is not None:
        overrides.append(f"runner.workers={workers}")
    cfg = load_config(config, RunConfig, overrides)
    if run_dir is None:
        from ga_nas.runner.run import default_run_dir

        run_dir = default_run_dir(cfg)
    with _abort_hint(run_dir), make_progress(quiet) as progress:
        summary = start_run(cfg, run_dir, config_path=config, progress=progress)
    _print_summary(summary)


@app.command("resume")
def resume_command(
    run_dir: Annotated[Path, typer.Argument(help="run directory")],
    generations: Annotated[int | None, typer.Option("--generations", min=1, help="new total number of generations")] = None,
    workers: Annotated[int | None, typer.Option("--workers", min=1, help="worker processes")] = None,
    backend: Annotated[str | None, typer.Option("--backend", help="loky, dask or inline")] = None,
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="Dask scheduler address, or local")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress display")] = False,
    break_lock: Annotated[bool, typer.Option(
        "--break-lock", help="take over a run lock written on another host (make sure that process is gone)")] = False,
) -> None:
    """Continue a stopped or crashed run from its last checkpoint."""
    from ga_nas.cli.progress import make_progress
    from ga_nas.runner import resume_run

    with _abort_hint(run_dir), make_progress(quiet) as progress:
        summary = resume_run(run_dir, generations=generations, workers=workers, backend=backend,
                             scheduler=scheduler, progress=progress, break_lock=break_lock)
    _print_summary(summary)


@app.command("status")
def status_command(
    run_dir: Annotated[Path, typer.Argument(help="run directory, or a study folder (ga-nas study)")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Generation, best so far, evaluations, and whether the run is running, resumable or finished
    (of a study: every run's state)."""
    from ga_nas.study.folder import is_study

    if is_study(run_dir):
        from ga_nas.cli.study import print_study_status
        from ga_nas.study import study_status

        study = study_status(run_dir)
        if as_json:
            typer.echo(json.dumps(study, indent=2))
        else:
            print_study_status(study)
        return
    from ga_nas.runner import run_status

    status = run_status(run_dir)
    for problem in [*status.damaged_checkpoints, *status.damaged_records]:
        typer.echo(f"warning: {problem} (not used; a resume moves it aside)", err=True)
    for problem in status.journal_warnings:
        typer.echo(f"warning: {problem}", err=True)
    if as_json:
        typer.echo(json.dumps(status.to_json(), indent=2))
        return
    best = status.best
    typer.echo(f"run        {status.run_dir}  ({status.name})")
    typer.echo(f"state      {status.state}" + (f" ({status.stop_reason})" if status.stop_reason else ""))
    typer.echo(f"generation {status.generations_done} of {status.generations} done")
    if status.networks is not None and status.networks != status.evaluations:
        typer.echo(f"evaluated  {status.evaluations} training(s) of {status.networks} network(s), {status.failures} failed")
    else:
        typer.echo(f"evaluated  {status.evaluations} network(s), {status.failures} failed")
    budget = f" of the budget {status.max_epochs}" if status.max_epochs else ""
    typer.echo(f"compute    {status.epochs} epoch(s){budget}, {status.cpu_time_s:.1f} CPU s")
    if best is not None:
        typer.echo(f"best       {best.key}  fitness {best.fitness:.6f}  ({best.n_params} parameters)")
    _print_front(status.pareto, status.objectives)
    if status.state == "resumable":
        typer.echo(f"continue with: ga-nas resume {shlex.quote(str(status.run_dir))}")


def _print_front(front: Sequence[ParetoMember] | None, objectives: Sequence[str]) -> None:
    if not front:
        return
    typer.echo(f"Pareto front ({len(front)} member(s), objectives {', '.join(objectives)}; "
               "export one with --member pareto:K):")
    typer.echo(f"  {'K':>3}  {'params':>6}  {'inputs':>6}  {'accuracy':>9}  {'fitness':>9}  {'gen':>3}  key")
    for m in front:
        typer.echo(f"  {m.rank:>3}  {m.n_params:>6}  {m.n_inputs:>6}  {m.accuracy:>9.6f}  "
                   f"{m.fitness:>9.6f}  {m.generation:>3}  {m.key}")
