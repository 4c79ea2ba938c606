"""The aggregates of a study: what holds over its seeds, from its finished run directories.

Two groups, each per candidate input, hidden layer and activation:

- **winners**: the best member of each run (the storage's one ranking: the higher fitness, then
  the smaller key; ``run.json``'s best). A winner uses an input or not, so the share is ``k`` of
  the ``N`` seeds, with the Wilson interval of ``k / N`` (the seeds are independent searches).
- **last populations**: the members of each run's last generation. Their share is the mean over
  the seeds of each population's share. The members of one population descend from the same
  parents and are far from independent, so the interval counts the seeds, not the members: the
  Wilson interval of that mean share in ``N`` trials (as if each population were one draw; wider
  than one that counts members, which would claim a precision the GA's correlation does not give).

Activation shares count the networks that have the layer (a winner without a second hidden
layer has no hidden-2 activation). Hidden nodes: the count of each node number (0 = the layer is
absent) and the median and quartiles (:mod:`ga_nas.study.stats`). The best fitness and every
output's RMSE on each split, of the winners and of each baseline: median and quartiles.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ga_nas.report.evolution import search_space_of
from ga_nas.storage.history import GenerationRow
from ga_nas.storage.reader import read_run
from ga_nas.storage.records import EvaluationRecord
from ga_nas.study.stats import INTERVAL, QUANTILES, plain, share_row, summary

SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class RunView:
    """What the aggregates read of one finished run."""

    seed: int
    run_dir: str
    winner: EvaluationRecord
    last_population: tuple[Mapping[str, Any], ...]
    history: tuple[GenerationRow, ...] = field(default_factory=tuple)


def read_view(path: Path, seed: int, name: str) -> RunView | None:
    """The run at ``path`` as a :class:`RunView` (named ``name``); ``None`` before it has a winner."""
    snapshot = read_run(path)
    ranked = snapshot.ranking()
    if not ranked:
        return None
    return RunView(seed, name, ranked[0], tuple(snapshot.final_population or ()), tuple(snapshot.history))


def _layers(arch: Mapping[str, Any], n_layers: int) -> list[tuple[int, str | None]]:
    """(size, activation) of each hidden layer of the space; (0, None) where absent."""
    hidden, acts = list(arch.get("hidden", [])), list(arch.get("activations", []))
    return [(int(hidden[i]), str(acts[i])) if i < len(hidden) else (0, None) for i in range(n_layers)]


def _activation(arch: Mapping[str, Any], layer: int, n_layers: int) -> str | None:
    return str(arch.get("output_activation", "linear")) if layer == n_layers else _layers(arch, n_layers)[layer][1]


def _layer_names(n_layers: int) -> list[str]:
    return [f"hidden {i + 1}" for i in range(n_layers)] + ["output"]


def winners_part(runs: Sequence[RunView], space: Mapping[str, Any]) -> dict[str, Any]:
    """The winners' inputs, hidden nodes, activations, fitness, size and errors."""
    archs = [r.winner.architecture.to_dict() for r in runs]
    n, n_layers = len(runs), space["n_hidden_layers"]
    inputs = [{"input": name, **share_row(sum(name in a.get("inputs", []) for a in archs), n)}
              for name in space["candidate_inputs"]]
    hidden = []
    for i in range(n_layers):
        sizes = [_layers(a, n_layers)[i][0] for a in archs]
        hidden.append({"layer": f"hidden {i + 1}", "counts": _counts(sizes), **summary(sizes)})
    activations = []
    for index, layer in enumerate(_layer_names(n_layers)):
        chosen = [c for c in (_activation(a, index, n_layers) for a in archs) if c is not None]
        for act in _names(space, layer):
            activations.append({"layer": layer, "activation": act, **share_row(chosen.count(act), len(chosen))})
    return {
        "inputs": inputs, "hidden": hidden, "activations": activations,
        "n_inputs": summary(len(a.get("inputs", [])) for a in archs),
        "fitness": summary(r.winner.fitness for r in runs),
        "n_params": summary(r.winner.n_params for r in runs),
        "errors": errors_part(runs, space["outputs"]),
    }


