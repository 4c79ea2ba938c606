"""``ga-nas export`` (the chosen network of a run) and ``ga-nas report`` (the run's HTML report)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from ga_nas.cli.app import app


@app.command("export")
def export_command(
    source: Annotated[Path | None, typer.Argument(help="run directory, or an exported model folder (for --format c)")] = None,
    *,
    out: Annotated[Path, typer.Option("--out", help="folder to write the export into")],
    chain: Annotated[
        tuple[Path, Path] | None,
        typer.Option("--chain", metavar="FIRST SECOND", help="two exported model folders in series (Fig. 5.17): "
                                                             "FIRST's outputs feed SECOND, a friction model; "
                                                             "writes one chain folder (chain.json, first/, second/, model.onnx)"),
    ] = None,
    member: Annotated[
        str, typer.Option("--member", help="best, a rank (1 = best; ranks whose weights are kept), a canonical key, "
                                    "pareto:K (K-th of the front from the smallest) or pareto:max_params=N")
    ] = "best",
    formats: Annotated[
        str, typer.Option("--format", help="comma-separated: safetensors (always), torchscript, onnx, "
                                           "c (the whole estimator as C99: NAME.h + NAME.c)")
    ] = "safetensors",
    precision: Annotated[
        str | None, typer.Option("--precision", help="C: double (default), float, q15 or q31 (fixed point)")
    ] = None,
    c_name: Annotated[
        str | None, typer.Option("--c-name", help="C: the files' name and the prefix of every identifier "
                                                  "(default friction_estimator)")
    ] = None,
    filter_text: Annotated[
        str | None, typer.Option("--filter", metavar="N,THRESHOLD", help="C: the moving-average filter baked in "
                                                                        "(default 20,0.3)")
    ] = None,
    no_filter: Annotated[bool, typer.Option("--no-filter", help="C: no filter (mu_filtered = mu_hat)")] = False,
    check: Annotated[
        Path | None, typer.Option("--check", metavar="DATA", help="C: compile with cc, run on DATA (.csv, .parquet) "
                                                                  "and print the largest differences from the "
                                                                  "Python estimator")
    ] = None,
    retrain: Annotated[
        bool, typer.Option("--retrain", help="train the member again from its seed and check it reproduces the run")
    ] = False,
    force: Annotated[bool, typer.Option("--force", help="replace an export already in --out")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Export one network of a run: model.json + model.safetensors (+ TorchScript, ONNX, C), history, plots; or the C of a model folder; or, with --chain FIRST SECOND, two model folders in series as one chain folder."""
    from ga_nas.export import run_export
    from ga_nas.export.command import DEFAULT_FILTER

    if chain is not None or source is None:
        _export_chain(source, chain, out, force=force, as_json=as_json)
        return

    filter_value = DEFAULT_FILTER if filter_text is None and not no_filter else _filter_option(filter_text, no_filter)
    outcome = run_export(source, out, member=member, formats=formats, retrain=retrain, force=force,
                         precision=precision, c_name=c_name, filter=filter_value, check=check)
    for warning in outcome.member.warnings if outcome.member is not None else ():
        typer.echo(f"warning: {warning}", err=True)
    if as_json:
        typer.echo(json.dumps(_outcome_json(outcome), allow_nan=False))
        return
    if outcome.member is not None:
        _print_member(outcome.member)
    if outcome.c is not None:
        from ga_nas.cli.c_export import print_c_export

        print_c_export(outcome.c)


def _export_chain(source: Path | None, chain: tuple[Path, Path] | None, out: Path, *, force: bool, as_json: bool) -> None:
    from ga_nas.errors import ConfigError

    if chain is None:
        raise ConfigError("give a SOURCE (a run directory or a model folder), or --chain FIRST SECOND")
    if source is not None:
        raise ConfigError(f"--chain takes the two model folders; give no SOURCE (got {source})")
    from ga_nas.export.chain import save_chain

    est = save_chain(chain[0], chain[1], out, force=force)
    if as_json:
        typer.echo(json.dumps({"chain": str(out), **est.describe()}, allow_nan=False))
        return
    first = est.first.architecture
    typer.echo(f"wrote {out}: {', '.join(est.inputs)} -> [{first.describe()}] -> {', '.join(first.outputs)} "
               f"-> [{est.second.network.architecture.describe()}] -> {', '.join(est.gives)}"
               f"{' (model.onnx: one graph)' if (out / 'model.onnx').exists() else ''}")


def _filter_option(filter_text: str | None, no_filter: bool) -> Any:
    from ga_nas.cli.parse import filter_option

    return filter_option(filter_text, no_filter)


