"""What ``ga-nas export --format c`` prints: the files, and the check against Python."""

from __future__ import annotations

from typing import Any

import typer


def print_c_export(result: Any) -> None:
    export = result.export
    plan, generated = export.plan, export.generated
    nets = ", ".join("-".join(str(n) for n in net.sizes) for net in plan.networks)
    filt = "none" if plan.filter is None else f"{plan.filter.length},{plan.filter.threshold:g}"
    typer.echo(f"C          {generated.name}.h + {generated.name}.c: precision {generated.precision.name}, "
               f"network {nets}, {len(plan.signals)} inputs ({', '.join(s.name for s in plan.signals)}), filter {filt}")
    for net, fixed in zip(plan.networks, generated.fixed, strict=False):
        bounds = ", ".join(f"{o} {b:.2g}" for o, b in zip(net.outputs, fixed.output_bounds, strict=True))
        typer.echo(f"{'':<10} fixed point: |tanh error| <= {fixed.tanh_bound:.2g}; network outputs within {bounds}")
    if export.check is not None:
        print_check(export.check)
    typer.echo(f"wrote      {', '.join(p.name for p in result.files)} into {result.folder}")


def print_check(report: Any) -> None:
    typer.echo(f"check      {report.rows:,} samples in {report.series} series of {report.data}: "
               f"{' '.join(report.command)}")
    typer.echo(f"{'':<10} C {report.c_seconds:.3f} s (driver, file I/O included), "
               f"Python stream() {report.python_seconds:.2f} s")
    typer.echo("  largest |C - Python|   " + _cells(report.max_abs))
    typer.echo("  network outputs        " + "  ".join(
        f"{k} {v:.3g} (relative {report.net_max_rel[k]:.3g})" for k, v in report.net_max_abs.items()))
    if report.net_bounds:
        typer.echo(f"  stated bounds          {_cells(report.net_bounds)} "
                   f"({report.rows_outside_range} samples outside the saturation range not compared)")
    flags = ", ".join(f"{k} {n} (at a threshold {report.flags_at_threshold[k]})"
                      for k, n in report.flag_mismatches.items())
    typer.echo(f"  flags that differ      {flags}")
    for split, errors in report.filtered_error.items():
        typer.echo(f"  mean |mu_filtered - mu| {split:<5} ({errors['rows']:,} rows): Python {errors['python']:.6f}, "
                   f"C {errors['c']:.6f}")
    for what, ok in report.verdicts:
        typer.echo(f"  {'met' if ok else 'NOT MET':<8} {what}")


def _cells(values: dict[str, float]) -> str:
    return "  ".join(f"{k} {v:.3g}" for k, v in values.items())


def c_export_json(result: Any) -> dict[str, Any]:
    export = result.export
    generated = export.generated
    return {
        "folder": str(result.folder),
        "files": [str(p) for p in result.files],
        "precision": generated.precision.name,
        "name": generated.name,
        "inputs": [s.name for s in export.plan.signals],
        "output_bounds": [list(f.output_bounds) for f in generated.fixed],
        "check": None if export.check is None else export.check.to_dict(),
    }
