"""Command-line interface (typer)."""

from ga_nas.cli.app import app, main

__all__ = ["app", "main"]
