"""Library errors name options by their parameter; only the CLI spells them as flags."""

from __future__ import annotations

import pytest

from ga_nas.cli.app import flag_of
from ga_nas.errors import ConfigError, option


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
