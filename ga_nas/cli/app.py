"""The ``ga-nas`` command line: a thin layer over the public functions of the package.

Each command module (``ga_nas/cli/<name>.py``) registers its commands on :data:`app` and
holds no logic of its own: it parses options, calls one public function, prints the result.
Heavy imports (torch, pandas) happen inside the command functions so that ``--help`` and
light commands start quickly.

Errors derived from :class:`ga_nas.errors.GaNasError` are printed as one line on stderr and
end the process with a non-zero status; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import typer

from ga_nas.errors import GaNasError

app = typer.Typer(
    name="ga-nas",
    help="Design neural networks by genetic algorithm; estimate tyre-road friction with them.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _print_version(value: bool) -> None:
    if value:
        from ga_nas import __version__

        typer.echo(f"ga-nas {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", is_eager=True, callback=_print_version
    ),
) -> None:
    """Design neural networks by genetic algorithm; estimate tyre-road friction with them."""


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the ``ga-nas`` console script."""
    _register_commands()
    try:
        app(args=list(argv) if argv is not None else None, prog_name="ga-nas")
    except GaNasError as exc:
        print(f"ga-nas: error: {exc}", file=sys.stderr)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        print("ga-nas: interrupted", file=sys.stderr)
        sys.exit(130)


_registered = False


def _register_commands() -> None:
    """Import the command modules; each adds its commands to :data:`app`."""
    global _registered
    if _registered:
        return
    import importlib

    for name in COMMAND_MODULES:
        importlib.import_module(f"ga_nas.cli.{name}")
    _registered = True


# One module per command group; add new modules here.
COMMAND_MODULES: tuple[str, ...] = ("dataset", "train", "run", "estimate", "export", "config", "predict")
