"""``ga-nas config schema`` and ``ga-nas config init``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ga_nas.cli.app import app

config_app = typer.Typer(
    name="config",
    help="The configuration schema; a starter configuration for your own data.",
    no_args_is_help=True,
)
app.add_typer(config_app, name="config")


def _columns(text: str, flag: str, what: str, example: str) -> list[str]:
    from ga_nas.errors import ConfigError

    names = [c.strip() for c in text.split(",") if c.strip()]
    if not names:
        raise ConfigError(f"{flag}: give at least one {what} column, e.g. {flag} {example}")
    return names


@config_app.command("schema")
def schema(
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON Schema of a run configuration.")] = False,
) -> None:
    """Every configuration key with its type, default, allowed values and meaning (docs/configuration.md)."""
    from ga_nas.config.schema_doc import schema_json, schema_markdown

    if as_json:
        typer.echo(json.dumps(schema_json(), indent=2))
    else:
        typer.echo(schema_markdown(), nl=False)


@config_app.command("init")
def init(
    data: Annotated[Path, typer.Option("--data", help="Your data file (.csv, .parquet).")],
    inputs: Annotated[str, typer.Option("--inputs", help="Candidate input columns, comma-separated, e.g. x1,x2,x3.")],
    outputs: Annotated[str, typer.Option("--outputs", help="Output columns, comma-separated, e.g. y.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The config file to write (.yaml).")] = Path("run.yaml"),
    name: Annotated[str | None, typer.Option("--name", help="Run name (default: from the data file's name).")] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing config file.")] = False,
) -> None:
    """Write a commented starter run configuration for DATA (checked before it is written)."""
    from ga_nas.datasets.starter import write_starter_config

    usage = (  # shown in the file's header, after ``ga-nas run``
        "ga-nas export <run directory> --out <folder>",
        f"ga-nas predict <folder> {data.name} --out predictions.csv",
        f"ga-nas evaluate <folder> {data.name} --split test",
    )
    ins, outs = _columns(inputs, "--inputs", "input", "x1,x2"), _columns(outputs, "--outputs", "output", "y")
    made = write_starter_config(data, ins, outs, out, name=name, force=force, usage=usage)
    split = "its split column" if made.split == "column" else "a random 70/15/15 split"
    typer.echo(f"wrote {made.path}: {made.rows:,} rows of {data}, {split}")
    typer.echo(f"run it with: ga-nas run {made.path}")
