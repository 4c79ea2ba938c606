from __future__ import annotations

import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError


def test_parameter_count_of_the_reference_network():
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (30,), ("tanh",))
    assert arch.n_params == 3 * 30 + 30 + 30 * 2 + 2 == 182
    assert arch.layer_sizes == (3, 30, 2)


def test_thesis_5_2_network_has_30_parameters():
    # Sec. 4.3.3: the 2-5-2-1 network mapping (Fy, Mz) -> mu has 30 free parameters.
    arch = Architecture(("Fy", "Mz"), ("mu",), (5, 2), ("logistic", "logistic"))
    assert arch.n_params == 30


def test_key_identifies_network_and_dict_round_trip():
    a = Architecture(["Fy", "Mz"], ["mu"], [5, 2], ["tanh", "logistic"], "linear")
    b = Architecture.from_dict(a.to_dict())
    assert a == b and a.key == b.key and hash(a) == hash(b)
    assert a.key != Architecture(["Fy", "Mz"], ["mu"], [5, 2], ["logistic", "tanh"]).key


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"inputs": ()}, "at least one input"),
        ({"hidden": (0,), "activations": ("tanh",)}, "size must be an integer >= 1"),
        ({"hidden": (3,), "activations": ()}, "need as many activations"),
        ({"hidden": (3,), "activations": ("relu",)}, "unknown activation 'relu'"),
    ],
)
def test_invalid_architectures_are_refused(kwargs, message):
    base = {"inputs": ("Fy",), "outputs": ("mu",), "hidden": (), "activations": ()}
    base.update(kwargs)
    with pytest.raises(ConfigError, match=message):
        Architecture(**base)
