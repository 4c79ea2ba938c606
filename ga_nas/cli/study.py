"""``ga-nas study``: one config over N seeds (and fixed baselines), then what holds over them."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ga_nas.cli.app import app

if TYPE_CHECKING:  # pragma: no cover
    from ga_nas.runner.status import RunStatusReport

#: Exit status of a study stopped by SIGINT/SIGTERM (resumable), as a run's (docs/operations.md).
EXIT_STOPPED = 3


class _Lines:
    """The study's progress, one plain line per event (``--quiet``: the runs' starts and ends only)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet

    def on_run_start(self, label: str, action: str, run_dir: Path, number: int, total: int) -> None:
        typer.echo(f"{label} ({number} of {total}): {action} {run_dir}")

    def on_run_end(self, label: str, state: RunStatusReport) -> None:
        best = state.best
        tail = f", best fitness {best.fitness:.6f} {best.key}" if best is not None else ""
        typer.echo(f"{label}: {state.state} after {state.generations_done} generation(s){tail}")

    def on_generation(self, label: str, row: Any) -> None:
        if not self.quiet:
            typer.echo(f"{label}: generation {row.generation}: max {row.max_fitness:.5f}  mean {row.mean_fitness:.5f}")

    def message(self, text: str) -> None:
        from ga_nas.cli.app import flag_of
        from ga_nas.errors import render_options

        if not self.quiet or "warning" in text:
            typer.echo(render_options(text, flag_of))


@app.command("study")
def study_command(
    config: Annotated[Path, typer.Argument(help="run config (YAML), or a study folder to continue")],
    seeds: Annotated[int | None, typer.Option(
        "--seeds", help="number of seeds: config.seed, config.seed + 1, ... (a study folder: default its own)")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="processes for the whole study (default runner.workers): that many runs at a time "
                          "with one worker each, unless --runs-at-once says fewer")] = None,
    runs_at_once: Annotated[int | None, typer.Option(
        "--runs-at-once", help="runs at a time (default: as many as --workers), sharing the workers")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="study folder (default runs/<name>-study)")] = None,
    baseline: Annotated[list[str] | None, typer.Option(
        "--baseline", help="a fixed network trained over the same seeds, on every candidate input: "
                           "HIDDEN[:ACTIVATION[:OUTPUT_ACTIVATION]], e.g. 30:tanh:linear (repeatable)")] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="override a config value: KEY=VALUE (repeatable)")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="a line per run, not per generation")] = False,
) -> None:
    """Run CONFIG over N seeds, each an ordinary run directory, and aggregate what holds over them."""
    from ga_nas.cli.parse import baseline_parts
    from ga_nas.errors import ConfigError
    from ga_nas.study import Baseline, continue_study, is_study, run_study

    fixed = [Baseline(*baseline_parts(text)) for text in baseline or ()]
    progress = _Lines(quiet)
    if is_study(config):
        if set_ or out is not None:
            raise ConfigError(f"{config}: a study folder continues with its own config; leave out --set and --out")
        result = continue_study(config, seeds=seeds, workers=workers, runs_at_once=runs_at_once, baselines=fixed,
                                progress=progress)
    else:
        from ga_nas.config import load_config
        from ga_nas.config.run import RunConfig

        cfg = load_config(config, RunConfig, list(set_ or ()))
        if seeds is None:
            raise ConfigError(f"{config}: give the number of seeds with --seeds N")
        result = run_study(cfg, seeds, out=out, workers=workers, runs_at_once=runs_at_once, baselines=fixed,
                           config_path=config, progress=progress)
    _print_result(result)


def _print_result(result: Any) -> None:
    folder = shlex.quote(str(result.folder))
    done = sum(r.state == "finished" for r in result.runs)
    acts = result.actions
    spread = result.spread
    typer.echo(f"study {result.status}: {done} of {len(result.runs)} run(s) finished ({acts['start']} started, "
               f"{acts['resume']} resumed, {acts['reuse']} reused) in {result.wall_s:.1f} s, {spread.runs_at_once} "
               f"at a time with {spread.workers_per_run} worker(s) each: {result.folder}")
    if result.status != "finished":
        typer.echo(f"continue with: ga-nas study {folder}")
        raise typer.Exit(EXIT_STOPPED)
    winners = (result.aggregates or {}).get("winners") or {}
    if winners:
        used = ", ".join(f"{r['input']} {r['k']}/{r['n']}" for r in winners["inputs"])
        fit = winners["fitness"]
        typer.echo(f"winners' inputs: {used}")
        typer.echo(f"winners' fitness: median {fit['median']:.6f} (quartiles {fit['q1']:.6f} .. {fit['q3']:.6f})")
    typer.echo(f"wrote {result.folder / 'study.json'}, tables/ and figures/")
    typer.echo(f"write the report with: ga-nas report {folder}")


def print_study_status(status: dict[str, Any]) -> None:
    """``ga-nas status STUDY``: the state of every run."""
    typer.echo(f"study      {status['study_dir']}  ({status['name']})")
    typer.echo(f"state      {status['state']}: {status['runs_finished']} of {len(status['runs'])} run(s) finished")
    typer.echo(f"seeds      {', '.join(map(str, status['seeds']))}  ({status['seed_rule']})")
    if status["baselines"]:
        typer.echo(f"baselines  {', '.join(status['baselines'])}")
    for run in status["runs"]:
        typer.echo(f"  {run['run_dir']:<40} {run['state']}")
    fit = status.get("best_fitness")
    if fit:
        typer.echo(f"fitness    winners' median {fit['median']:.6f} (quartiles {fit['q1']:.6f} .. {fit['q3']:.6f})")
    if status["state"] == "resumable":
        typer.echo(f"continue with: ga-nas study {shlex.quote(status['study_dir'])}")
