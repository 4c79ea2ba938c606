"""``ga-nas train``: train one network on a dataset file."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ga_nas.cli.app import app
from ga_nas.config.training import TRAINER_KINDS


@app.command("train")
def train(
    data: Annotated[Path, typer.Option("--data", help="Dataset file (.parquet, .pq or .csv) with a split column.")],
    inputs: Annotated[str, typer.Option("--inputs", help="Input columns, comma-separated, e.g. Fy,Mz,Fz.")],
    outputs: Annotated[str, typer.Option("--outputs", help="Output columns, comma-separated, e.g. alpha,mu.")],
    hidden: Annotated[
        str, typer.Option("--hidden", help="Hidden layer sizes, e.g. 30 or 30,8; 0 or empty: no hidden layer.")
    ] = "0",
    activation: Annotated[
        str, typer.Option("--activation", help="Hidden activation(s): one for all or one per layer (linear, logistic, tanh).")
    ] = "tanh",
    output_activation: Annotated[str, typer.Option("--output-activation", help="Output activation.")] = "linear",
    trainer: Annotated[str | None, typer.Option("--trainer", help=f"Trainer kind: {', '.join(TRAINER_KINDS)} (default lm).")] = None,
    epochs: Annotated[int | None, typer.Option("--epochs", help="Maximum epochs.")] = None,
    restarts: Annotated[int | None, typer.Option("--restarts", help="Seeded initialisations; the best on val is kept.")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the initial weights (and mini-batches).")] = 0,
    scaling: Annotated[str | None, typer.Option("--scaling", help="minmax (default) or standard.")] = None,
    device: Annotated[str | None, typer.Option("--device", help="cpu (default), cuda or cuda:N.")] = None,
    config: Annotated[
        Path | None, typer.Option("--config", help="YAML with trainer settings (a 'training' section or the settings).")
    ] = None,
    overrides: Annotated[
        list[str] | None, typer.Option("--set", help="Override a trainer setting, e.g. --set mu_max=1e8 (repeatable).")
    ] = None,
    save: Annotated[Path | None, typer.Option("--save", help="Folder to write model.safetensors + model.json into.")] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite a model already in --save.")] = False,
    threads: Annotated[
        int, typer.Option("--threads", min=1, help="CPU threads, torch's and numpy's BLAS (default 1: bitwise repeatable, fastest for "
                                                   "networks this small on a busy machine; see docs/benchmarks.md).")
    ] = 1,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object with the result.")] = False,
) -> None:
    """Train one MLP with Levenberg-Marquardt or Adam and report the errors per split."""
    from ga_nas.cli.parse import activation_names, column_names, hidden_sizes
    from ga_nas.training.session import architecture_from_options, config_from_options, train_file

    arch = architecture_from_options(
        column_names(inputs, "--inputs"), column_names(outputs, "--outputs"), hidden_sizes(hidden),
        activation_names(activation), output_activation,
    )
    cfg = config_from_options(
        trainer, config, overrides or (), epochs=epochs, restarts=restarts, scaling=scaling, device=device
    )
    from ga_nas.training.threads import compute_threads

    # One thread by default, as the GA's workers use: for these small networks more threads
    # only add synchronisation, and on a loaded machine they wait on each other (measured:
    # 3-30-2 LM on 2,000 rows, 26-35 ms per epoch with 1 thread, 204-406 ms with 2, 2 busy cores).
    # The count covers torch and numpy's BLAS (the syrk of the Gauss-Newton grams).
    with compute_threads(threads):
        run = train_file(data, arch, cfg, seed=seed, save=save, force=force)
    if as_json:
        typer.echo(json.dumps(run.to_dict(), allow_nan=False))
        return
    typer.echo(_report(run))


def _report(run) -> str:
    r = run.result
    lines = [
        f"{r.network.architecture.describe()} ({r.n_params} parameters), trainer {r.trainer}, "
        f"{r.network.scaling} scaling",
        f"data {run.data_path}: {run.data_summary}",
        f"{r.status}: stopped by {r.stop_reason} after {r.epochs} epochs (best epoch {r.best_epoch}, "
        f"restart {r.best_restart} of {len(r.restarts)}), {r.wall_time_s:.2f} s, "
        f"{r.time_per_epoch_s * 1e3:.3g} ms per epoch",
    ]
    names = r.network.architecture.outputs
    width = max(len(n) for n in names)
    lines.append(f"RMSE (original units)  {'  '.join(f'{n:>{max(width, 10)}}' for n in names)}")
    for split in ("train", "val", "test"):
        rmse = r.rmse(split)
        cells = ["-".rjust(max(width, 10)) if rmse is None else f"{rmse[n]:>{max(width, 10)}.4g}" for n in names]
        lines.append(f"  {split:<20}  {'  '.join(cells)}")
    if run.saved is not None:
        lines.append(f"saved {run.saved / 'model.json'} and model.safetensors")
    return "\n".join(lines)
