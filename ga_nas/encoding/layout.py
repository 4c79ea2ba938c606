"""The genome layout: how a bitstring encodes a network architecture (thesis Table 4.2).

A genome is a sequence of fields, in the order of Table 4.2:

====================  =======================================  ==============================
field                 bits                                     meaning
====================  =======================================  ==============================
``inputs``            one per candidate input                  1 = the input is used
``hidden1`` ...       ``ceil(log2(max - min + 1))``            node count of hidden layer i
``activation1`` ...   ``ceil(log2(number of choices))``        activation of hidden layer i
``output_activation`` ``ceil(log2(number of choices))``        activation of the output layer
====================  =======================================  ==============================

A field with a single possible value takes no bits (a fixed activation, ``select_inputs:
false``, a single candidate input, ``min == max``). Every field is read as a plain binary
number, most significant bit first ("110" is 6), or, with ``code="gray"``, as a reflected Gray
code ("110" is 4): neighbouring codes then differ in a single bit, so a one-bit mutation can
always step to the next node count (in plain binary, 7 -> 8 is 0111 -> 1000, four bits).

**Every bitstring decodes to a valid network.** The rules that make it so:

- *Codes beyond the number of choices.* A field with ``n`` choices has ``b = ceil(log2 n)``
  bits, hence ``N = 2**b`` codes, ``n <= N < 2 n``. Code ``c`` selects choice
  ``floor(c * n / N)``. When ``n`` is a power of two this is the identity (Table 4.2); otherwise
  the surplus codes are spread evenly over the choices, keeping their order (a larger code never
  selects a smaller node count), so every choice gets one or two codes: **no size or activation
  gets more than twice as many codes as another.** Choices are the node counts ``min .. max``
  of a hidden layer, or the configured activation names in their configured order.
- *Activations of equal share* (``activation_codes="equal"``, config ``encoding.activation_codes``):
  the activation fields read code ``c < n`` as choice ``c`` and leave the surplus codes out of
  the genome space, so each activation has the same share of it (three in two bits: the
  thesis mapping gives the first listed half of the space). Such a layout's genome space is the
  bitstrings whose every field holds a valid code (:meth:`GenomeLayout.is_valid`); decoding
  another is refused, :meth:`GenomeLayout.random` draws within the space, and the GA makes its
  offspring valid with :meth:`GenomeLayout.keep_valid` / :meth:`GenomeLayout.keep_valid_pair`
  (:mod:`ga_nas.encoding.fields` says why this keeps every activation's share).
- *Hidden layers.* A node count of 0 means the layer is absent and ends the network: hidden-1
  of size 0 gives a network without hidden layers (the hidden-2 size and both hidden
  activations are then ignored); hidden-2 of size 0 gives one hidden layer (activation-2
  ignored). A layer that can never be present (its ``max`` is 0, or an earlier layer's is) takes
  no bits at all.
- *Inputs.* The mask selects the used inputs, in the order of the candidates. **An all-zero
  mask means all candidate inputs** ("no selection"): a network needs at least one input, and
  reading the empty selection as the full one needs no repair step and keeps the mapping fair
  (the full set gets two masks, every other subset one).

Ignored fields do not reach the :class:`~ga_nas.encoding.Architecture`, so bitstrings that
decode to the same network share its canonical :attr:`~ga_nas.encoding.Architecture.key`.
:meth:`GenomeLayout.encode` returns the canonical bitstring of a network: the smallest code for
every value, ignored fields all zeros, the full input set as all ones.

Thesis Table 4.2 (3 candidate inputs, up to 7 nodes per hidden layer, 4 activation choices per
layer) is the layout ``GenomeLayout(["x1", "x2", "x3"], outputs, hidden=[(0, 7), (0, 7)],
hidden_activations=four_names, output_activations=four_names)``: 15 bits, and ``101 110 100 11
10 01`` is inputs 1 and 3, hidden sizes 6 and 4, activation codes 3, 2 and 1.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Literal, Protocol

from ga_nas.encoding.architecture import ACTIVATIONS, Architecture
from ga_nas.encoding.fields import CODE_MAPPINGS, SPREAD, CodeMappingName, GenomeField, bits_for
from ga_nas.encoding.genome import Genome
from ga_nas.encoding.node_counts import NodeCounts
from ga_nas.errors import CheckpointError, ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import numpy as np

    from ga_nas.config.ga import EncodingConfig

LAYOUT_SCHEMA = "ga_nas.genome_layout/1"


class _LayerRange(Protocol):
    min: int
    max: int


class GenomeLayout:
    """Bitstring <-> :class:`~ga_nas.encoding.Architecture` for one search space.

    Args:
        inputs: the candidate input signals, in the order a network reads them.
        outputs: the output signals (targets); every network has all of them.
        select_inputs: one bit per candidate input; ``False`` uses all candidates.
        hidden: the ``(min, max)`` node counts of each hidden layer, input side first (pairs
            or objects with ``min`` and ``max``, such as the config's ``HiddenLayerRange``).
        hidden_activations: the activations a hidden layer may choose from (shared by all
            hidden layers). A name may be repeated to give it more codes: the fairness promise
            of the module docstring is then about the list's positions, not the names.
        output_activations: the activations the output layer may choose from.
        code: ``"binary"`` (thesis Table 4.2) or ``"gray"``: how a field's bits read as a number.
        activation_codes: ``"spread"`` (thesis Table 4.2, every bitstring valid) or ``"equal"``
            (each activation the same share of the genome space): what the surplus codes of the
            activation fields mean (:mod:`ga_nas.encoding.fields`).
    """

    def __init__(
        self,
        inputs: Sequence[str],
        outputs: Sequence[str],
        *,
        select_inputs: bool = True,
        hidden: Sequence[tuple[int, int] | _LayerRange] = ((0, 16), (0, 8)),
        hidden_activations: Sequence[str] = ACTIVATIONS,
        output_activations: Sequence[str] = ACTIVATIONS,
        code: Literal["binary", "gray"] = "binary",
        activation_codes: CodeMappingName = "spread",
    ) -> None:
        if code not in ("binary", "gray"):
            raise ConfigError(f"genome layout: code must be 'binary' or 'gray', got {code!r}")
        if activation_codes not in CODE_MAPPINGS:
            raise ConfigError(
                f"genome layout: activation_codes must be one of {', '.join(CODE_MAPPINGS)}, got {activation_codes!r}"
            )
        self.code: Literal["binary", "gray"] = code
        self.activation_codes: CodeMappingName = activation_codes
        activation_mapping = CODE_MAPPINGS[activation_codes]
        self.inputs: tuple[str, ...] = _names("inputs", inputs)
        self.outputs: tuple[str, ...] = _names("outputs", outputs)
        self.select_inputs = bool(select_inputs)
        self.hidden_ranges: tuple[tuple[int, int], ...] = tuple(
            _layer_range(i, layer) for i, layer in enumerate(hidden)
        )
        self.hidden_activations: tuple[str, ...] = _activations("hidden_activations", hidden_activations)
        self.output_activations: tuple[str, ...] = _activations("output_activations", output_activations)

        # Layers that can be present: up to (not including) the first whose max is 0.
        self.n_reachable_layers = next(
            (i for i, (_, high) in enumerate(self.hidden_ranges) if high == 0), len(self.hidden_ranges)
        )

        fields: list[GenomeField] = []
        start = 0

        def add(name: str, kind: Literal["mask", "choice"], width: int, choices: Sequence[Any]) -> None:
            nonlocal start
            mapping = activation_mapping if "activation" in name else SPREAD
            fields.append(
                GenomeField(name, kind, start, width, choices, code if kind == "choice" else "binary", mapping)
            )
            start += width

        mask_width = len(self.inputs) if self.select_inputs and len(self.inputs) > 1 else 0
        add("inputs", "mask", mask_width, self.inputs)
        for i in range(self.n_reachable_layers):
            low, high = self.hidden_ranges[i]
            add(f"hidden{i + 1}", "choice", bits_for(high - low + 1), NodeCounts(low, high))
        for i in range(self.n_reachable_layers):
            add(
                f"activation{i + 1}",
                "choice",
                bits_for(len(self.hidden_activations)),
                self.hidden_activations,
            )
        add("output_activation", "choice", bits_for(len(self.output_activations)), self.output_activations)

        self.fields: tuple[GenomeField, ...] = tuple(fields)
        self.length: int = start
        self._by_name = {f.name: f for f in self.fields}
        # the fields with codes outside the genome space (equal activation codes, n not a power of 2)
        self._restricted = tuple(f for f in self.fields if f.kind == "choice" and f.n_valid_codes < f.n_codes)

    # -- construction ---------------------------------------------------------------------

    @classmethod
    def from_config(
        cls, encoding: EncodingConfig, inputs: Sequence[str], outputs: Sequence[str]
    ) -> GenomeLayout:
        """The layout of the ``encoding`` config section for the ``data`` section's signals."""
        return cls(
            inputs,
            outputs,
            select_inputs=encoding.select_inputs,
            hidden=[encoding.hidden1, encoding.hidden2],
            hidden_activations=encoding.activations.hidden,
            output_activations=encoding.activations.output,
            code=encoding.code,
            activation_codes=encoding.activation_codes,
        )

    # -- inspection -----------------------------------------------------------------------

    def field(self, name: str) -> GenomeField:
        """The field called ``name`` (``inputs``, ``hidden1``, ``activation1``, ``output_activation``...)."""
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"no genome field {name!r}; fields: {', '.join(self._by_name)}") from None

    @property
    def hidden_max(self) -> tuple[int, ...]:
        """The largest node count each configured hidden layer can reach (0 where it never exists)."""
        return tuple(
            high if i < self.n_reachable_layers else 0 for i, (_, high) in enumerate(self.hidden_ranges)
        )

    @property
    def n_architectures(self) -> int:
        """Number of distinct networks in the search space (distinct canonical keys)."""
        n_input_sets = 2 ** len(self.inputs) - 1 if self.field("inputs").width else 1
        n_hidden_acts = len(set(self.hidden_activations))
        total, ways = 0, 1  # ways: networks of the layers so far, all present
        for depth in range(self.n_reachable_layers + 1):
            can_end_here = depth == self.n_reachable_layers or self.hidden_ranges[depth][0] == 0
            if can_end_here:
                total += ways
            if depth < self.n_reachable_layers:
                low, high = self.hidden_ranges[depth]
                ways *= (high - max(low, 1) + 1) * n_hidden_acts
        return n_input_sets * total * len(set(self.output_activations))

    def describe(self) -> str:
        """The fields with their bit ranges, e.g. ``inputs[0:3] hidden1[3:8] ...``."""
        return " ".join(f"{f.name}[{f.start}:{f.stop}]" for f in self.fields if f.width)

    # -- decoding -------------------------------------------------------------------------

    def field_codes(self, genome: Genome | str | Sequence[int]) -> dict[str, int | tuple[int, ...]]:
        """The raw value of every field: the input mask as a tuple of bits, the others as codes."""
        bits = self._bits(genome)
        return {f.name: (tuple(bits[f.slice]) if f.kind == "mask" else f.code(bits)) for f in self.fields}

    def decode(self, genome: Genome | str | Sequence[int]) -> Architecture:
        """The network a bitstring encodes (every bitstring of length :attr:`length`, or with
        equal activation codes every one of the genome space: :meth:`is_valid`)."""
        bits = self._bits(genome)
        self._check_valid(bits)
        mask_field = self.field("inputs")
        if mask_field.width:
            mask = bits[mask_field.slice]
            used = tuple(name for name, bit in zip(self.inputs, mask, strict=True) if bit)
            inputs = used or self.inputs
        else:
            inputs = self.inputs
        hidden: list[int] = []
        activations: list[str] = []
        for i in range(self.n_reachable_layers):
            size = self._choice(f"hidden{i + 1}", bits)
            if size == 0:
                break
            hidden.append(size)
            activations.append(self._choice(f"activation{i + 1}", bits))
        return Architecture(
            inputs=inputs,
            outputs=self.outputs,
            hidden=tuple(hidden),
            activations=tuple(activations),
            output_activation=self._choice("output_activation", bits),
        )

    def key(self, genome: Genome | str | Sequence[int]) -> str:
        """The canonical key of the network a bitstring encodes."""
        return self.decode(genome).key

    # -- encoding -------------------------------------------------------------------------

    def encode(self, architecture: Architecture) -> Genome:
        """The canonical bitstring of ``architecture``; refuses one outside the search space."""
        a = architecture
        where = f"architecture {a.describe()}"
        if a.outputs != self.outputs:
            raise ConfigError(
                f"{where}: outputs {list(a.outputs)} differ from the layout's {list(self.outputs)}"
            )
        bits = [0] * self.length

        mask_field = self.field("inputs")
        if mask_field.width:
            unknown = [name for name in a.inputs if name not in self.inputs]
            if unknown:
                raise ConfigError(f"{where}: unknown inputs {unknown}; candidates: {list(self.inputs)}")
            ordered = tuple(name for name in self.inputs if name in a.inputs)
            if ordered != a.inputs:
                raise ConfigError(
                    f"{where}: inputs must follow the candidates' order {list(self.inputs)}, got {list(a.inputs)}"
                )
            for i, name in enumerate(self.inputs):
                bits[mask_field.start + i] = int(name in a.inputs)
        elif a.inputs != self.inputs:
            raise ConfigError(
                f"{where}: this layout uses all inputs {list(self.inputs)}, got {list(a.inputs)}"
            )

        if len(a.hidden) > self.n_reachable_layers:
            raise ConfigError(
                f"{where}: {len(a.hidden)} hidden layers, the layout allows at most {self.n_reachable_layers}"
            )
        for i in range(self.n_reachable_layers):
            low, high = self.hidden_ranges[i]
            size = a.hidden[i] if i < len(a.hidden) else 0
            if i > len(a.hidden):
                break  # after the first absent layer every field is ignored: leave zeros
            if not low <= size <= high:
                what = "is absent" if size == 0 else f"has {size} nodes"
                raise ConfigError(
                    f"{where}: hidden layer {i + 1} {what}; the layout allows {low}..{high} nodes"
                )
            self._put(bits, f"hidden{i + 1}", size)
            if size:
                self._put(bits, f"activation{i + 1}", a.activations[i])
        self._put(bits, "output_activation", a.output_activation)
        return Genome(bits)

    def canonical(self, genome: Genome | str | Sequence[int]) -> Genome:
        """The canonical bitstring of the network ``genome`` encodes."""
        return self.encode(self.decode(genome))

    # -- sampling -------------------------------------------------------------------------

    def random(self, rng: np.random.Generator) -> Genome:
        """A uniformly random genome of the genome space, drawn from a ``numpy.random.Generator``:
        uniform bits; a field that holds a code outside the space (equal activation codes) is
        then drawn again among its valid codes, by one more draw from ``rng``."""
        bits = [int(b) for b in rng.integers(0, 2, size=self.length)]
        for f in self._restricted:
            if not f.is_valid_code(f.code(bits)):
                bits[f.slice] = f.bits_of_code(int(rng.integers(0, f.n_valid_codes)))
        return Genome(bits)

    # -- the genome space -----------------------------------------------------------------

    def is_valid(self, genome: Genome | str | Sequence[int]) -> bool:
        """Whether ``genome`` is in the genome space: every field holds a valid code (always true
        with the thesis's spread codes)."""
        bits = self._bits(genome)
        return all(f.is_valid_code(f.code(bits)) for f in self._restricted)

    def keep_valid(self, child: Genome, parent: Genome) -> Genome:
        """``child`` (``parent`` mutated) with every field whose code left the genome space set
        back to ``parent``'s bits. Mutation by a flip mask maps the valid genomes one to one onto
        themselves this way, so it keeps each activation's share."""
        if not self._restricted:
            return child
        bits = list(self._bits(child))
        for f in self._restricted:
            if not f.is_valid_code(f.code(bits)):
                bits[f.slice] = parent.bits[f.slice]
        return Genome(bits)

    def keep_valid_pair(self, parent_a: Genome, parent_b: Genome, child_a: Genome, child_b: Genome) -> tuple[Genome, Genome]:
        """The children of a crossover of ``parent_a`` and ``parent_b``, with every field that
        either child would hold outside the genome space left as the parents had it (``child_a``
        takes ``parent_a``'s bits, ``child_b`` ``parent_b``'s). An exchange of bits between two
        valid genomes then maps the valid pairs one to one onto themselves."""
        if not self._restricted:
            return child_a, child_b
        a, b = list(self._bits(child_a)), list(self._bits(child_b))
        for f in self._restricted:
            if not (f.is_valid_code(f.code(a)) and f.is_valid_code(f.code(b))):
                a[f.slice], b[f.slice] = parent_a.bits[f.slice], parent_b.bits[f.slice]
        return Genome(a), Genome(b)

    # -- persistence ----------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (for checkpoints); the fields are included for readers."""
        return {
            "schema": LAYOUT_SCHEMA,
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "select_inputs": self.select_inputs,
            "hidden": [{"min": low, "max": high} for low, high in self.hidden_ranges],
            "hidden_activations": list(self.hidden_activations),
            "output_activations": list(self.output_activations),
            "code": self.code,
            # written only when not the thesis's mapping, so that the layouts of runs made
            # before the option existed (in their checkpoints) compare equal
            **({"activation_codes": self.activation_codes} if self.activation_codes != SPREAD.name else {}),
            "length": self.length,
            "fields": [{"name": f.name, "start": f.start, "stop": f.stop} for f in self.fields],
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> GenomeLayout:
        """Rebuild a layout from :meth:`to_dict`; refuses one whose stored fields disagree."""
        if data.get("schema") != LAYOUT_SCHEMA:
            raise CheckpointError(f"genome layout: schema {data.get('schema')!r}, expected {LAYOUT_SCHEMA!r}")
        try:
            layout = cls(
                data["inputs"],
                data["outputs"],
                select_inputs=data["select_inputs"],
                hidden=[(int(h["min"]), int(h["max"])) for h in data["hidden"]],
                hidden_activations=data["hidden_activations"],
                output_activations=data["output_activations"],
                code=data["code"],
                activation_codes=data.get("activation_codes", SPREAD.name),
            )
        except (KeyError, TypeError) as exc:
            raise CheckpointError(f"genome layout: missing or malformed entry ({exc})") from None
        except ConfigError as exc:
            raise CheckpointError(f"genome layout: {exc}") from None
        if layout.to_dict() != dict(data):
            raise CheckpointError(
                "genome layout: the stored field positions differ from the ones this version computes "
                f"({data.get('fields')} vs {layout.to_dict()['fields']})"
            )
        return layout

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GenomeLayout) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(
            (
                self.inputs,
                self.outputs,
                self.select_inputs,
                self.hidden_ranges,
                self.hidden_activations,
                self.output_activations,
                self.code,
                self.activation_codes,
            )
        )

    def __repr__(self) -> str:
        return f"GenomeLayout({self.length} bits: {self.describe() or 'no free fields'})"

    # -- helpers --------------------------------------------------------------------------

    def _bits(self, genome: Genome | str | Sequence[int]) -> tuple[int, ...]:
        bits = genome.bits if isinstance(genome, Genome) else Genome(genome).bits
        if len(bits) != self.length:
            raise ConfigError(
                f"genome of {len(bits)} bits, the layout has {self.length}: {self.describe() or 'no free fields'}"
            )
        return bits

    def _check_valid(self, bits: Sequence[int]) -> None:
        for f in self._restricted:
            code = f.code(bits)
            if not f.is_valid_code(code):
                raise ConfigError(
                    f"genome {''.join(map(str, bits))}: {f.name} holds code {code}, outside the genome space of "
                    f"activation_codes {self.activation_codes!r} (codes 0..{f.n_valid_codes - 1} for "
                    f"{', '.join(map(str, f.choices))})"
                )

    def _choice(self, name: str, bits: Sequence[int]) -> Any:
        f = self._by_name[name]
        return f.choices[f.index_of_code(f.code(bits))]

    def _put(self, bits: list[int], name: str, value: Any) -> None:
        f = self._by_name[name]
        if value not in f.choices:
            allowed = f.choices.describe() if isinstance(f.choices, NodeCounts) else list(f.choices)
            raise ConfigError(f"{name} = {value!r} is outside the search space; allowed: {allowed}")
        bits[f.slice] = f.bits_of_code(f.smallest_code_of(f.choices.index(value)))


