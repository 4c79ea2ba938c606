"""The evolution of the architecture parameters over the generations (thesis Fig. 5.23), as numbers.

For every finished generation, over the members of its population: how many use each number of
inputs and each input, the distribution of the hidden layer sizes (0 = the layer is absent), the
share of each activation in each layer, and the values of the generation's best member. The
plots (:mod:`ga_nas.report.plots`) draw exactly these numbers, so the tests check them here.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ga_nas.encoding import ACTIVATIONS, Architecture
from ga_nas.storage.populations import Population, PopulationMember
from ga_nas.storage.records import rank_key


@dataclass(frozen=True)
class Distribution:
    """An integer parameter over the generations.

    Attributes:
        counts: per generation, value -> number of members with that value.
        mean: per generation, the members' mean value.
        best: per generation, the best member's value.
    """

    counts: tuple[dict[int, int], ...]
    mean: tuple[float, ...]
    best: tuple[int, ...]


@dataclass(frozen=True)
class ParameterEvolution:
    """The architecture parameters of the populations; one entry per generation in every tuple.

    Attributes:
        generations: the generation numbers (0 first).
        n_members: the population size of each generation.
        candidate_inputs: the inputs the search could choose from.
        n_inputs: the number of inputs used.
        input_use: input -> fraction of the members that use it.
        best_inputs: input -> whether the generation's best member uses it.
        hidden: per hidden layer of the search space, its node count (0: the layer is absent).
        activation_names: the activations the search space offers (hidden layers, output layer).
        activations: layer (``"hidden 1"``, ..., ``"output"``) -> activation -> fraction of the
            members *that have the layer* using it (``nan`` when no member has it).
        best_activations: layer -> the best member's activation (``None``: it lacks the layer).
        best_keys: the canonical key of each generation's best member.
        best_fitness: the fitness of each generation's best member.
    """

    generations: tuple[int, ...]
    n_members: tuple[int, ...]
    candidate_inputs: tuple[str, ...]
    n_inputs: Distribution
    input_use: dict[str, tuple[float, ...]]
    best_inputs: dict[str, tuple[bool, ...]]
    hidden: tuple[Distribution, ...]
    activation_names: dict[str, tuple[str, ...]]
    activations: dict[str, dict[str, tuple[float, ...]]]
    best_activations: dict[str, tuple[str | None, ...]]
    best_keys: tuple[str, ...]
    best_fitness: tuple[float, ...]

    @property
    def layer_names(self) -> tuple[str, ...]:
        return tuple(self.activations)


def best_member(members: Sequence[PopulationMember]) -> PopulationMember:
    """The fittest member (ties: the smallest key): the runner's ranking (``storage.records.rank_key``)."""
    return min(members, key=rank_key)


def _fitness(member: PopulationMember) -> float:
    value = member.fitness
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else 0.0


