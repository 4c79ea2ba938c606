"""``ga-nas machine``: this machine as a run records it, and the kernels in effect."""

from __future__ import annotations

import json
from typing import Annotated

import typer

from ga_nas.cli.app import app


@app.command("machine")
def machine(
    as_json: Annotated[bool, typer.Option("--json", help="Print the record as JSON.")] = False,
) -> None:
    """Print this machine's record (CPU, instruction set, BLAS, C library, pinned kernels).

    A run writes the same record into run.json; a resume on a machine whose record differs says so. The kernels are pinned for reproducible bits (docs/operations.md, machines).
    """
    from ga_nas.machine import machine_record

    record = machine_record()
    if as_json:
        typer.echo(json.dumps(record, indent=2))
        return
    kernels = record["kernels"]
    typer.echo(f"cpu        {record['cpu']} ({record['vendor']}), {record['cores']} cores, {record['system']}")
    typer.echo(f"isa        {' '.join(record['isa']) or '-'}")
    typer.echo("blas       " + ", ".join(f"{k}: {v}" for k, v in record["blas"].items()))
    typer.echo(f"libc       {record['libc'] or '-'}; python {record['python']}")
    pins = ", ".join(f"{k}={v}" for k, v in kernels["variables"].items()) or "-"
    state = "pinned" if kernels["pinned"] else f"not pinned (missing at start: {', '.join(kernels['missing'])})"
    typer.echo(f"kernels    {state}: {pins}")
    extra = [f"MKL CNR branch {kernels['mkl_cnr_branch']}" if "mkl_cnr_branch" in kernels else "",
             f"torch CPU capability {kernels['torch_cpu_capability']}" if "torch_cpu_capability" in kernels else ""]
    if any(extra):
        typer.echo(f"{'':<10} " + "; ".join(e for e in extra if e))
