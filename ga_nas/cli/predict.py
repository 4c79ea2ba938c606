"""``ga-nas predict``: any saved network on any data file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ga_nas.cli.app import app


@app.command("predict")
def predict(
    model: Annotated[Path, typer.Argument(help="A saved network: folder with model.json + model.safetensors.")],
    data: Annotated[Path, typer.Argument(help="Data with the network's input columns (.csv, .parquet).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output file (.csv or .parquet): the data and the predictions.")],
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing output file.")] = False,
) -> None:
    """Predict the network's outputs for every row of DATA.

    Writes the data's columns followed by <output>_hat for each output (original units). Derived inputs such as Fy_Fz = Fy / Fz are computed from their base columns. For the data of the model's own run without a split column, the run's split of every row is added as the column split.
    """
    from ga_nas.prediction import predict_file

    result = predict_file(model, data, out, force=force)
    split = ", split (the model's run split of this data)" if result.split_source == "run" else ""
    typer.echo(f"wrote {result.path}: {result.rows:,} rows, {', '.join(result.inputs)} -> "
               f"{', '.join(o + '_hat' for o in result.outputs)}{split}")
