"""The ``ga-nas`` command line: a thin layer over the public functions of the package.

Each command module (``ga_nas/cli/<name>.py``) registers its commands on :data:`app` and
holds no logic of its own: it parses options, calls one public function, prints the result.
Heavy imports (torch, pandas) happen inside the command functions so that ``--help`` and
light commands start quickly.

Errors derived from :class:`ga_nas.errors.GaNasError`, every ``OSError`` (a read-only or full
disk, a path that is a file) and click's usage errors (an unknown command or option, a missing
argument, an option value of the wrong type or range) are printed as one line on stderr and end
the process with status 2; anything else is a bug and keeps its traceback. Exit statuses: docs/operations.md.
Warnings derived from :class:`ga_nas.errors.GaNasWarning` are printed as one line each,
``ga-nas: warning: ...``, on stderr.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Sequence

import typer

from ga_nas.errors import GaNasError, GaNasWarning, os_error_message, render_options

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


class _Interrupted(BaseException):
    """Ctrl-C or SIGTERM outside a run. Not a KeyboardInterrupt, which typer turns into a silent
    exit 130."""


_interrupted = False


def _raise_interrupted(signum: int, frame: object) -> None:
    global _interrupted
    from ga_nas.interrupts import note_raised

    _interrupted = True  # read when library code (pydantic-core) wraps the exception in its own
    note_raised(signum)  # until it arrives: C code may drop it (ga_nas.interrupts)
    raise _Interrupted(signum)


def _interrupted_line(exc: BaseException) -> str:
    import signal

    signum = exc.args[0] if exc.args and isinstance(exc.args[0], int) else None
    return "ga-nas: interrupted" + ("" if signum is None else f" ({signal.Signals(signum).name})")


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the ``ga-nas`` console script."""
    shown_before = warnings.showwarning

    def show(message, category, *args, **kwargs):  # type: ignore[no-untyped-def]
        if issubclass(category, GaNasWarning):
            print(f"ga-nas: warning: {render_options(str(message), flag_of)}", file=sys.stderr)
        else:
            shown_before(message, category, *args, **kwargs)

    with warnings.catch_warnings():
        warnings.showwarning = show
        _main(argv)


def _main(argv: Sequence[str] | None) -> None:
    import signal
    import threading

    from ga_nas.interrupts import note_taken, redeliver_swallowed_interrupts

    previous: dict[int, object] = {}
    if threading.current_thread() is threading.main_thread():
        # a run installs its own handlers while it runs (a stop request)
        previous = {s: signal.signal(s, _raise_interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        # an interrupt raised inside a finalizer (torch's imports run many) would be dropped
        with redeliver_swallowed_interrupts(_Interrupted, KeyboardInterrupt):
            _register_commands()
            # click's own handling is off (standalone_mode=False) so that a usage error ends as
            # every other bad input does: one line, exit 2 (below)
            status = app(args=list(argv) if argv is not None else None, prog_name="ga-nas", standalone_mode=False)
        if isinstance(status, int) and not isinstance(status, bool) and status:  # typer.Exit(code)
            sys.exit(status)
    except _Interrupted as exc:
        note_taken()
        print(_interrupted_line(exc), file=sys.stderr)
        sys.exit(130)
    except GaNasError as exc:
        print(f"ga-nas: error: {exc.render(flag_of)}", file=sys.stderr)
        sys.exit(exc.exit_code)
    except OSError as exc:
        print(f"ga-nas: error: {os_error_message(exc)}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print("ga-nas: interrupted", file=sys.stderr)
        sys.exit(130)
    except Exception as exc:
        if _is_click(exc, "NoArgsIsHelpError"):  # `ga-nas` alone: the help is printed already
            sys.exit(exc.exit_code)  # type: ignore[attr-defined]
        if _is_click(exc, "UsageError"):  # an unknown command or option, a missing or bad value
            given = list(argv) if argv is not None else sys.argv[1:]
            ctx = getattr(exc, "ctx", None)
            where = ctx.command_path if ctx is not None else _command_path(given)
            message = _with_given_value(exc, given)
            print(f"ga-nas: error: {message} (see {where} -h)", file=sys.stderr)
            sys.exit(2)
        if _is_click(exc, "ClickException"):
            print(f"ga-nas: error: {_one_line(exc.format_message())}", file=sys.stderr)  # type: ignore[attr-defined]
            sys.exit(exc.exit_code)  # type: ignore[attr-defined]
        if _is_click(exc, "Abort"):  # click's form of a KeyboardInterrupt or an EOF inside a command
            print("ga-nas: interrupted", file=sys.stderr)
            sys.exit(130)
        if not _interrupted:
            raise
        # Ctrl-C landed inside code that turned it into its own error (pydantic-core building a
        # validator raises SchemaError): still an interrupt, not a bug
        print("ga-nas: interrupted", file=sys.stderr)
        sys.exit(130)
    finally:
        note_taken()  # the command is over: an interrupt of its start is not one of the next
        for signum, handler in previous.items():
            if handler is not None:  # None: installed from C, cannot be put back
                signal.signal(signum, handler)


def _is_click(exc: BaseException, name: str) -> bool:
    """Whether ``exc`` is of click's exception class ``name``: click's own, or the copy of click
    that typer carries since 0.2x (told apart by name, as typer's own error printer does)."""
    return any(cls.__name__ == name for cls in type(exc).__mro__)


def _with_given_value(exc: Exception, argv: list[str]) -> str:
    """A usage error's message on one line; a bad option value's with the value given (click's
    message says what is allowed, not what it got): the option's last value on the command line."""
    message = _one_line(exc.format_message())  # type: ignore[attr-defined]
    flags = [f for f in getattr(getattr(exc, "param", None), "opts", None) or () if f.startswith("-")]
    if not _is_click(exc, "BadParameter") or not flags:
        return message
    given = None
    for i, token in enumerate(argv):
        for flag in flags:
            if token == flag and i + 1 < len(argv):
                given = argv[i + 1]
            elif flag.startswith("--") and token.startswith(flag + "="):
                given = token[len(flag) + 1 :]
    return message if given is None else f"{message} (got {given!r})"


def _command_path(argv: list[str]) -> str:
    """``ga-nas`` and the (sub)command names that ``argv`` starts with: for an error that click
    raises without its context (a missing option value)."""
    command, path = typer.main.get_command(app), ["ga-nas"]
    for token in argv:
        sub = getattr(command, "commands", {}).get(token)
        if sub is None:
            break
        command = sub
        path.append(token)
    return " ".join(path)


def _one_line(text: str) -> str:
    """``text`` with its line breaks and runs of spaces made single spaces."""
    return " ".join(text.split())


#: Options whose flag is not ``--`` and the option's name with ``-`` for ``_``.
FLAGS: dict[str, str] = {
    "set_values": "--set",  # ga_nas.runner.resume_run(set_values=...)
    "overrides": "--set",  # KEY=VALUE strings (ga_nas.config.load_config, ga_nas.training.session)
    "overwrite": "--force",  # ga_nas.models.save_network, LookupTableEstimator.save
    "formats": "--format",  # ga_nas.export.export_member(formats=...)
}


def flag_of(name: str) -> str:
    """The command-line flag of the library option ``name`` (see :func:`ga_nas.errors.option`)."""
    return FLAGS.get(name, "--" + name.replace("_", "-"))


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
COMMAND_MODULES: tuple[str, ...] = (
    "dataset", "train", "run", "study", "estimate", "export", "config", "predict", "machine",
)
