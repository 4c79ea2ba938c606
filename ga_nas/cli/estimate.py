"""``ga-nas estimate``, ``ga-nas evaluate`` and ``ga-nas lookup build``: the friction estimator."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from ga_nas.cli.app import app

lookup_app = typer.Typer(
    name="lookup",
    help="The table look-up estimator (Pasterkamp Sec. 4.2), the baseline of the networks.",
    no_args_is_help=True,
)
app.add_typer(lookup_app, name="lookup")

_MODEL_HELP = "A saved network (folder with model.json + model.safetensors) or a look-up table (.npz)."
_FILTER_HELP = (
    "Weighted moving-average filter of the friction estimate: buffer length N and |mu_u| threshold "
    "(default 20,0.3)."
)
_SERIES_HELP = (
    "Independent series the fallback and the filter restart for: auto (the manoeuvre and wheel "
    "columns the data has), none, or comma-separated columns."
)


def _filter_option(filter_text: str | None, no_filter: bool) -> Any:
    from ga_nas.cli.parse import filter_option

    return filter_option(filter_text, no_filter)


@app.command("estimate")
def estimate(
    model: Annotated[Path, typer.Argument(help=_MODEL_HELP)],
    data: Annotated[Path, typer.Argument(help="Signals to estimate from (.csv, .parquet).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output file (.csv or .parquet): the data and the estimates.")],
    filter_text: Annotated[str | None, typer.Option("--filter", metavar="N,THRESHOLD", help=_FILTER_HELP)] = None,
    no_filter: Annotated[bool, typer.Option("--no-filter", help="No filter (no mu_filtered, accepted columns).")] = False,
    series: Annotated[str, typer.Option("--series", help=_SERIES_HELP)] = "auto",
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing output file.")] = False,
) -> None:
    """Estimate alpha, mu_u and mu for every row of DATA.

    Writes the data's columns followed by alpha_hat (rad), mu_u_hat, mu_hat, reliable and, with the filter, mu_filtered and accepted. Rows are taken in order within each series.
    """
    from ga_nas.cli.parse import series_spec
    from ga_nas.estimator.evaluation import estimate_file

    result = estimate_file(
        model, data, out, filter=_filter_option(filter_text, no_filter), series=series_spec(series), force=force
    )
    accepted = "" if result.accepted is None else f", {result.accepted:,} accepted by the filter"
    typer.echo(f"wrote {result.path}: {result.rows:,} rows, {result.reliable:,} reliable{accepted}")


@app.command("evaluate")
def evaluate(
    model: Annotated[Path, typer.Argument(help=_MODEL_HELP)],
    data: Annotated[Path, typer.Argument(help="Data with the network's inputs and true outputs (friction: alpha and mu) (.csv, .parquet).")],
    baseline: Annotated[
        str | None,
        typer.Option("--baseline", help="Also evaluate a baseline: 'lookup' (built from --tyre or the data's "
                                        "sidecar) or the path of a saved estimator."),
    ] = None,
    tyre: Annotated[
        str | None, typer.Option("--tyre", help="Tyre of the look-up baseline, e.g. builtin:tvd3 or a .tir path.")
    ] = None,
    split: Annotated[str, typer.Option("--split", help="Rows to evaluate: test, val, train or all.")] = "test",
    filter_text: Annotated[str | None, typer.Option("--filter", metavar="N,THRESHOLD", help=_FILTER_HELP)] = None,
    no_filter: Annotated[bool, typer.Option("--no-filter", help="No filtered figures.")] = False,
    series: Annotated[str, typer.Option("--series", help=_SERIES_HELP)] = "auto",
    bins: Annotated[int, typer.Option("--bins", min=1, max=1000, help="Number of bins of |mu_u| from 0 to 1.")] = 10,
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as one JSON object.")] = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Folder for metrics.csv (friction: also accuracy.csv, accuracy.png and, for time series, one timeseries_<manoeuvre>.png each).")] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite existing files in --out.")] = False,
    labels: Annotated[
        str, typer.Option("--labels", help="Score against the measured labels (as in the data) or the exact ones "
                                           "(the <label>_exact columns of data made with a labels section).")
    ] = "measured",
) -> None:
    """Accuracy of any network: RMSE, MAE and R2 per output and split; for a friction model also by utilised friction (Pasterkamp Fig. 5.33).

    Every network: the RMSE and MAE (in the output's units) and R2 of each output on each split the data labels, and on all rows; with --out also metrics.csv. A friction model (outputs alpha and mu or mu_u), or a look-up table, also gets, per bin of the true |mu_u| (the last bin includes |mu_u| >= 1): the count and the mean and standard deviation of the absolute errors of alpha (rad), mu_u and mu, unfiltered; with the filter also of the filtered mu, under "filtered" in each JSON bin (the filter acts on mu only).
    """
    from ga_nas.cli.parse import series_spec
    from ga_nas.estimator.model_evaluation import evaluate_model_files

    report = evaluate_model_files(
        model, data, baseline=baseline, tyre=tyre, split=split, filter=_filter_option(filter_text, no_filter),
        series=series_spec(series), n_bins=bins, out=out, force=force, labels=labels,
    ).to_json()
    if as_json:
        typer.echo(json.dumps(report, allow_nan=False))
        return
    typer.echo(_format_report(report))


@lookup_app.command("build")
def lookup_build(
    tyre: Annotated[str, typer.Argument(help="Tyre: builtin:tvd3, builtin:pac2002_185_80R14 or a .tir path.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The table file (.npz).")],
    nominal_load: Annotated[
        float | None, typer.Option("--nominal-load", help="Nominal load Fz0 in N (default: the file's FNOMIN, else 4000 N).")
    ] = None,
    camber: Annotated[bool, typer.Option("--camber", help="Build the table for camber: estimates made with it take the camber angle gamma into the similarity method.")] = False,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random table inputs.")] = 0,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
) -> None:
    """Fill the (Fy, Mz) -> (alpha, mu) table of a tyre at its nominal load and save it (.npz)."""
    from pydantic import ValidationError

    from ga_nas.errors import ConfigError
    from ga_nas.estimator.evaluation import build_lookup_file
    from ga_nas.estimator.settings import LookupSettings

    try:
        settings = LookupSettings(nominal_load=nominal_load, camber=camber, seed=seed)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise ConfigError(f"lookup build: {'.'.join(map(str, err['loc']))}: {err['msg']}") from None
    table = build_lookup_file(tyre, out, settings=settings, force=force)
    nodes = table.header["nodes"]
    typer.echo(
        f"wrote {out}: {nodes['n_fy']} x {nodes['n_mz']} nodes at Fz0 = {table.Fz0:g} N, "
        f"{nodes['filled']:,} filled from {table.header['samples']:,} samples, {nodes['domain']:,} in the domain"
    )


def _fmt(value: float | None, scale: float = 1.0, digits: int = 4) -> str:
    return "-" if value is None else f"{value * scale:.{digits}f}"


def _format_table(part: dict[str, Any]) -> list[str]:
    filtered = any("filtered" in b for b in part["bins"])
    head = ["|mu_u|", "count", "alpha [rad]", "(std)", "mu_u", "(std)", "mu", "(std)"]
    if filtered:
        head += ["mu filt.", "(std)"]
    rows = [head]
    for b in part["bins"]:
        label = f"{b['lo']:.1f}-{b['hi']:.1f}" + ("+" if b.get("includes_above") else "")
        row = [label, f"{b['count']:,}",
               _fmt(b["alpha"]["mean"], 1.0, 5), _fmt(b["alpha"]["std"], 1.0, 5),
               _fmt(b["mu_u"]["mean"]), _fmt(b["mu_u"]["std"]), _fmt(b["mu"]["mean"]), _fmt(b["mu"]["std"])]
        if filtered:
            f = b.get("filtered", {}).get("mu", {})
            row += [_fmt(f.get("mean")), _fmt(f.get("std"))]
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    return ["  ".join(cell.rjust(w) if i else cell.ljust(w) for i, (cell, w) in enumerate(zip(r, widths, strict=True)))
            for r in rows]


def _format_metrics(outputs: dict[str, Any]) -> list[str]:
    rows = [["split", "output", "unit", "n", "RMSE", "MAE", "R2"]]
    for split, per_output in outputs["metrics"].items():
        for name, m in per_output.items():
            rows.append([split, name, outputs["units"].get(name) or "-", f"{m['n']:,}",
                         *("-" if m[k] is None else f"{m[k]:.5g}" for k in ("rmse", "mae", "r2"))])
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return ["  ".join(cell.rjust(w) if i >= 3 else cell.ljust(w) for i, (cell, w) in enumerate(zip(r, widths, strict=True)))
            for r in rows]


def _split_note(report: dict[str, Any]) -> str:
    source = (report.get("splits") or {}).get("source")
    if source == "run":
        return "; rows split as the model's run split this data (its split.csv)"
    if source is None and "splits" in report:
        return "; the data has no split column"
    return ""


def _format_report(report: dict[str, Any]) -> str:
    if report.get("kind") == "network":
        outputs = report["outputs"]
        lines = [
            f"{report['model']} ({report['architecture']}: {', '.join(outputs['inputs'])} -> {', '.join(outputs['outputs'])})",
            f"on {report['data']}: errors in the outputs' units{_split_note(report)}",
            *_format_metrics(outputs),
        ]
        if "files" in report:
            lines += ["", "wrote " + ", ".join(report["files"])]
        return "\n".join(lines)
    return _format_friction_report(report)


def _format_lag(lag: dict[str, Any]) -> list[str]:
    """The filter's lag per change of surface and its steady-state error per surface."""
    tols = [f"{t:g}" for t in lag["tolerances"]]
    rows = [["series", "change", "t [s]", *(f"lag {t} [s]" for t in tols)]]
    for seg in lag["segments"]:
        if seg["kind"] != "change":
            continue
        lags = [seg["lag"][t]["s"] if seg["lag"][t]["s"] is not None else seg["lag"][t]["samples"] for t in tols]
        rows.append([str(seg["series"]), f"{seg['from']:.3f} -> {seg['to']:.3f}", _fmt(seg["t"], 1.0, 2),
                     *("not settled" if v is None else f"{v:g}" for v in lags)])
    lines = [f"the filter's lag (until mu filtered stays within {' / '.join(tols)} of the true mu; surface: "
             f"{lag['surface_column']}):"]
    if len(rows) > 1:
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        lines += ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths, strict=True)))
                  for r in rows]
    else:
        lines.append("  no change of surface in these rows")
    lines += [f"steady-state mean |mu filtered - mu| on surface {s['surface']:.3f}: "
              f"{_fmt(s['mu_filtered_mean_abs_error'])} ({s['rows']:,} rows, {s['unsettled']} unsettled segments)"
              for s in lag["steady_state"]]
    return lines


def _format_friction_report(report: dict[str, Any]) -> str:
    est = report["estimator"]
    lines = [
        f"{report['model']} ({est['kind']}: {', '.join(est['inputs'])} -> {', '.join(est['gives'])})",
        f"on {report['data']}, split {report['split']}: {report['rows']:,} rows, {report['reliable']:,} reliable"
        f"{_split_note(report)}",
        f"mean absolute errors by true |mu_u| ({report['note']}):",
        *_format_table(report),
    ]
    if report.get("lag"):
        lines += ["", *_format_lag(report["lag"])]
    if "baseline" in report:
        base = report["baseline"]
        lines += ["", f"baseline {base['label']} ({base['estimator']['source']}): {base['reliable']:,} reliable", *_format_table(base)]
    if "outputs" in report:
        lines += ["", "errors of the network's outputs, all rows of each split:", *_format_metrics(report["outputs"])]
    if "files" in report:
        lines += ["", "wrote " + ", ".join(report["files"])]
    return "\n".join(lines)
