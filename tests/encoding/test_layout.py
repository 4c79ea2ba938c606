from __future__ import annotations

import itertools
import json

import pytest

from ga_nas.config.ga import EncodingConfig
from ga_nas.encoding import ACTIVATIONS, Architecture, Genome, GenomeLayout, bits_for
from ga_nas.errors import CheckpointError, ConfigError

# Table 4.2 has four activation types per layer; ga-nas has three real ones, so the table's
# layout is built directly with four choices (a repeat is allowed at the layout level).
FOUR_CHOICES = ("linear", "logistic", "tanh", "tanh")


def table_4_2_layout(code: str = "binary") -> GenomeLayout:
    return GenomeLayout(
        ["in1", "in2", "in3"],
        ["mu"],
        hidden=[(0, 7), (0, 7)],
        hidden_activations=FOUR_CHOICES,
        output_activations=FOUR_CHOICES,
        code=code,  # type: ignore[arg-type]
    )


def test_table_4_2_bitstring_decodes_as_in_the_thesis():
    layout = table_4_2_layout()
    assert layout.length == 15
    assert [(f.name, f.start, f.stop) for f in layout.fields] == [
        ("inputs", 0, 3),
        ("hidden1", 3, 6),
        ("hidden2", 6, 9),
        ("activation1", 9, 11),
        ("activation2", 11, 13),
        ("output_activation", 13, 15),
    ]
    genome = Genome("101 110 100 11 10 01")
    assert layout.field_codes(genome) == {
        "inputs": (1, 0, 1),
        "hidden1": 6,
        "hidden2": 4,
        "activation1": 3,
        "activation2": 2,
        "output_activation": 1,
    }
    arch = layout.decode(genome)
    assert arch.inputs == ("in1", "in3")
    assert arch.hidden == (6, 4)
    assert arch.activations == (FOUR_CHOICES[3], FOUR_CHOICES[2])
    assert arch.output_activation == FOUR_CHOICES[1]


def test_gray_code_reads_the_table_bits_differently():
    # 110 is 6 in binary and 4 in reflected Gray code; 100 is 4 and 7.
    codes = table_4_2_layout("gray").field_codes("101 110 100 11 10 01")
    assert (codes["hidden1"], codes["hidden2"]) == (4, 7)
    assert (codes["activation1"], codes["activation2"], codes["output_activation"]) == (2, 3, 1)


def _fewest_flips_between_neighbours(code: str) -> list[int]:
    """For n = 0..15: the fewest bit flips that turn some genome of n nodes into one of n + 1."""
    field = GenomeLayout(["a"], ["y"], hidden=[(0, 16)], code=code).field("hidden1")  # type: ignore[arg-type]
    codes_of: dict[int, list[Genome]] = {}
    for c in range(field.n_codes):
        codes_of.setdefault(field.choices[field.index_of_code(c)], []).append(Genome(field.bits_of_code(c)))
    return [min(a.hamming(b) for a in codes_of[n] for b in codes_of[n + 1]) for n in range(16)]


def test_gray_code_steps_to_every_neighbouring_node_count_with_one_flip():
    assert _fewest_flips_between_neighbours("gray") == [1] * 16
    # Plain binary has Hamming cliffs: 7 -> 8 nodes is code 15 (01111) or 14 -> 16 (10000).
    binary = _fewest_flips_between_neighbours("binary")
    assert max(binary) == 4 and binary[7] == 4


def test_default_layout_matches_the_first_thesis_run():
    # Sec. 5.4.5: inputs chosen among the candidates, at most 16 and 8 hidden nodes, activations
    # chosen from three for hidden and output layers.
    layout = GenomeLayout.from_config(EncodingConfig(), ["Fy", "Mz", "Fz"], ["alpha", "mu"])
    assert layout.describe() == (
        "inputs[0:3] hidden1[3:8] hidden2[8:12] activation1[12:14] activation2[14:16] output_activation[16:18]"
    )
    assert layout.hidden_max == (16, 8)


