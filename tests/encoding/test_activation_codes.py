"""``encoding.activation_codes``: three activations in two bits without a prior for one of them.

The thesis's mapping (``spread``) gives the first listed of three activations two of the four
codes; ``equal`` leaves the fourth code out of the genome space, and the GA's variation keeps its
genomes inside. Over all genomes each activation then has the same count, and every variation
maps the genome space one to one onto itself (so it keeps the shares).
"""

from __future__ import annotations

import itertools
import json
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.config.ga import EncodingConfig
from ga_nas.encoding import ACTIVATIONS, Architecture, Genome, GenomeLayout
from ga_nas.errors import ConfigError

THREE = ("linear", "logistic", "tanh")


def small_layout(activation_codes: str, code: str = "binary") -> GenomeLayout:
    """12 bits: 3 inputs, 0..3 and 0..1 hidden nodes, three activations in every layer."""
    return GenomeLayout(["a", "b", "c"], ["y"], hidden=[(0, 3), (0, 1)], hidden_activations=THREE,
                        output_activations=THREE, code=code, activation_codes=activation_codes)  # type: ignore[arg-type]


def all_genomes(layout: GenomeLayout):
    """Every genome of the layout's genome space (all bitstrings the layout accepts)."""
    for bits in itertools.product((0, 1), repeat=layout.length):
        if layout.is_valid(bits):
            yield Genome(bits)


def activation_counts(layout: GenomeLayout) -> dict[str, Counter]:
    """Layer -> activation -> number of genomes of the space whose network has that activation
    in that layer (genomes without the layer are not counted for it)."""
    counts: dict[str, Counter] = {"hidden 1": Counter(), "hidden 2": Counter(), "output": Counter()}
    for genome in all_genomes(layout):
        arch = layout.decode(genome)
        for i, act in enumerate(arch.activations):
            counts[f"hidden {i + 1}"][act] += 1
        counts["output"][arch.output_activation] += 1
    return counts


def favoured(counts: dict[str, Counter], allowed: tuple[str, ...]) -> list[str]:
    """The layers in which some allowed activation has more genomes than another."""
    return [layer for layer, c in counts.items() if len({c[a] for a in allowed}) != 1]


@pytest.mark.parametrize("code", ["binary", "gray"])
def test_over_all_genomes_each_activation_has_the_same_count(code):
    counts = activation_counts(small_layout("equal", code))
    assert favoured(counts, THREE) == []
    assert set(counts["output"].values()) == {2**3 * 4 * 2 * 3 * 3}  # masks x sizes x ... / 3 outputs


def test_the_count_finds_the_thesis_mappings_prior():
    # the same count fails for the thesis's mapping: linear has codes 0 and 1 of four
    counts = activation_counts(small_layout("spread"))
    assert favoured(counts, THREE) == ["hidden 1", "hidden 2", "output"]
    assert counts["output"]["linear"] == 2 * counts["output"]["tanh"] == 2 * counts["output"]["logistic"]


def test_the_thesis_run_1_layout_gives_each_activation_a_third():
    config = EncodingConfig.model_validate({"activation_codes": "equal"})  # thesis run 1: 16, 8, three activations
    layout = GenomeLayout.from_config(config, [f"x{i}" for i in range(6)], ["alpha", "mu_u", "mu"])
    for name in ("activation1", "activation2", "output_activation"):
        field = layout.field(name)
        valid = [c for c in range(field.n_codes) if field.is_valid_code(c)]
        assert Counter(field.choices[field.index_of_code(c)] for c in valid) == Counter(THREE)
    rng = np.random.default_rng(0)
    drawn = Counter(layout.decode(layout.random(rng)).output_activation for _ in range(30000))
    assert all(abs(drawn[a] / 30000 - 1 / 3) < 0.01 for a in THREE), drawn
    spread = GenomeLayout.from_config(EncodingConfig(), layout.inputs, layout.outputs)
    rng = np.random.default_rng(0)
    drawn = Counter(spread.decode(spread.random(rng)).output_activation for _ in range(3000))
    assert drawn["linear"] / 3000 > 0.45  # the prior the equal codes remove


def test_table_4_2_with_four_activations_decodes_as_before():
    four = ("linear", "logistic", "tanh", "tanh")
    layouts = [GenomeLayout(["in1", "in2", "in3"], ["mu"], hidden=[(0, 7), (0, 7)], hidden_activations=four,
                            output_activations=four, activation_codes=mode) for mode in ("spread", "equal")]
    genome = Genome("101 110 100 11 10 01")
    assert layouts[1].is_valid(genome)
    assert layouts[0].decode(genome) == layouts[1].decode(genome)
    arch = layouts[1].decode(genome)
    assert (arch.inputs, arch.hidden, arch.activations, arch.output_activation) == (
        ("in1", "in3"), (6, 4), (four[3], four[2]), four[1])
    # no surplus codes: every bitstring is in both genome spaces and decodes alike
    assert all(layouts[0].decode(b) == layouts[1].decode(b) for b in itertools.product((0, 1), repeat=15)
               if b[9] or b[14])


