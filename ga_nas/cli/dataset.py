"""``ga-nas dataset make`` and ``ga-nas dataset info``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ga_nas.cli.app import app

dataset_app = typer.Typer(
    name="dataset",
    help="Generate datasets from specs; inspect dataset files.",
    no_args_is_help=True,
)
app.add_typer(dataset_app, name="dataset")


@dataset_app.command("make")
def make(
    spec: Annotated[Path, typer.Argument(help="Dataset spec (YAML), e.g. configs/datasets/quickstart.yaml.")],
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Output file (.parquet or .csv; default: the spec's output.path)."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing output file and sidecar.")] = False,
    overrides: Annotated[
        list[str] | None, typer.Option("--set", help="Override a spec key, e.g. --set seed=2 (repeatable).")
    ] = None,
) -> None:
    """Generate a dataset and write it with a JSON sidecar (<stem>.json)."""
    from ga_nas.datasets.make import make_dataset_file

    made = make_dataset_file(spec, out=out, force=force, overrides=overrides or ())
    splits = ", ".join(f"{k} {v:,}" for k, v in made.sidecar.splits.items())
    typer.echo(f"wrote {made.path}: {len(made.frame):,} rows ({splits}), {made.frame.shape[1]} columns")
    typer.echo(f"      {made.sidecar_path} (sidecar), fingerprint {made.sidecar.fingerprint}")


@dataset_app.command("info")
def info(
    path: Annotated[Path, typer.Argument(help="A dataset file (.parquet, .pq or .csv).")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    columns: Annotated[
        str | None, typer.Option("--columns", help="Comma-separated columns that must be present, numeric and finite.")
    ] = None,
) -> None:
    """Columns with units and ranges, split sizes and the fingerprint of a dataset file."""
    from ga_nas.datasets.io import describe_dataset, json_text, read_dataset

    required = [c.strip() for c in columns.split(",") if c.strip()] if columns else None
    summary = describe_dataset(read_dataset(path, columns=required))
    if as_json:
        typer.echo(json_text(summary), nl=False)
        return
    typer.echo(_format_summary(summary))


def _number(value: float | None) -> str:
    return "" if value is None else f"{value:.6g}"


def _format_summary(summary: dict[str, Any]) -> str:
    lines = [f"{summary['path']}  ({summary['format']}, {summary['rows']:,} rows, {len(summary['columns'])} columns)"]
    sidecar = summary["sidecar"]
    if sidecar is None:
        lines.append(f"fingerprint  {summary['fingerprint']}  (no sidecar)")
    else:
        state = "matches the sidecar" if sidecar["fingerprint_matches"] else (
            f"DIFFERS from the sidecar's {sidecar['fingerprint']}: the file changed after it was made"
        )
        lines.append(f"fingerprint  {summary['fingerprint']}  ({state})")
        made = f"made by      ga-nas {sidecar['ga_nas_version']}"
        if sidecar.get("spec_file"):
            made += f" from {sidecar['spec_file']}"
        lines.append(made + f" (name {sidecar['name']}, seed {sidecar['seed']})")
    if summary["splits"] is not None:
        lines.append("splits       " + ", ".join(f"{k} {v:,}" for k, v in summary["splits"].items()))
    rows = [("column", "unit", "dtype", "min", "max")]
    for name, col in summary["columns"].items():
        rows.append((name, col["unit"], col["dtype"], _number(col["min"]), _number(col["max"])))
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    lines.append("")
    for r in rows:
        left = "  ".join(r[i].ljust(widths[i]) for i in range(3))
        right = "  ".join(r[i].rjust(widths[i]) for i in range(3, 5))
        lines.append(f"{left}  {right}".rstrip())
    return "\n".join(lines)