def parameter_evolution(
    populations: Sequence[Population],
    *,
    candidate_inputs: Sequence[str],
    n_hidden_layers: int = 2,
    hidden_activations: Sequence[str] = ACTIVATIONS,
    output_activations: Sequence[str] = ACTIVATIONS,
) -> ParameterEvolution:
    """Summarise ``populations`` (``generations.json``, :class:`~ga_nas.storage.populations.Population`).

    Generations without members are left out. ``n_hidden_layers``: the hidden layers the search
    space may have (a member's missing layer counts as size 0).
    """
    pops = [p for p in populations if p.members]
    layers = [f"hidden {i + 1}" for i in range(n_hidden_layers)] + ["output"]
    names = {layer: tuple(dict.fromkeys(hidden_activations)) for layer in layers[:-1]}
    names["output"] = tuple(dict.fromkeys(output_activations))

    generations, sizes, best_keys, best_fitness = [], [], [], []
    n_in: list[list[int]] = []
    n_in_best: list[int] = []
    use: dict[str, list[float]] = {name: [] for name in candidate_inputs}
    use_best: dict[str, list[bool]] = {name: [] for name in candidate_inputs}
    hidden: list[list[list[int]]] = [[] for _ in range(n_hidden_layers)]
    hidden_best: list[list[int]] = [[] for _ in range(n_hidden_layers)]
    acts: dict[str, dict[str, list[float]]] = {layer: {a: [] for a in names[layer]} for layer in layers}
    acts_best: dict[str, list[str | None]] = {layer: [] for layer in layers}

    for pop in pops:
        members = list(pop.members)
        archs = [m.architecture for m in members]
        best = best_member(members)
        best_arch = best.architecture
        generations.append(pop.generation)
        sizes.append(len(members))
        best_keys.append(best.key)
        best_fitness.append(_fitness(best))

        n_in.append([len(a.inputs) for a in archs])
        n_in_best.append(len(best_arch.inputs))
        for name in candidate_inputs:
            use[name].append(sum(name in a.inputs for a in archs) / len(archs))
            use_best[name].append(name in best_arch.inputs)

        for i in range(n_hidden_layers):
            hidden[i].append([_layer(a, i)[0] for a in archs])
            hidden_best[i].append(_layer(best_arch, i)[0])
        for layer_index, layer in enumerate(layers):
            chosen = [_activation(a, layer_index, layer) for a in archs]
            present = [c for c in chosen if c is not None]
            for act in names[layer]:
                acts[layer][act].append(sum(c == act for c in present) / len(present) if present else math.nan)
            acts_best[layer].append(_activation(best_arch, layer_index, layer))

    return ParameterEvolution(
        generations=tuple(generations),
        n_members=tuple(sizes),
        candidate_inputs=tuple(candidate_inputs),
        n_inputs=_distribution(n_in, n_in_best),
        input_use={k: tuple(v) for k, v in use.items()},
        best_inputs={k: tuple(v) for k, v in use_best.items()},
        hidden=tuple(_distribution(h, b) for h, b in zip(hidden, hidden_best, strict=True)),
        activation_names=names,
        activations={layer: {a: tuple(v) for a, v in d.items()} for layer, d in acts.items()},
        best_activations={layer: tuple(v) for layer, v in acts_best.items()},
        best_keys=tuple(best_keys),
        best_fitness=tuple(best_fitness),
    )


def _layer(arch: Architecture, index: int) -> tuple[int, str | None]:
    """Size and activation of hidden layer ``index`` (0, ``None`` when absent)."""
    if index < len(arch.hidden):
        return int(arch.hidden[index]), arch.activations[index]
    return 0, None


def _activation(arch: Architecture, layer_index: int, layer: str) -> str | None:
    if layer == "output":
        return arch.output_activation
    return _layer(arch, layer_index)[1]


def _distribution(values: list[list[int]], best: list[int]) -> Distribution:
    return Distribution(
        counts=tuple(dict(sorted(Counter(v).items())) for v in values),
        mean=tuple(sum(v) / len(v) for v in values),
        best=tuple(best),
    )


def search_space_of(config: Mapping[str, Any]) -> dict[str, Any]:
    """What :func:`parameter_evolution` needs to know of the search space, from a run config."""
    encoding = config.get("encoding", {}) if isinstance(config, Mapping) else {}
    limits = []
    for name in ("hidden1", "hidden2"):
        layer = encoding.get(name)
        if isinstance(layer, Mapping) and isinstance(layer.get("max"), int):
            limits.append(int(layer["max"]))
    reachable = 0
    for high in limits:
        if high == 0:
            break
        reachable += 1
    acts = encoding.get("activations", {}) if isinstance(encoding.get("activations"), Mapping) else {}
    return {
        "candidate_inputs": list(config.get("data", {}).get("inputs", [])),
        "n_hidden_layers": reachable if limits else 2,
        "hidden_max": limits[:reachable] if limits else [],
        "hidden_activations": list(acts.get("hidden") or ACTIVATIONS),
        "output_activations": list(acts.get("output") or ACTIVATIONS),
    }
