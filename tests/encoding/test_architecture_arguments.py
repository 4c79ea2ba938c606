"""Python API misuse of Architecture: a TypeError or ValueError that names the argument, never a
silently wrong network (a bare string used to become its letters: inputs="Fy" -> ('F', 'y'))."""

from __future__ import annotations

import pytest

from ga_nas.encoding import Architecture, ArchitectureError
from ga_nas.errors import ConfigError


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(inputs="Fy", outputs=("mu",)), r"Architecture: inputs must be a sequence of signal names, such as \('Fy',\)"),
        (dict(inputs=("Fy",), outputs="mu"), r"Architecture: outputs must be a sequence .* got str 'mu'"),
        (dict(inputs=("Fy", 3), outputs=("mu",)), r"Architecture: inputs\[1\] must be a str .* got int 3"),
        (dict(inputs=5, outputs=("mu",)), r"Architecture: inputs must be a sequence .* got int 5"),
        (dict(inputs=("Fy",), outputs=("mu",), hidden=(3,), activations="tanh"), r"activations must be a sequence"),
        (dict(inputs=("Fy",), outputs=("mu",), output_activation=None), r"output_activation must be a str"),
    ],
)
def test_arguments_of_the_wrong_type_are_a_type_error_naming_them(kwargs, message):
    with pytest.raises(TypeError, match=message):
        Architecture(**kwargs)


@pytest.mark.parametrize("name", ["", "  "])
def test_an_empty_name_is_a_value_error_naming_its_place(name):
    with pytest.raises(ValueError, match=r"architecture: inputs\[1\] is an empty name") as info:
        Architecture(("Fy", name), ("mu",))
    # still the ConfigError the CLI prints as one line
    assert isinstance(info.value, ArchitectureError) and isinstance(info.value, ConfigError)
    with pytest.raises(ValueError, match=r"outputs\[0\] is an empty name"):
        Architecture(("Fy",), (name,))


def test_value_errors_of_every_kind_are_value_errors_and_config_errors():
    for kwargs in (dict(inputs=(), outputs=("mu",)), dict(inputs=("Fy", "Fy"), outputs=("mu",)),
                   dict(inputs=("Fy",), outputs=("mu",), hidden=(0,), activations=("tanh",)),
                   dict(inputs=("Fy",), outputs=("mu",), output_activation="relu")):
        with pytest.raises(ValueError) as info:
            Architecture(**kwargs)
        assert isinstance(info.value, ConfigError)


def test_from_dict_refuses_a_bare_string_too():
    with pytest.raises(TypeError, match="inputs must be a sequence"):
        Architecture.from_dict({"inputs": "Fy", "outputs": ["mu"]})
    assert Architecture.from_dict({"inputs": ["Fy"], "outputs": ["mu"]}).inputs == ("Fy",)