def _names(what: str, names: Iterable[str]) -> tuple[str, ...]:
    names = tuple(names)
    if not names:
        raise ConfigError(f"genome layout: at least one of {what} is required")
    if any(not isinstance(n, str) or not n for n in names):
        raise ConfigError(f"genome layout: {what} must be non-empty names, got {list(names)}")
    if len(set(names)) != len(names):
        raise ConfigError(f"genome layout: {what} contain a repeated name: {list(names)}")
    return names


def _layer_range(index: int, layer: tuple[int, int] | _LayerRange) -> tuple[int, int]:
    low, high = (layer.min, layer.max) if hasattr(layer, "max") else layer  # type: ignore[union-attr]
    for value in (low, high):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(
                f"genome layout: hidden{index + 1} node counts must be integers >= 0, got {layer!r}"
            )
    if low > high:
        raise ConfigError(f"genome layout: hidden{index + 1}.max ({high}) must be >= min ({low})")
    return low, high


def _activations(what: str, names: Iterable[str]) -> tuple[str, ...]:
    names = tuple(names)
    if not names:
        raise ConfigError(f"genome layout: {what} needs at least one activation")
    unknown = [n for n in names if n not in ACTIVATIONS]
    if unknown:
        raise ConfigError(
            f"genome layout: {what}: unknown activation {unknown[0]!r}; allowed: {', '.join(ACTIVATIONS)}"
        )
    return names