def test_a_genome_outside_the_space_is_refused_by_name():
    layout = small_layout("equal")
    outside = Genome("111 11 1 00 00 11")  # output_activation code 3
    assert not layout.is_valid(outside) and small_layout("spread").is_valid(outside)
    with pytest.raises(ConfigError, match="output_activation holds code 3, outside the genome space of "
                                          "activation_codes 'equal' \\(codes 0..2 for linear, logistic, tanh\\)"):
        layout.decode(outside)


def test_encode_gives_a_genome_of_the_space():
    layout = small_layout("equal")
    for genome in all_genomes(layout):
        canonical = layout.canonical(genome)
        assert layout.is_valid(canonical) and layout.decode(canonical) == layout.decode(genome)
    tanh = Architecture(["a"], ["y"], [2], ["tanh"], "tanh")
    assert layout.field_codes(layout.encode(tanh))["output_activation"] == 2  # spread: code 3


def _flip_masks(n: int):
    return [Genome(bits) for bits in itertools.product((0, 1), repeat=n)]


def test_mutation_kept_valid_maps_the_space_one_to_one():
    layout = GenomeLayout(["a", "b"], ["y"], hidden=[], output_activations=THREE, activation_codes="equal")
    space = list(all_genomes(layout))
    assert len(space) == 4 * 3
    for mask in _flip_masks(layout.length):
        images = [layout.keep_valid(Genome(tuple(g ^ m for g, m in zip(genome.bits, mask.bits, strict=True))), genome)
                  for genome in space]
        assert sorted(images, key=str) == sorted(space, key=str), mask


def test_crossover_kept_valid_maps_the_pairs_one_to_one():
    layout = GenomeLayout(["a"], ["y"], hidden=[(0, 1)], hidden_activations=THREE, output_activations=THREE,
                          activation_codes="equal")
    space = list(all_genomes(layout))
    pairs = [(a, b) for a in space for b in space]
    for swap in _flip_masks(layout.length):  # every exchange pattern: one-point, two-point, uniform
        images = []
        for a, b in pairs:
            ca = Genome(tuple(y if s else x for x, y, s in zip(a.bits, b.bits, swap.bits, strict=True)))
            cb = Genome(tuple(x if s else y for x, y, s in zip(a.bits, b.bits, swap.bits, strict=True)))
            images.append(tuple(map(str, layout.keep_valid_pair(a, b, ca, cb))))
        assert sorted(images) == sorted((str(a), str(b)) for a, b in pairs), swap


def test_the_ga_keeps_every_member_in_the_space_and_the_shares_even():
    from ga_nas.config.ga import GaConfig
    from ga_nas.evolution import GeneticAlgorithm

    layout = GenomeLayout(["a", "b", "c"], ["y"], hidden=[(0, 3)], hidden_activations=THREE,
                          output_activations=THREE, activation_codes="equal")
    config = GaConfig.model_validate({"population": 300, "generations": 12, "selection": {"kind": "tournament", "size": 1},
                                      "mutation": {"bit_prob": 0.2}, "crossover": {"kind": "uniform", "prob": 1.0}})
    ga = GeneticAlgorithm(layout, config, seed=3)
    shares = []
    while not ga.done:
        batch = ga.ask()
        assert all(layout.is_valid(m.genome) for m in batch.members)
        outputs = Counter(m.architecture.output_activation for m in batch.members)
        shares.append([outputs[a] / len(batch.members) for a in THREE])
        ga.tell(dict.fromkeys(batch.pending(), 1.0))  # no selection pressure
    mean = np.mean(shares, axis=0)
    assert np.all(np.abs(mean - 1 / 3) < 0.03), mean


def test_spread_layouts_keep_their_checkpoint_form_and_the_option_round_trips():
    spread = small_layout("spread")
    assert "activation_codes" not in spread.to_dict()  # layouts in checkpoints of older runs compare equal
    equal = small_layout("equal")
    data = json.loads(json.dumps(equal.to_dict()))
    assert data["activation_codes"] == "equal"
    assert GenomeLayout.from_dict(data) == equal and equal != spread
    with pytest.raises(ConfigError, match="activation_codes must be one of spread, equal"):
        GenomeLayout(["a"], ["y"], activation_codes="fair")  # type: ignore[arg-type]


def test_the_option_leaves_the_hash_of_existing_configs_alone():
    from run_helpers import small_config

    from ga_nas.storage.identity import config_hash

    before = config_hash(small_config())
    assert config_hash(small_config(**{"encoding.activation_codes": "spread"})) == before
    assert config_hash(small_config(**{"encoding.activation_codes": "equal"})) != before


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_decode_of_encode_is_the_identity_with_equal_codes(data):
    hidden_acts = data.draw(st.lists(st.sampled_from(ACTIVATIONS), min_size=1, max_size=3, unique=True))
    output_acts = data.draw(st.lists(st.sampled_from(ACTIVATIONS), min_size=1, max_size=3, unique=True))
    layout = GenomeLayout(["a", "b"], ["y"], hidden=[(0, 5), (0, 2)], hidden_activations=hidden_acts,
                          output_activations=output_acts, code=data.draw(st.sampled_from(["binary", "gray"])),
                          activation_codes="equal")
    genome = layout.random(np.random.default_rng(data.draw(st.integers(0, 2**32))))
    arch = layout.decode(genome)
    assert layout.decode(layout.encode(arch)) == arch
    assert layout.is_valid(layout.encode(arch))
