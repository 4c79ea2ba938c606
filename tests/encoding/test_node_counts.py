"""A hidden layer's node counts are a sequence that does not hold them (issue 24: an encoding
with hidden1.max 10^8 took 4 GB for the tuple of its choices before anything could refuse it)."""

from __future__ import annotations

import pickle
import time
import tracemalloc

import pytest

from ga_nas.encoding import GenomeLayout
from ga_nas.encoding.node_counts import NodeCounts
from ga_nas.errors import ConfigError


def test_node_counts_behave_as_the_tuple_of_their_counts():
    counts = NodeCounts(2, 5)
    assert counts == (2, 3, 4, 5) and (2, 3, 4, 5) == counts and counts == [2, 3, 4, 5]
    assert counts != (2, 3, 4) and counts != (2, 3, 4, 6)
    assert len(counts) == 4 and counts[0] == 2 and counts[-1] == 5 and counts[1:3] == (3, 4)
    assert list(counts) == [2, 3, 4, 5] and 3 in counts and 6 not in counts and "3" not in counts
    assert counts.index(4) == 2
    with pytest.raises(ValueError):
        counts.index(9)
    assert pickle.loads(pickle.dumps(counts)) == counts and hash(NodeCounts(2, 5)) == hash(counts)
    assert counts.describe() == "2..5"


def test_a_layout_with_a_huge_node_range_is_small_and_quick():
    tracemalloc.start()
    started = time.perf_counter()
    layout = GenomeLayout(["a", "b"], ["y"], hidden=[(0, 100_000_000), (0, 8)])
    took = time.perf_counter() - started
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 1_000_000 and took < 1.0, (peak, took)
    field = layout.field("hidden1")
    assert len(field.choices) == 100_000_001 and field.choices[field.index_of_code(2**field.width - 1)] == 100_000_000
    from ga_nas.encoding import Architecture

    big = Architecture(("a", "b"), ("y",), (99_999_999,), ("tanh",), "tanh")
    assert layout.decode(layout.encode(big)).hidden == (99_999_999,)  # encode/decode index the counts
    with pytest.raises(ConfigError, match=r"the layout allows 0\.\.100000000 nodes"):
        layout.encode(Architecture(("a", "b"), ("y",), (100_000_001,), ("tanh",), "tanh"))