def last_population_part(runs: Sequence[RunView], space: Mapping[str, Any]) -> dict[str, Any]:
    """The last populations' inputs, hidden nodes and activations (see the module docstring)."""
    n_layers = space["n_hidden_layers"]
    pops = [[m.architecture.to_dict() for m in r.last_population] for r in runs]
    pops = [p for p in pops if p]
    inputs = []
    for name in space["candidate_inputs"]:
        shares = [sum(name in a.get("inputs", []) for a in p) / len(p) for p in pops]
        inputs.append(_mean_share({"input": name}, shares, sum(sum(name in a.get("inputs", []) for a in p) for p in pops),
                                  sum(len(p) for p in pops)))
    hidden = []
    for i in range(n_layers):
        sizes = [_layers(a, n_layers)[i][0] for p in pops for a in p]
        hidden.append({"layer": f"hidden {i + 1}", "counts": _counts(sizes), **summary(sizes)})
    activations = []
    for index, layer in enumerate(_layer_names(n_layers)):
        chosen = [[c for c in (_activation(a, index, n_layers) for a in p) if c is not None] for p in pops]
        chosen = [c for c in chosen if c]
        for act in _names(space, layer):
            shares = [c.count(act) / len(c) for c in chosen]
            activations.append(_mean_share({"layer": layer, "activation": act}, shares,
                                           sum(c.count(act) for c in chosen), sum(len(c) for c in chosen)))
    return {"inputs": inputs, "hidden": hidden, "activations": activations,
            "population_size": summary(len(p) for p in pops)}


def _mean_share(head: dict[str, Any], shares: list[float], members_k: int, members_n: int) -> dict[str, Any]:
    mean = sum(shares) / len(shares) if shares else float("nan")
    row = share_row(mean * len(shares), len(shares))
    return {**head, "share": row["share"], "low": row["low"], "high": row["high"], "n_seeds": len(shares),
            "members_k": members_k, "members_n": members_n}


def errors_part(runs: Sequence[RunView], outputs: Sequence[str]) -> dict[str, dict[str, Any]]:
    """split -> output -> the summary of the winners' RMSE."""
    return {split: {out: summary(r.winner.error(split, out) for r in runs) for out in outputs} for split in SPLITS}


def _counts(values: Sequence[int]) -> dict[str, int]:
    return {str(k): v for k, v in sorted(Counter(values).items())}


def _names(space: Mapping[str, Any], layer: str) -> list[str]:
    return list(dict.fromkeys(space["output_activations"] if layer == "output" else space["hidden_activations"]))


def run_row(view: RunView, outputs: Sequence[str]) -> dict[str, Any]:
    """One run's winner as a row of the winners (and baselines) table."""
    w = view.winner
    arch = w.architecture.to_dict()
    return {
        "seed": view.seed, "run_dir": view.run_dir, "key": w.key, "fitness": w.fitness, "accuracy": w.accuracy,
        "n_params": w.n_params, "n_inputs": len(arch.get("inputs", [])), "generation": w.generation,
        "errors": {split: {out: w.error(split, out) for out in outputs} for split in SPLITS},
    }


def fitness_history(runs: Sequence[RunView]) -> list[dict[str, Any]]:
    """Per seed, the fitness of every finished generation (``history.csv``)."""
    return [{"seed": r.seed, "generations": [
        {"generation": h.generation, "max_fitness": h.max_fitness, "mean_fitness": h.mean_fitness,
         "best_fitness_so_far": h.best_fitness_so_far} for h in r.history]} for r in runs]


def aggregate(config: Mapping[str, Any], runs: Sequence[RunView],
              baselines: Mapping[str, Sequence[RunView]] | None = None) -> dict[str, Any]:
    """The aggregates of the finished ``runs`` of a study of ``config`` (a config document), and
    of each baseline's runs (name -> runs). JSON data (NaN written as ``None``)."""
    space = {**search_space_of(config), "outputs": list(config.get("data", {}).get("outputs", []))}
    outputs = space["outputs"]
    doc: dict[str, Any] = {
        "n_runs": len(runs), "seeds": [r.seed for r in runs], "interval": INTERVAL, "quantiles": QUANTILES,
        "candidate_inputs": space["candidate_inputs"], "outputs": outputs,
        "winners": winners_part(runs, space) if runs else None,
        "last_populations": last_population_part(runs, space) if runs else None,
        "runs": [run_row(r, outputs) for r in runs],
        "fitness_history": fitness_history(runs),
        "baselines": [],
    }
    for name, views in (baselines or {}).items():
        doc["baselines"].append({
            "name": name, "key": views[0].winner.key if views else None, "n_runs": len(views),
            "errors": errors_part(views, outputs), "fitness": summary(v.winner.fitness for v in views),
            "n_params": views[0].winner.n_params if views else None, "runs": [run_row(v, outputs) for v in views],
        })
    return plain(doc)
