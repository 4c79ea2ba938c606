"""The command line's text forms (ga_nas.cli.parse) and the typed library functions they feed."""

from __future__ import annotations

import pytest

from ga_nas.cli.app import flag_of
from ga_nas.cli.parse import activation_names, column_names, hidden_sizes, series_spec
from ga_nas.errors import ConfigError
from ga_nas.training.session import architecture_from_options


def test_text_forms_become_typed_values() -> None:
    assert column_names(" Fy, Mz ,Fz", "--inputs") == ("Fy", "Mz", "Fz")
    assert hidden_sizes("30, 8") == (30, 8)
    assert hidden_sizes("0") == hidden_sizes("") == hidden_sizes(None) == ()
    assert activation_names("tanh, logistic") == ("tanh", "logistic") and activation_names(" ") == ()
    assert series_spec("auto") == series_spec(None) == "auto" and series_spec("none") is None
    assert series_spec("manoeuvre, wheel") == ["manoeuvre", "wheel"]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: column_names("Fy,,Mz", "--inputs"), "--inputs 'Fy,,Mz': give comma-separated column names"),
        (lambda: column_names(" ", "--outputs"), "--outputs ' ': give comma-separated column names"),
        (lambda: hidden_sizes("30,x"), "--hidden '30,x': 'x' is not an integer"),
        (lambda: hidden_sizes("30,0"), "--hidden '30,0': layer sizes must be >= 1 (got 0); --hidden 0 alone"),
        (lambda: series_spec(","), "--series ',': give auto, none or column names"),
    ],
)
def test_bad_text_is_refused_naming_the_flag(call, message) -> None:
    with pytest.raises(ConfigError) as info:
        call()
    assert str(info.value).startswith(message)


def test_the_library_takes_typed_values_and_names_its_parameters() -> None:
    arch = architecture_from_options(("Fy", "Mz"), ["mu"], (5, 3), "logistic", "linear")
    assert arch.describe() == "2-5(logistic)-3(logistic)-1(linear)"
    assert architecture_from_options(["Fy"], ["mu"], (4,), ["tanh"]).activations == ("tanh",)
    assert architecture_from_options(["Fy"], ["mu"]).hidden == ()
    cases = [
        ((["Fy", "Fy"], ["mu"]), "'inputs' 'Fy,Fy': a column is named twice", "--inputs 'Fy,Fy': a column"),
        (("Fy,Mz", ["mu"]), "'inputs' 'Fy,Mz': give a sequence of column names", "--inputs 'Fy,Mz'"),
        ((["Fy"], ["Fy"]), "'inputs' and 'outputs' share ['Fy']", "--inputs and --outputs share"),
        ((["Fy"], ["mu"], (3, 0)), "'hidden' [3, 0]: layer sizes must be integers >= 1", "--hidden [3, 0]"),
        ((["Fy"], ["mu"], (3,), "relu"), "'activation': unknown activation 'relu'", "--activation: unknown"),
        ((["Fy"], ["mu"], (3, 2), ("tanh",) * 3), "'activation' 'tanh,tanh,tanh': give one", "--activation 'tanh"),
        ((["Fy"], ["mu"], (), "tanh", "relu"), "'output_activation': unknown activation", "--output-activation: "),
    ]
    for args, python, cli in cases:
        with pytest.raises(ConfigError) as info:
            architecture_from_options(*args)
        assert str(info.value).startswith(python)
        assert info.value.render(flag_of).startswith(cli)
