"""The genome: an immutable bitstring (a chromosome; its bits are the genes, thesis Sec. 4.3.6)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from ga_nas.errors import ConfigError


def _to_bits(value: str | Iterable[int | bool]) -> tuple[int, ...]:
    if isinstance(value, str):
        text = "".join(value.split())  # "101 110 100" reads like Table 4.2
        bad = sorted(set(text) - {"0", "1"})
        if bad:
            raise ConfigError(f"genome {value!r}: only the characters 0 and 1 are allowed, found {bad}")
        return tuple(1 if c == "1" else 0 for c in text)
    bits = []
    for i, bit in enumerate(value):
        # bool is an int; numpy integers compare equal to 0/1 as well.
        if bit == 1 or bit == 0:
            bits.append(int(bit))
        else:
            raise ConfigError(f"genome: bit {i} must be 0 or 1, got {bit!r}")
    return tuple(bits)


@dataclass(frozen=True, init=False)
class Genome:
    """A bitstring, most significant bit of each field first (as written in thesis Table 4.2).

    ``Genome("101 110 100 11 10 01")`` and ``Genome((1, 0, 1, ...))`` are the same genome; spaces
    in the string form are ignored. Equality and hashing are by bits.
    """

    bits: tuple[int, ...]

    def __init__(self, bits: str | Iterable[int | bool]) -> None:
        object.__setattr__(self, "bits", _to_bits(bits))

    @classmethod
    def from_str(cls, text: str) -> Genome:
        return cls(text)

    def to_str(self) -> str:
        """The bits as a string of ``0`` and ``1``, e.g. ``"101110100111001"``."""
        return "".join("1" if b else "0" for b in self.bits)

    def hamming(self, other: Genome) -> int:
        """Number of positions at which two genomes of equal length differ."""
        if len(other.bits) != len(self.bits):
            raise ValueError(f"genomes of different lengths: {len(self.bits)} and {len(other.bits)}")
        return sum(a != b for a, b in zip(self.bits, other.bits, strict=True))

    def __len__(self) -> int:
        return len(self.bits)

    def __iter__(self) -> Iterator[int]:
        return iter(self.bits)

    def __getitem__(self, index: int) -> int:
        return self.bits[index]

    def __str__(self) -> str:
        return self.to_str()

    def __repr__(self) -> str:
        return f"Genome({self.to_str()!r})"
