"""Property tests of the genome layout: validity, round trips, canonical keys, fairness."""

from __future__ import annotations

import itertools
from collections import Counter

from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.encoding import ACTIVATIONS, Architecture, Genome, GenomeLayout


@st.composite
def layouts(draw) -> GenomeLayout:
    n_inputs = draw(st.integers(1, 4))
    n_layers = draw(st.integers(0, 3))
    hidden = []
    for _ in range(n_layers):
        low = draw(st.integers(0, 3))
        hidden.append((low, draw(st.integers(low, 20))))
    return GenomeLayout(
        [f"x{i}" for i in range(n_inputs)],
        draw(st.sampled_from([("y",), ("alpha", "mu")])),
        select_inputs=draw(st.booleans()),
        hidden=hidden,
        hidden_activations=draw(st.lists(st.sampled_from(ACTIVATIONS), min_size=1, max_size=3, unique=True)),
        output_activations=draw(st.lists(st.sampled_from(ACTIVATIONS), min_size=1, max_size=3, unique=True)),
        code=draw(st.sampled_from(["binary", "gray"])),
    )


def genomes(layout: GenomeLayout):
    return st.lists(st.integers(0, 1), min_size=layout.length, max_size=layout.length).map(Genome)


@st.composite
def architectures(draw, layout: GenomeLayout) -> Architecture:
    """Any network of the search space, drawn without going through the genome."""
    if layout.field("inputs").width:
        mask = draw(st.lists(st.booleans(), min_size=len(layout.inputs), max_size=len(layout.inputs)))
        inputs = (
            tuple(name for name, used in zip(layout.inputs, mask, strict=True) if used) or layout.inputs[:1]
        )
    else:
        inputs = layout.inputs
    ranges = layout.hidden_ranges[: layout.n_reachable_layers]
    depths = [d for d in range(len(ranges) + 1) if d == len(ranges) or ranges[d][0] == 0]
    depth = draw(st.sampled_from(depths))
    hidden = [draw(st.integers(max(low, 1), high)) for low, high in ranges[:depth]]
    activations = [draw(st.sampled_from(layout.hidden_activations)) for _ in hidden]
    return Architecture(
        inputs, layout.outputs, hidden, activations, draw(st.sampled_from(layout.output_activations))
    )


def semantics(layout: GenomeLayout, genome: Genome) -> tuple:
    """What a genome means, computed from the raw field codes by the documented rules (an oracle)."""
    codes = layout.field_codes(genome)

    def choice(name):
        f = layout.field(name)
        return f.choices[codes[name] * len(f.choices) // f.n_codes]

    mask = codes["inputs"]
    used = frozenset(n for n, bit in zip(layout.inputs, mask, strict=True) if bit) if mask else frozenset()
    layers = []
    for i in range(layout.n_reachable_layers):
        size = choice(f"hidden{i + 1}")
        if size == 0:
            break
        layers.append((size, choice(f"activation{i + 1}")))
    return used or frozenset(layout.inputs), tuple(layers), choice("output_activation")


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_every_bitstring_decodes_to_a_valid_network(data):
    layout = data.draw(layouts())
    genome = data.draw(genomes(layout))
    arch = layout.decode(genome)  # Architecture validates itself on construction
    assert arch.inputs and set(arch.inputs) <= set(layout.inputs)
    assert arch.outputs == layout.outputs
    assert len(arch.hidden) <= layout.n_reachable_layers
    for size, (low, high) in zip(arch.hidden, layout.hidden_ranges, strict=False):
        assert max(low, 1) <= size <= high
    assert set(arch.activations) <= set(layout.hidden_activations)
    assert arch.output_activation in layout.output_activations


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_decode_of_encode_is_the_identity_on_the_search_space(data):
    layout = data.draw(layouts())
    arch = data.draw(architectures(layout))
    genome = layout.encode(arch)
    assert len(genome) == layout.length
    assert layout.decode(genome) == arch


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_encode_of_decode_decodes_like_the_original(data):
    layout = data.draw(layouts())
    genome = data.draw(genomes(layout))
    canonical = layout.encode(layout.decode(genome))
    assert layout.decode(canonical) == layout.decode(genome)
    assert layout.canonical(canonical) == canonical  # canonical form is a fixed point


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_equal_keys_iff_equal_networks(data):
    layout = data.draw(layouts())
    a = data.draw(genomes(layout))
    # Half of the time b is a's canonical form with ignored fields scrambled, so equal keys occur often.
    b = data.draw(st.one_of(genomes(layout), st.just(layout.canonical(a))))
    same_key = layout.key(a) == layout.key(b)
    assert same_key == (semantics(layout, a) == semantics(layout, b))
    assert same_key == (layout.decode(a) == layout.decode(b))
    assert same_key == (layout.canonical(a) == layout.canonical(b))


@settings(max_examples=200, deadline=None)
@given(layouts())
def test_no_choice_gets_more_than_twice_as_many_codes_as_another(layout):
    for field in layout.fields:
        if field.kind == "choice":
            counts = Counter(field.index_of_code(c) for c in range(field.n_codes))
            assert set(counts) == set(range(len(field.choices)))  # every choice is reachable
            assert max(counts.values()) <= 2 * min(counts.values())
        elif field.width:
            subsets = Counter(
                layout.decode(Genome(mask + (0,) * (layout.length - field.width))).inputs
                for mask in itertools.product((0, 1), repeat=field.width)
            )
            assert len(subsets) == 2**field.width - 1  # every non-empty subset
            assert max(subsets.values()) <= 2 * min(subsets.values())
