"""The network architecture: the noun shared by the encoding, the models and the trainers.

Pure Python (no torch, no numpy), so that the GA side of the package can use it freely.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ga_nas.errors import ConfigError

#: Activation functions a layer may use (thesis Eqs. 4.6-4.8).
ACTIVATIONS: tuple[str, ...] = ("linear", "logistic", "tanh")


class ArchitectureError(ConfigError, ValueError):
    """An :class:`Architecture` argument has a bad value: a :class:`~ga_nas.errors.ConfigError`
    (the CLI's one line) and, for Python callers, a :class:`ValueError`."""


def _names(group: str, value: Any) -> tuple[str, ...]:
    """``value`` as a tuple of signal names, or a :class:`TypeError` / :class:`ArchitectureError`
    naming the argument (a bare string would otherwise become its letters)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise TypeError(
            f"Architecture: {group} must be a sequence of signal names, such as ({value!r},) or "
            f"[{value!r}]; got {type(value).__name__} {value!r}"
        )
    names = tuple(value)
    for i, name in enumerate(names):
        if not isinstance(name, str):
            raise TypeError(f"Architecture: {group}[{i}] must be a str (a signal name); got {type(name).__name__} {name!r}")
        if not name.strip():
            raise ArchitectureError(f"architecture: {group}[{i}] is an empty name ({name!r}); give each signal's column name")
    return names


@dataclass(frozen=True)
class Architecture:
    """A fully connected feed-forward network (MLP).

    Attributes:
        inputs: names of the input signals used, in the order the network reads them.
        outputs: names of the outputs (targets), in order.
        hidden: sizes of the hidden layers, input side first; ``()`` is a network
            without hidden layers (a linear or generalised-linear map).
        activations: the activation of each hidden layer (same length as ``hidden``).
        output_activation: the activation of the output layer.
    """

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    hidden: tuple[int, ...] = ()
    activations: tuple[str, ...] = ()
    output_activation: str = "linear"
    _key: str = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Accept lists from callers but store tuples (hashable, immutable).
        for name in ("inputs", "outputs"):
            object.__setattr__(self, name, _names(name, getattr(self, name)))
        for name in ("hidden", "activations"):
            value = getattr(self, name)
            if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
                raise TypeError(f"Architecture: {name} must be a sequence (one entry per hidden layer); "
                                f"got {type(value).__name__} {value!r}")
            object.__setattr__(self, name, tuple(value))
        if not isinstance(self.output_activation, str):
            raise TypeError(f"Architecture: output_activation must be a str, one of {', '.join(ACTIVATIONS)}; "
                            f"got {type(self.output_activation).__name__} {self.output_activation!r}")
        if not self.inputs:
            raise ArchitectureError("architecture: at least one input is required")
        if not self.outputs:
            raise ArchitectureError("architecture: at least one output is required")
        for group in ("inputs", "outputs"):
            names = getattr(self, group)
            if len(set(names)) != len(names):
                raise ArchitectureError(f"architecture: {group} contain a repeated name: {list(names)}")
        for i, size in enumerate(self.hidden):
            if isinstance(size, bool) or not isinstance(size, int) or size < 1:
                raise ArchitectureError(
                    f"architecture: hidden layer {i + 1} size must be an integer >= 1, got {size!r}"
                )
        if len(self.activations) != len(self.hidden):
            raise ArchitectureError(
                f"architecture: {len(self.hidden)} hidden layer(s) need as many activations, "
                f"got {len(self.activations)}: {list(self.activations)}"
            )
        for act in (*self.activations, self.output_activation):
            if act not in ACTIVATIONS:
                raise ArchitectureError(f"architecture: unknown activation {act!r}; allowed: {', '.join(ACTIVATIONS)}")
        object.__setattr__(self, "_key", self._make_key())

    @property
    def layer_sizes(self) -> tuple[int, ...]:
        """``(n_inputs, *hidden, n_outputs)``."""
        return (len(self.inputs), *self.hidden, len(self.outputs))

    @property
    def layer_activations(self) -> tuple[str, ...]:
        """The activation of every weight layer, input side first (hidden..., output)."""
        return (*self.activations, self.output_activation)

    @property
    def n_params(self) -> int:
        """Number of weights and biases."""
        sizes = self.layer_sizes
        return sum((sizes[i] + 1) * sizes[i + 1] for i in range(len(sizes) - 1))

    @property
    def key(self) -> str:
        """Canonical key: two architectures are the same network exactly when their keys match."""
        return self._key

    def _make_key(self) -> str:
        layers = ",".join(f"{n}:{a}" for n, a in zip(self.hidden, self.activations, strict=True))
        return (
            f"in={'+'.join(self.inputs)}|h={layers or '-'}"
            f"|out={'+'.join(self.outputs)}:{self.output_activation}"
        )

    def describe(self) -> str:
        """Human-readable one-liner, e.g. ``3-6(tanh)-4(logistic)-2(linear)``."""
        parts = [str(len(self.inputs))]
        parts += [f"{n}({a})" for n, a in zip(self.hidden, self.activations, strict=True)]
        parts.append(f"{len(self.outputs)}({self.output_activation})")
        return "-".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "hidden": list(self.hidden),
            "activations": list(self.activations),
            "output_activation": self.output_activation,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Architecture:
        try:
            return cls(
                inputs=data["inputs"],
                outputs=data["outputs"],
                hidden=tuple(int(h) for h in data.get("hidden", ())),
                activations=tuple(data.get("activations", ())),
                output_activation=data.get("output_activation", "linear"),
            )
        except KeyError as exc:
            raise ConfigError(f"architecture: missing key {exc.args[0]!r}") from None

    def with_inputs(self, inputs: Sequence[str]) -> Architecture:
        return Architecture(tuple(inputs), self.outputs, self.hidden, self.activations, self.output_activation)