def _print_member(result: Any) -> None:
    record = result.record
    typer.echo(
        f"exported rank {result.rank} of run {result.model.get('run_name')}: {result.architecture.describe()}, "
        f"{result.architecture.n_params} parameters, fitness {record.fitness:.6f}, "
        f"found in generation {record.generation}"
    )
    typer.echo(f"key        {result.key}")
    typer.echo(f"weights    {result.source}")
    for split in ("train", "val", "test"):
        errors = (record.errors or {}).get(split) or {}
        cells = "  ".join(f"{name} {value:.4g}" for name, value in errors.items())
        typer.echo(f"RMSE {split:<5} {cells or '-'}")
    for fmt, diff in result.checks.items():
        if fmt != "safetensors":
            typer.echo(f"{fmt:<10} agrees with the network to {diff:.2g} (float64)")
            derived = ((result.model.get("exports") or {}).get(fmt) or {}).get("derived_inputs")
            if derived:
                typer.echo(f"{'':<10} takes {', '.join(f'{k} = {v}' for k, v in derived.items())} as input: "
                           "compute it before calling the graph")
    if result.retrain is not None:
        _print_retrain(result.retrain)
    typer.echo(f"wrote      {', '.join(p.name for p in result.files)} into {result.folder}")


def _outcome_json(outcome: Any) -> dict[str, Any]:
    from ga_nas.cli.c_export import c_export_json

    doc = _export_json(outcome.member) if outcome.member is not None else {}
    if outcome.c is not None:
        doc["c"] = c_export_json(outcome.c)
    return doc


def _print_retrain(report: Any) -> None:
    what = "errors, fitness and weights" if report.weights_compared else "errors and fitness"
    note = "" if report.weights_compared else "; the run kept no weights to compare"
    how = "exactly" if report.exact else f"within {report.tolerance:g} relative, not to the bit ({report.why_tolerance})"
    typer.echo(f"retrained  in {report.time_s:.2f} s on one thread: reproduces the recorded {what} {how} "
               f"({len(report.comparisons)} values compared{note})")
    width = max(len(c.field) for c in report.comparisons)
    tensors = 0
    for c in report.comparisons:
        if c.field.startswith("weights.layers."):
            tensors += 1
        elif not c.field.startswith("weights."):
            typer.echo(f"  {c.field:<{width}}  recorded {c.recorded!r:<22}  retrained {c.retrained!r}")
    if report.weights_compared:
        equal = "bitwise equal to" if report.exact else "within the tolerance of"
        typer.echo(f"  {'weights':<{width}}  {tensors} tensors and the scalings {equal} the run's copy")


def _export_json(result: Any) -> dict[str, Any]:
    return {
        "folder": str(result.folder),
        "files": [str(p) for p in result.files],
        "key": result.key,
        "rank": result.rank,
        "architecture": result.architecture.to_dict(),
        "fitness": result.record.fitness,
        "errors": result.record.to_json()["errors"],
        "weights_source": result.source,
        "checks": result.checks,
        "retrain": None if result.retrain is None else result.retrain.to_dict(),
        "warnings": list(result.warnings),
    }


@app.command("report")
def report_command(
    run_dir: Annotated[Path, typer.Argument(help="run directory (finished or in progress), or a study folder")],
    out: Annotated[Path | None, typer.Option("--out", help="report folder (default: RUN_DIR/report)")] = None,
    top: Annotated[int, typer.Option("--top", min=1, help="members in the best-members table")] = 10,
    force: Annotated[bool, typer.Option("--force", help="overwrite files of the same names not written by ga-nas report")] = False,
) -> None:
    """Write an HTML report of a run (fitness, parameter evolution, accuracy vs size, best members),
    or of a study (its figures and tables over the seeds)."""
    from ga_nas.study.folder import is_study

    if is_study(run_dir):
        from ga_nas.study import build_study_report

        study = build_study_report(run_dir, out, force=force)
        for problem in study.problems:
            typer.echo(f"warning: {problem}", err=True)
        if study.runs_finished < study.runs:
            typer.echo(f"{study.runs_finished} of {study.runs} run(s) have finished; the report covers those")
        typer.echo(f"wrote {study.page} (+ {len(study.files) - 1} PNG and CSV)")
        return
    from ga_nas.cli.app import flag_of
    from ga_nas.report import build_report

    result = build_report(run_dir, out, force=force, top=top, name_option=flag_of)
    for note in result.notices:
        typer.echo(note)
    for problem in result.problems:
        typer.echo(f"warning: {problem}", err=True)
    typer.echo(f"wrote {result.page} (+ {len(result.files) - 1} PNG)")
