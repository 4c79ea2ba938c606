"""Plots of a GA run (matplotlib, Agg backend; PNG files).

- :func:`plot_fitness`: maximum and mean fitness per generation (thesis Fig. 5.24).
- :func:`plot_parameter_evolution`: how the architecture parameters of the population evolve
  over the generations: inputs used, hidden-1 and hidden-2 sizes, activations (Fig. 5.23).
- :func:`plot_accuracy_vs_size`: accuracy of the members against network size.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only; never needs a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402


def plot_fitness(history: pd.DataFrame, path: str | Path, *, title: str = "") -> Path:
    """``history`` has columns ``generation``, ``max_fitness``, ``mean_fitness`` (and ``min_fitness``)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    if len(history):
        g = history["generation"].to_numpy()
        ax.plot(g, history["max_fitness"], "o-", label="maximum")
        ax.plot(g, history["mean_fitness"], "s--", label="mean")
        if "min_fitness" in history:
            ax.plot(g, history["min_fitness"], ":", color="0.6", label="minimum")
        ax.legend(loc="lower right")
    else:
        ax.text(0.5, 0.5, "no finished generation yet", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    ax.set_title(title or "Fitness of the successive populations")
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def plot_parameter_evolution(
    populations: Sequence[Mapping[str, Any]],
    path: str | Path,
    *,
    candidate_inputs: Sequence[str],
    activation_names: Sequence[str] = ("linear", "logistic", "tanh"),
) -> Path:
    """One panel per architecture parameter, every member of every generation as a dot.

    ``populations``: ``[{"generation": g, "members": [{"architecture": {...}, "fitness": f}, ...]}]``,
    ``architecture`` as :meth:`ga_nas.encoding.Architecture.to_dict` writes it.
    """
    fig, axes = plt.subplots(2, 3, figsize=(11, 6.2), dpi=110, sharex=True)
    ax_in, ax_use, ax_h1, ax_h2, ax_act_h, ax_act_o = axes.ravel()
    rng = np.random.default_rng(0)  # jitter only, so overlapping members stay visible
    usage = {name: [] for name in candidate_inputs}
    gens: list[int] = []
    for pop in populations:
        g = int(pop["generation"])
        members = pop.get("members", [])
        if not members:
            continue
        gens.append(g)
        archs = [m["architecture"] for m in members]
        jitter = rng.uniform(-0.15, 0.15, size=len(archs))
        hidden = [list(a.get("hidden", [])) + [0, 0] for a in archs]
        ax_in.scatter(g + jitter, [len(a["inputs"]) for a in archs], s=12, alpha=0.6)
        ax_h1.scatter(g + jitter, [h[0] for h in hidden], s=12, alpha=0.6)
        ax_h2.scatter(g + jitter, [h[1] for h in hidden], s=12, alpha=0.6)
        for name in candidate_inputs:
            usage[name].append(np.mean([name in a["inputs"] for a in archs]))
        index = {n: i for i, n in enumerate(activation_names)}
        act_h = [index.get(a["activations"][0], -1) if a.get("activations") else -1 for a in archs]
        act_o = [index.get(a.get("output_activation", "linear"), -1) for a in archs]
        ax_act_h.scatter(g + jitter, act_h, s=12, alpha=0.6)
        ax_act_o.scatter(g + jitter, act_o, s=12, alpha=0.6)
    for name, frac in usage.items():
        if frac:
            ax_use.plot(gens, frac, "o-", ms=3, label=name)
    if any(usage.values()):
        ax_use.legend(fontsize=7, loc="lower right")
    ax_in.set_ylabel("inputs used")
    ax_use.set_ylabel("fraction of members using the input")
    ax_use.set_ylim(-0.05, 1.05)
    ax_h1.set_ylabel("hidden layer 1 nodes")
    ax_h2.set_ylabel("hidden layer 2 nodes")
    ticks = list(range(-1, len(activation_names)))
    labels = ["(none)", *activation_names]
    for ax, label in ((ax_act_h, "hidden activation (layer 1)"), (ax_act_o, "output activation")):
        ax.set_yticks(ticks, labels)
        ax.set_ylabel(label)
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("generation")
    fig.suptitle("Evolution of the architecture parameters")
    fig.tight_layout()
    return _save(fig, path)


def plot_accuracy_vs_size(members: Sequence[Mapping[str, Any]], path: str | Path, *, title: str = "") -> Path:
    """Accuracy (and fitness) of members against their number of parameters."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    ok = [m for m in members if m.get("status") in ("ok", "diverged") and m.get("n_params")]
    if ok:
        n = np.array([m["n_params"] for m in ok], dtype=float)
        acc = np.array([m.get("accuracy", np.nan) for m in ok], dtype=float)
        fit = np.array([m.get("fitness", np.nan) for m in ok], dtype=float)
        ax.scatter(n, acc, s=18, label="validation accuracy")
        ax.scatter(n, fit, s=10, marker="x", label="fitness (Eq. 4.14)")
        ax.set_xscale("log")
        ax.legend(loc="lower right")
    else:
        ax.text(0.5, 0.5, "no evaluated member yet", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("number of parameters")
    ax.set_ylabel("accuracy / fitness")
    ax.set_title(title or "Accuracy against network size")
    ax.grid(True, alpha=0.3, which="both")
    return _save(fig, path)


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
