"""One field of a genome, and how its codes select its choices (the code mappings).

A field with ``n`` choices has ``b = ceil(log2 n)`` bits, hence ``N = 2**b`` codes, ``n <= N < 2 n``.
When ``n`` is a power of two every code is one choice (Table 4.2). Otherwise ``N - n`` codes are
surplus, and a :class:`CodeMapping` says what they mean:

- :data:`SPREAD` (``"spread"``, the thesis-compatible mapping and the default): every code is
  valid; code ``c`` selects choice ``floor(c n / N)``, so the surplus codes are spread over the
  choices in order and every choice gets one or two codes. Three activations in two bits give
  the first listed two of the four codes: half of the genome space.
- :data:`EQUAL` (``"equal"``): code ``c < n`` selects choice ``c``; the surplus codes are outside
  the genome space. Every choice then has the same share of the (valid) genome space. No mapping
  of all ``2**L`` bitstrings can do that for three choices (3 does not divide ``2**L``), so the
  GA keeps its genomes valid instead: random members are drawn within the space, and a crossover
  or mutation that would put a surplus code into a field leaves that field as the parent had it
  (:meth:`ga_nas.encoding.GenomeLayout.keep_valid`). Each variation then maps the valid genomes
  one to one onto themselves, so it keeps the uniform distribution over them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

CodeMappingName = Literal["spread", "equal"]


def bits_for(n_choices: int) -> int:
    """Bits needed to tell ``n_choices`` values apart: ``ceil(log2(n_choices))``, 0 for one choice."""
    if n_choices < 1:
        raise ValueError(f"a field needs at least one choice, got {n_choices}")
    return (n_choices - 1).bit_length()


class CodeMapping(ABC):
    """Which choice a field's code selects, and which codes are in the genome space."""

    name: CodeMappingName

    @abstractmethod
    def index_of_code(self, code: int, n_choices: int, n_codes: int) -> int:
        """The choice ``code`` selects (a valid code)."""

    @abstractmethod
    def smallest_code_of(self, index: int, n_choices: int, n_codes: int) -> int:
        """The smallest code that selects choice ``index``."""

    @abstractmethod
    def is_valid(self, code: int, n_choices: int) -> bool:
        """Whether ``code`` belongs to the genome space."""

    @abstractmethod
    def n_valid(self, n_choices: int, n_codes: int) -> int:
        """How many of the ``n_codes`` codes are valid (closed form: no loop over the codes)."""

    def __repr__(self) -> str:
        return f"CodeMapping({self.name!r})"


class SpreadCodes(CodeMapping):
    """Every code valid; code ``c`` selects ``floor(c n / N)`` (see the module docstring)."""

    name: CodeMappingName = "spread"

    def index_of_code(self, code: int, n_choices: int, n_codes: int) -> int:
        return code * n_choices // n_codes

    def smallest_code_of(self, index: int, n_choices: int, n_codes: int) -> int:
        return -(-index * n_codes // n_choices)

    def is_valid(self, code: int, n_choices: int) -> bool:
        return True

    def n_valid(self, n_choices: int, n_codes: int) -> int:
        return n_codes


class EqualCodes(CodeMapping):
    """Code ``c < n`` selects choice ``c``; codes ``>= n`` are outside the genome space."""

    name: CodeMappingName = "equal"

    def index_of_code(self, code: int, n_choices: int, n_codes: int) -> int:
        if not self.is_valid(code, n_choices):
            raise ValueError(f"code {code} is outside the {n_choices} valid codes 0..{n_choices - 1}")
        return code

    def smallest_code_of(self, index: int, n_choices: int, n_codes: int) -> int:
        return index

    def is_valid(self, code: int, n_choices: int) -> bool:
        return code < n_choices

    def n_valid(self, n_choices: int, n_codes: int) -> int:
        return min(n_choices, n_codes)


SPREAD = SpreadCodes()
EQUAL = EqualCodes()
#: The code mappings by their config name (``encoding.activation_codes``).
CODE_MAPPINGS: dict[str, CodeMapping] = {m.name: m for m in (SPREAD, EQUAL)}


@dataclass(frozen=True)
class GenomeField:
    """One field of the genome: bits ``start:stop``.

    ``kind`` is ``"mask"`` (one bit per choice, the inputs) or ``"choice"`` (a binary code that
    selects one of ``choices``); ``code_kind`` how its bits read as a number, ``mapping`` which
    choice a code selects (:class:`CodeMapping`).
    """

    name: str
    kind: Literal["mask", "choice"]
    start: int
    width: int
    choices: Sequence[Any]  # a tuple, or NodeCounts for a hidden layer's node counts
    code_kind: Literal["binary", "gray"] = "binary"
    mapping: CodeMapping = SPREAD

    @property
    def stop(self) -> int:
        return self.start + self.width

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)

    @property
    def n_codes(self) -> int:
        return 2**self.width

    @property
    def n_valid_codes(self) -> int:
        """The codes in the genome space: all of them for a mask or a spread field, ``n`` for an equal one."""
        if self.kind == "mask":
            return self.n_codes
        return self.mapping.n_valid(len(self.choices), self.n_codes)

    def code(self, bits: Sequence[int]) -> int:
        """The field's bits as an unsigned number, most significant bit first (binary or Gray)."""
        value = 0
        for bit in bits[self.start : self.stop]:
            value = (value << 1) | bit
        if self.code_kind == "gray":
            shift = value >> 1
            while shift:
                value ^= shift
                shift >>= 1
        return value

    def is_valid_code(self, code: int) -> bool:
        """Whether ``code`` is in the genome space (always, for a mask)."""
        return self.kind == "mask" or self.mapping.is_valid(code, len(self.choices))

    def index_of_code(self, code: int) -> int:
        """The choice a code selects (see the module docstring)."""
        return self.mapping.index_of_code(code, len(self.choices), self.n_codes)

    def smallest_code_of(self, index: int) -> int:
        """The smallest code that selects choice ``index`` (inverse of :meth:`index_of_code`)."""
        return self.mapping.smallest_code_of(index, len(self.choices), self.n_codes)

    def bits_of_code(self, code: int) -> tuple[int, ...]:
        """The bits that :meth:`code` reads as ``code``."""
        if self.code_kind == "gray":
            code ^= code >> 1
        return tuple((code >> (self.width - 1 - i)) & 1 for i in range(self.width))
