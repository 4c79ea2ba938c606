"""The aggregates of a study as CSV tables, one per table (``tables/*.csv``).

=================  ============================================================================
table              rows
=================  ============================================================================
``inputs``         group (winners, last_populations) x candidate input: share, 95 % interval
``hidden``         group x hidden layer x node count (0: absent): how many networks, their share
``activations``    group x layer x activation: share among the networks with the layer, interval
``summary``        group x quantity (fitness, parameters, inputs, node counts, RMSE per split and
                   output, of the winners and of each baseline): n, median, quartiles, min, max, mean
``winners``        one row per seed: the winner's key, fitness, size, RMSE per split and output
``baselines``      one row per baseline and seed, as ``winners``
``fitness``        seed x generation: the maximum, mean and best-so-far fitness (history.csv)
=================  ============================================================================

Numbers are written with ``repr`` (they read back bit for bit); an empty cell is no value.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from typing import Any

from ga_nas.study.aggregate import SPLITS

GROUPS = ("winners", "last_populations")
SUMMARY_COLUMNS = ("n", "median", "q1", "q3", "min", "max", "mean")
TABLE_FILES = ("inputs.csv", "hidden.csv", "activations.csv", "summary.csv", "winners.csv", "baselines.csv",
               "fitness.csv")


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    return repr(value) if isinstance(value, float) else value


def _csv(columns: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> bytes:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({c: _cell(row.get(c)) for c in columns})
    return buffer.getvalue().encode("utf-8")


def _groups(agg: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    return [(g, agg[g]) for g in GROUPS if agg.get(g)]


def _share_rows(agg: Mapping[str, Any], part: str) -> list[dict[str, Any]]:
    return [{"group": g, **row} for g, doc in _groups(agg) for row in doc[part]]


def _hidden_rows(agg: Mapping[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for group, doc in _groups(agg):
        for layer in doc["hidden"]:
            total = sum(layer["counts"].values())
            for nodes, count in layer["counts"].items():
                rows.append({"group": group, "layer": layer["layer"], "nodes": int(nodes), "count": count,
                             "share": count / total if total else None})
    return rows


def _summary_rows(agg: Mapping[str, Any]) -> list[dict[str, Any]]:
    rows = []

    def add(group: str, quantity: str, values: Mapping[str, Any]) -> None:
        rows.append({"group": group, "quantity": quantity, **{c: values.get(c) for c in SUMMARY_COLUMNS}})

    winners = agg.get("winners")
    if winners:
        for quantity in ("fitness", "n_params", "n_inputs"):
            add("winners", quantity, winners[quantity])
        for layer in winners["hidden"]:
            add("winners", f"{layer['layer']} nodes", layer)
        _add_errors(add, "winners", winners["errors"])
    last = agg.get("last_populations")
    if last:
        for layer in last["hidden"]:
            add("last_populations", f"{layer['layer']} nodes", layer)
    for baseline in agg.get("baselines", []):
        add(f"baseline {baseline['name']}", "fitness", baseline["fitness"])
        _add_errors(add, f"baseline {baseline['name']}", baseline["errors"])
    return rows


def _add_errors(add: Any, group: str, errors: Mapping[str, Mapping[str, Any]]) -> None:
    for split in SPLITS:
        for output, values in errors.get(split, {}).items():
            add(group, f"RMSE {split} {output}", values)


def _run_columns(outputs: Sequence[str]) -> list[str]:
    return ["seed", "run_dir", "key", "fitness", "accuracy", "n_params", "n_inputs", "generation",
            *(f"rmse_{split}_{out}" for split in SPLITS for out in outputs)]


def _run_rows(runs: Sequence[Mapping[str, Any]], head: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    rows = []
    for run in runs:
        row = {**(head or {}), **{k: v for k, v in run.items() if k != "errors"}}
        for split, errors in run["errors"].items():
            row.update({f"rmse_{split}_{out}": value for out, value in errors.items()})
        rows.append(row)
    return rows


def study_tables(agg: Mapping[str, Any]) -> dict[str, bytes]:
    """File name -> CSV content of every table of the aggregates ``agg``."""
    outputs = list(agg.get("outputs", []))
    share = ["share", "low", "high", "k", "n", "n_seeds", "members_k", "members_n"]
    return {
        "inputs.csv": _csv(["group", "input", *share], _share_rows(agg, "inputs")),
        "hidden.csv": _csv(["group", "layer", "nodes", "count", "share"], _hidden_rows(agg)),
        "activations.csv": _csv(["group", "layer", "activation", *share], _share_rows(agg, "activations")),
        "summary.csv": _csv(["group", "quantity", *SUMMARY_COLUMNS], _summary_rows(agg)),
        "winners.csv": _csv(_run_columns(outputs), _run_rows(agg.get("runs", []))),
        "baselines.csv": _csv(["baseline", *_run_columns(outputs)], [
            row for b in agg.get("baselines", []) for row in _run_rows(b["runs"], {"baseline": b["name"]})]),
        "fitness.csv": _csv(["seed", "generation", "max_fitness", "mean_fitness", "best_fitness_so_far"], [
            {"seed": run["seed"], **g} for run in agg.get("fitness_history", []) for g in run["generations"]]),
    }
