"""The node counts a hidden layer may take, as a sequence that does not hold them.

A genome field's ``choices`` are a tuple for the activations and the inputs; for a hidden
layer's ``min..max`` node counts they are a :class:`NodeCounts`: the same sequence (``len``,
indexing, ``in``, ``index``, equal to the tuple of its counts) without materialising it, so an
encoding with ``hidden1.max: 100000000`` costs nothing until a run refuses it for the memory its
networks would need, instead of 4 GB for the tuple first.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any


class NodeCounts(Sequence[int]):
    """The integers ``low..high`` (inclusive)."""

    __slots__ = ("_range",)

    def __init__(self, low: int, high: int) -> None:
        self._range = range(low, high + 1)

    @property
    def low(self) -> int:
        return self._range.start

    @property
    def high(self) -> int:
        return self._range.stop - 1

    def __len__(self) -> int:
        return len(self._range)

    def __getitem__(self, index: Any) -> Any:
        if isinstance(index, slice):
            return tuple(self._range[index])
        return self._range[index]

    def __iter__(self) -> Iterator[int]:
        return iter(self._range)

    def __contains__(self, value: object) -> bool:
        return isinstance(value, int) and value in self._range

    def index(self, value: Any, start: int = 0, stop: int | None = None) -> int:
        position = self._range.index(value)
        if position < start or (stop is not None and position >= stop):
            raise ValueError(f"{value!r} is not in {self!r}[{start}:{stop}]")
        return position

    def __eq__(self, other: object) -> bool:
        if isinstance(other, NodeCounts):
            return self._range == other._range
        if isinstance(other, tuple | list):
            return len(other) == len(self) and all(a == b for a, b in zip(self, other, strict=True))
        return NotImplemented

    def __hash__(self) -> int:
        return hash((NodeCounts, self.low, self.high))

    def __reduce__(self) -> tuple[Any, ...]:
        return NodeCounts, (self.low, self.high)

    def __repr__(self) -> str:
        return f"NodeCounts({self.low}..{self.high})"

    def describe(self) -> str:
        """``"2..100000000"``, for messages (a list of them would be the size of the range)."""
        return f"{self.low}..{self.high}"
