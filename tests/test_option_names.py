"""Library errors name options by their parameter; only the CLI spells them as flags."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from ga_nas.cli.app import flag_of
from ga_nas.errors import ConfigError, option

ROOT = Path(__file__).resolve().parents[1]


def test_a_marker_reads_as_the_parameter_from_python_and_as_the_flag_in_the_cli() -> None:
    exc = ConfigError(f"{option('member')} 0: ranks start at 1; add {option('retrain')} to train it again")
    assert str(exc) == "'member' 0: ranks start at 1; add 'retrain' to train it again"
    assert exc.render(flag_of) == "--member 0: ranks start at 1; add --retrain to train it again"


def test_flags_use_dashes_and_the_cli_table() -> None:
    assert flag_of("break_lock") == "--break-lock"
    assert flag_of("set_values") == "--set"


def test_a_message_without_markers_is_unchanged() -> None:
    assert ConfigError("plain {braces} stay").render(flag_of) == "plain {braces} stay"


@pytest.mark.parametrize("bad", ["Member", "--member", "", "a b"])
def test_a_bad_option_name_is_refused(bad: str) -> None:
    with pytest.raises(ValueError, match="option name"):
        option(bad)


# --------------------------------------------------------------------------- no flags outside ga_nas/cli

#: What a command-line flag looks like: two dashes and a lower-case word (``--out``, ``--break-lock``),
#: not part of a longer dash run (``----``) or of a word (``a--b``).
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]+")

#: Files whose messages are converted by another branch of issue 14 (the integrator empties this
#: list after merging them). Nothing else may spell a flag.
NOT_YET_CONVERTED: tuple[str, ...] = ()


def _string_parts(tree: ast.AST) -> list[tuple[int, str]]:
    """Every string literal of a module, docstrings included, with its line; f-strings by their literal parts."""
    parts = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            parts.append((node.lineno, node.value))
    return parts  # an f-string's literal parts are ast.Constant nodes inside its ast.JoinedStr


def flags_in_library(root: Path, skip: tuple[str, ...] = NOT_YET_CONVERTED) -> list[str]:
    """``path:line: flag`` for every flag spelled in a string literal of ``root``'s package outside ``cli/``."""
    found = []
    for path in sorted((root / "ga_nas").rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("ga_nas/cli/") or rel.startswith(skip):
            continue
        for line, text in _string_parts(ast.parse(path.read_text(encoding="utf-8"), rel)):
            found += [(rel, line, m.group()) for m in FLAG.finditer(text)]
    return [f"{rel}:{line}: {flag}" for rel, line, flag in sorted(found)]


def test_no_library_string_spells_a_command_line_flag() -> None:
    found = flags_in_library(ROOT)
    assert not found, "flags outside ga_nas/cli (name the option with ga_nas.errors.option):\n" + "\n".join(found)


def test_the_flag_scan_finds_flags_in_strings_docstrings_and_f_strings(tmp_path: Path) -> None:
    package = tmp_path / "ga_nas"
    (package / "cli").mkdir(parents=True)
    (package / "cli" / "app.py").write_text('HELP = "--out is fine here"\n')
    (package / "lib.py").write_text(
        '"""Module doc: use --force."""\n'
        "x = 1\n"
        'def f(out):\n    raise ValueError(f"--out {out}: exists; see --break-lock")\n'
        "# a comment about --seed is not a string\n"
        'RULE = "----------"; ARROW = "a-->b"; MINUS = "x --3"; WORD = "pre--post"\n'
    )
    assert flags_in_library(tmp_path, skip=()) == [
        "ga_nas/lib.py:1: --force",
        "ga_nas/lib.py:4: --break-lock",
        "ga_nas/lib.py:4: --out",
    ]


def test_an_error_that_wraps_another_keeps_its_markers() -> None:
    inner = ConfigError(f"{option('split')} 'x': allowed are train, val, test")
    outer = ConfigError(f"d.csv: {inner.raw_message}")
    assert outer.render(flag_of) == "d.csv: --split 'x': allowed are train, val, test"
    assert str(outer) == "d.csv: 'split' 'x': allowed are train, val, test"
    assert ConfigError(f"d.csv: {inner}").render(flag_of) == str(outer)  # an f-string renders the Python names


def cli_flags() -> set[str]:
    """Every flag of every ``ga-nas`` command."""
    from typer.main import get_command

    from ga_nas.cli.app import _register_commands, app

    _register_commands()
    flags: set[str] = set()
    stack = [get_command(app)]
    while stack:
        command = stack.pop()
        stack += list(getattr(command, "commands", {}).values())
        flags |= {opt for param in command.params for opt in getattr(param, "opts", ()) if opt.startswith("--")}
    return flags


def option_names_in_library(root: Path) -> dict[str, str]:
    """``name -> path:line`` of every ``option("name")`` call outside ``ga_nas/cli``."""
    names = {}
    for path in sorted((root / "ga_nas").rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("ga_nas/cli/"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), rel)):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "option"
                    and node.args and isinstance(node.args[0], ast.Constant)):
                names.setdefault(node.args[0].value, f"{rel}:{node.lineno}")
    return names


def test_every_option_a_library_message_names_is_a_flag_of_the_cli() -> None:
    flags = cli_flags()
    assert {"--out", "--force", "--set", "--split"} <= flags
    names = option_names_in_library(ROOT)
    assert {"split", "overrides", "overwrite"} <= set(names)
    unknown = {f"{where}: {name} -> {flag_of(name)}" for name, where in names.items() if flag_of(name) not in flags}
    assert not unknown, f"option names whose flag no command has (add them to ga_nas.cli.app.FLAGS): {sorted(unknown)}"


def test_the_cli_table_names_flags_the_commands_have() -> None:
    from ga_nas.cli.app import FLAGS

    flags = cli_flags()
    assert set(FLAGS.values()) <= flags, set(FLAGS.values()) - flags
    for name in FLAGS:  # an entry is only for a flag that is not the default spelling
        assert FLAGS[name] != "--" + name.replace("_", "-")
