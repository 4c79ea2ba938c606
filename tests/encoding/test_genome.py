from __future__ import annotations

import pytest

from ga_nas.encoding import Genome
from ga_nas.errors import ConfigError


def test_string_and_tuple_forms_are_the_same_genome():
    a = Genome("101 110 100 11 10 01")
    b = Genome((1, 0, 1, 1, 1, 0, 1, 0, 0, 1, 1, 1, 0, 0, 1))
    assert a == b and hash(a) == hash(b)
    assert a.to_str() == "101110100111001" and Genome.from_str(a.to_str()) == a
    assert len(a) == 15 and a[0] == 1 and list(a)[:3] == [1, 0, 1]
    assert Genome([True, False]).bits == (1, 0)


def test_genome_is_immutable():
    g = Genome("0101")
    with pytest.raises(AttributeError):
        g.bits = (1, 1, 1, 1)  # type: ignore[misc]


def test_hamming_distance():
    assert Genome("0000").hamming(Genome("1010")) == 2
    assert Genome("").hamming(Genome("")) == 0
    with pytest.raises(ValueError, match="different lengths"):
        Genome("01").hamming(Genome("011"))


@pytest.mark.parametrize("bad", ["0120", "10a", (0, 2), (1, -1)])
def test_bad_bits_are_refused(bad):
    with pytest.raises(ConfigError, match="0 and 1|0 or 1"):
        Genome(bad)