def test_second_thesis_run_has_no_activation_bits():
    config = EncodingConfig.model_validate(
        {
            "hidden1": {"max": 32},
            "hidden2": {"max": 8},
            "activations": {"hidden": ["tanh"], "output": ["linear"]},
        }
    )
    layout = GenomeLayout.from_config(config, ["Fy", "Mz", "Fz"], ["alpha", "mu"])
    assert [f.width for f in layout.fields] == [3, 6, 4, 0, 0, 0]
    # The network the second run converged to: one hidden layer of 30 tanh nodes.
    thesis_net = Architecture(["Fy", "Mz", "Fz"], ["alpha", "mu"], [30], ["tanh"], "linear")
    assert layout.decode(layout.encode(thesis_net)) == thesis_net


def test_the_mapping_of_surplus_codes():
    # 0..16 nodes: 17 choices in 5 bits; code c -> floor(17 c / 32), ordered, one or two codes each.
    layout = GenomeLayout(
        ["a"], ["y"], hidden=[(0, 16)], hidden_activations=["tanh"], output_activations=["linear"]
    )
    field = layout.field("hidden1")
    sizes = [field.choices[field.index_of_code(c)] for c in range(32)]
    assert sizes == [17 * c // 32 for c in range(32)]
    assert sizes == sorted(sizes) and set(sizes) == set(range(17))
    assert max(sizes.count(s) for s in range(17)) == 2
    # Three activations in two bits: linear gets codes 0 and 1.
    three = GenomeLayout(["a"], ["y"], hidden=[], output_activations=ACTIVATIONS).field("output_activation")
    assert [three.choices[three.index_of_code(c)] for c in range(4)] == [
        "linear",
        "linear",
        "logistic",
        "tanh",
    ]


def test_hidden_and_input_rules():
    layout = GenomeLayout(["a", "b", "c"], ["y"], hidden=[(0, 7), (0, 7)])
    no_hidden = layout.decode("011 000 101 10 11 00")
    assert no_hidden.hidden == () and no_hidden.activations == ()
    one_hidden = layout.decode("011 101 000 10 11 00")
    assert one_hidden.hidden == (5,) and one_hidden.activations == ("logistic",)
    # All-zero input mask: every candidate input.
    assert layout.decode("000 101 000 10 11 00").inputs == ("a", "b", "c")
    # Ignored fields do not reach the key.
    assert layout.key("011 000 101 10 11 00") == layout.key("011 000 000 00 00 00")
    assert layout.key("011 101 000 10 11 00") == layout.key("011 101 000 10 00 00")
    assert layout.key("000 101 000 10 11 00") == layout.key("111 101 000 10 00 00")


def test_min_makes_a_layer_mandatory():
    layout = GenomeLayout(["a"], ["y"], hidden=[(2, 5), (0, 3)])
    assert layout.field("hidden1").choices == (2, 3, 4, 5)
    for bits in itertools.product((0, 1), repeat=layout.length):
        assert 2 <= layout.decode(bits).hidden[0] <= 5
    with pytest.raises(ConfigError, match="hidden layer 1 is absent; the layout allows 2..5"):
        layout.encode(Architecture(["a"], ["y"]))


def test_unreachable_layers_take_no_bits():
    layout = GenomeLayout(["a", "b"], ["y"], hidden=[(0, 0), (0, 8)], hidden_activations=["tanh"])
    assert [f.name for f in layout.fields] == ["inputs", "output_activation"]
    assert layout.hidden_max == (0, 0)
    assert layout.n_architectures == 3 * 3


def test_single_candidate_or_fixed_inputs_take_no_bits():
    assert GenomeLayout(["a"], ["y"]).field("inputs").width == 0
    fixed = GenomeLayout(["a", "b"], ["y"], select_inputs=False)
    assert fixed.field("inputs").width == 0
    assert all(fixed.decode(fixed.random(_rng(s))).inputs == ("a", "b") for s in range(5))


def test_a_layout_without_free_fields_has_one_network():
    layout = GenomeLayout(
        ["a"], ["y"], hidden=[(4, 4)], hidden_activations=["tanh"], output_activations=["linear"]
    )
    assert layout.length == 0 and layout.n_architectures == 1
    assert layout.decode(Genome("")) == Architecture(["a"], ["y"], [4], ["tanh"], "linear")


@pytest.mark.parametrize(
    "layout",
    [
        GenomeLayout(["a", "b", "c"], ["y", "z"], hidden=[(0, 7), (0, 7)]),
        GenomeLayout(["a", "b"], ["y"], hidden=[(0, 5), (1, 3)], hidden_activations=["tanh", "logistic"]),
        GenomeLayout(
            ["a", "b", "c"],
            ["y"],
            hidden=[(0, 4), (0, 2), (0, 1)],
            hidden_activations=["tanh", "logistic"],
            code="gray",
        ),
        table_4_2_layout(),
    ],
    ids=["2x7", "mandatory-second", "three-layers-gray", "table-4.2"],
)
def test_exhaustive_count_of_distinct_networks(layout):
    keys = {layout.key(bits) for bits in itertools.product((0, 1), repeat=layout.length)}
    assert len(keys) == layout.n_architectures


def test_bits_for():
    assert [bits_for(n) for n in (1, 2, 3, 4, 5, 8, 9, 17)] == [0, 1, 2, 2, 3, 3, 4, 5]


def test_to_dict_round_trip_through_json():
    layout = GenomeLayout(["Fy", "Mz"], ["mu"], hidden=[(1, 9), (0, 3)], code="gray")
    data = json.loads(json.dumps(layout.to_dict()))
    assert GenomeLayout.from_dict(data) == layout
    data["fields"][1]["stop"] = 99
    with pytest.raises(CheckpointError, match="field positions differ"):
        GenomeLayout.from_dict(data)
    with pytest.raises(CheckpointError, match="schema"):
        GenomeLayout.from_dict({**layout.to_dict(), "schema": "other/9"})


def test_wrong_length_is_refused_with_the_layout():
    layout = table_4_2_layout()
    with pytest.raises(ConfigError, match=r"genome of 14 bits, the layout has 15: inputs\[0:3\]"):
        layout.decode("10111010011100")


@pytest.mark.parametrize(
    "arch, message",
    [
        (Architecture(["a"], ["other"]), "outputs"),
        (Architecture(["d"], ["y"]), "unknown inputs"),
        (Architecture(["b", "a"], ["y"]), "candidates' order"),
        (Architecture(["a"], ["y"], [8], ["tanh"]), "hidden layer 1 has 8 nodes; the layout allows 0..7"),
        (Architecture(["a"], ["y"], [1, 1, 1], ["tanh"] * 3), "at most 2"),
        (Architecture(["a"], ["y"], [3], ["tanh"], "logistic"), "output_activation = 'logistic'"),
    ],
)
def test_encode_refuses_networks_outside_the_search_space(arch, message):
    layout = GenomeLayout(
        ["a", "b", "c"], ["y"], hidden=[(0, 7), (0, 7)], output_activations=["linear", "tanh"]
    )
    with pytest.raises(ConfigError, match=message):
        layout.encode(arch)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"inputs": []}, "at least one of inputs"),
        ({"inputs": ["a", "a"]}, "repeated name"),
        ({"hidden": [(3, 2)]}, r"hidden1.max \(2\) must be >= min \(3\)"),
        ({"hidden": [(0, -1)]}, "integers >= 0"),
        ({"hidden_activations": ["relu"]}, "unknown activation 'relu'"),
        ({"output_activations": []}, "at least one activation"),
        ({"code": "ternary"}, "binary' or 'gray"),
    ],
)
def test_bad_layouts_are_refused(kwargs, message):
    args = {"inputs": ["a", "b"], "outputs": ["y"], **kwargs}
    with pytest.raises(ConfigError, match=message):
        GenomeLayout(args.pop("inputs"), args.pop("outputs"), **args)


def _rng(seed: int):
    import numpy as np

    return np.random.default_rng(seed)


def test_random_genomes_are_reproducible_and_uniform():
    layout = GenomeLayout(["a", "b", "c"], ["y"])
    assert layout.random(_rng(3)) == layout.random(_rng(3))
    rng = _rng(0)
    ones = sum(sum(layout.random(rng).bits) for _ in range(2000)) / (2000 * layout.length)
    assert abs(ones - 0.5) < 0.01
