"""The figures of a study, as PNG bytes (matplotlib's object API, as :mod:`ga_nas.report.plots`).

- ``inputs.png``: how often each candidate input is used, by the winners and in the last
  populations, with the 95 % intervals;
- ``hidden.png``: the node counts of each hidden layer (0: absent), winners and last populations;
- ``activations.png``: the share of each activation per layer, with the intervals;
- ``fitness.png``: the best fitness of every generation, one line per seed, and their median;
- ``errors.png``: the test RMSE of each output, of the winners and of each baseline, per seed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ga_nas.report.plots import render_png

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

FIGURE_FILES = ("inputs.png", "hidden.png", "activations.png", "fitness.png", "errors.png")
_GROUPS = (("winners", "winners", "C3"), ("last_populations", "last populations", "C0"))


def _figure(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=110, layout="constrained")


def _nan(value: Any) -> float:
    return float("nan") if value is None else float(value)


def _shares(ax: Any, labels: Sequence[str], groups: Sequence[tuple[str, Sequence[Mapping[str, Any]], str]]) -> None:
    """Markers with interval bars, one per group, side by side at every label."""
    x = np.arange(len(labels), dtype=float)
    for offset, (name, rows, colour) in zip(np.linspace(-0.12, 0.12, max(len(groups), 1)), groups, strict=False):
        share = np.array([_nan(r["share"]) for r in rows])
        low = np.array([_nan(r["low"]) for r in rows])
        high = np.array([_nan(r["high"]) for r in rows])
        ax.errorbar(x + offset, share, yerr=[share - low, high - share], fmt="o", color=colour, capsize=3, label=name)
    ax.set_xticks(x, labels, rotation=20 if max((len(s) for s in labels), default=0) > 6 else 0)
    ax.set_ylim(-0.03, 1.03)
    ax.grid(axis="y", alpha=0.3)


def inputs_figure(agg: Mapping[str, Any]) -> Figure:
    fig = _figure(6.8, 3.8)
    ax = fig.add_subplot()
    names = list(agg["candidate_inputs"])
    groups = [(label, agg[key]["inputs"], colour) for key, label, colour in _GROUPS if agg.get(key)]
    _shares(ax, names, groups)
    ax.set_ylabel("share using the input")
    ax.set_title(f"Inputs over {agg['n_runs']} seeds (95 % Wilson intervals)")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, frameon=False)
    return fig


def hidden_figure(agg: Mapping[str, Any]) -> Figure:
    layers = agg["winners"]["hidden"] if agg.get("winners") else []
    fig = _figure(4.0 * max(len(layers), 1), 3.6)
    for i, layer in enumerate(layers):
        ax = fig.add_subplot(1, max(len(layers), 1), i + 1)
        last = agg["last_populations"]["hidden"][i] if agg.get("last_populations") else {"counts": {}}
        nodes = sorted({int(n) for n in (*layer["counts"], *last["counts"])})
        for (_, label, colour), data, width in ((_GROUPS[0], layer, -0.2), (_GROUPS[1], last, 0.2)):
            total = sum(data["counts"].values()) or 1
            ax.bar(np.array(nodes) + width, [data["counts"].get(str(n), 0) / total for n in nodes], width=0.4,
                   color=colour, alpha=0.8, label=label)
        ax.set_xticks(nodes)
        ax.set_xlabel(f"{layer['layer']}: nodes (0: absent)")
        ax.set_ylabel("share of networks")
        ax.set_title(f"{layer['layer']}: winners' median {layer['median']:g}")
        ax.grid(axis="y", alpha=0.3)
    if layers:
        fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, frameon=False)
    return fig


def activations_figure(agg: Mapping[str, Any]) -> Figure:
    winners = agg["winners"]["activations"] if agg.get("winners") else []
    layers = list(dict.fromkeys(r["layer"] for r in winners))
    fig = _figure(3.2 * max(len(layers), 1), 3.6)
    for i, layer in enumerate(layers):
        ax = fig.add_subplot(1, max(len(layers), 1), i + 1)
        groups = [(label, [r for r in agg[key]["activations"] if r["layer"] == layer], colour)
                  for key, label, colour in _GROUPS if agg.get(key)]
        _shares(ax, [r["activation"] for r in groups[0][1]], groups)
        ax.set_title(layer)
        if i == 0:
            ax.set_ylabel("share among networks with the layer")
    if layers:
        fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, frameon=False)
    return fig


def fitness_figure(agg: Mapping[str, Any]) -> Figure:
    fig = _figure(6.4, 4.0)
    ax = fig.add_subplot()
    curves: dict[int, list[float]] = {}
    for run in agg.get("fitness_history", []):
        gens = [g["generation"] for g in run["generations"]]
        best = [_nan(g["max_fitness"]) for g in run["generations"]]
        ax.plot(gens, best, "-", lw=1, alpha=0.55, label=f"seed {run['seed']}")
        for g, value in zip(gens, best, strict=True):
            curves.setdefault(g, []).append(value)
    if curves:
        gens = sorted(curves)
        ax.plot(gens, [float(np.median(curves[g])) for g in gens], "k-", lw=2.2, label="median over the seeds")
    ax.set_xlabel("generation")
    ax.set_ylabel("best fitness of the generation")
    ax.set_title(f"Fitness of {agg['n_runs']} seeds")
    ax.grid(alpha=0.3)
    if len(curves) and agg["n_runs"] <= 12:
        ax.legend(fontsize=7, ncol=2)
    return fig


def errors_figure(agg: Mapping[str, Any], split: str = "test") -> Figure:
    outputs = list(agg.get("outputs", []))
    fig = _figure(3.0 * max(len(outputs), 1), 3.8)
    groups = [("GA winners", agg.get("runs", []))] + [(b["name"], b["runs"]) for b in agg.get("baselines", [])]
    for i, output in enumerate(outputs):
        ax = fig.add_subplot(1, max(len(outputs), 1), i + 1)
        for j, (_, runs) in enumerate(groups):
            values = [v for v in (r["errors"].get(split, {}).get(output) for r in runs) if v is not None]
            if values:
                ax.boxplot([values], positions=[j], widths=0.5, showfliers=False)
                ax.plot(np.full(len(values), j) + np.linspace(-0.1, 0.1, len(values)), values, "o", ms=3, alpha=0.7)
        ax.set_xticks(range(len(groups)), [g[0] for g in groups], rotation=15)
        ax.set_title(f"{split} RMSE of {output}")
        ax.grid(axis="y", alpha=0.3)
    return fig


def study_figures(agg: Mapping[str, Any]) -> dict[str, bytes]:
    """File name -> PNG of every figure of the aggregates ``agg`` (none before a run has finished)."""
    if not agg.get("n_runs"):
        return {}
    makers = (inputs_figure, hidden_figure, activations_figure, fitness_figure, errors_figure)
    return {name: render_png(make(agg)) for name, make in zip(FIGURE_FILES, makers, strict=True)}
