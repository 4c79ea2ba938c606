"""Plots of a GA run, as PNG bytes (matplotlib's object API: no pyplot, no global backend).

- :func:`fitness_figure`: maximum and mean fitness per generation (thesis Fig. 5.24).
- :func:`parameter_figure`: the evolution of the architecture parameters over the generations:
  inputs used (count and per input), hidden-1 and hidden-2 sizes, activations (Fig. 5.23).
- :func:`accuracy_size_figure`: accuracy of the final population against network size.
- :func:`run_plots`: the three PNGs of a run (what the report and the export write).

The figures are built on :class:`matplotlib.figure.Figure` directly, so that drawing them never
switches the backend of the process that imports this module (a notebook keeps its own).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ga_nas.report.evolution import Distribution, ParameterEvolution, parameter_evolution, search_space_of

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from ga_nas.storage.reader import RunSnapshot

#: File names of the plots of a run.
FITNESS_PNG = "fitness.png"
PARAMETERS_PNG = "parameters.png"
ACCURACY_PNG = "accuracy_vs_size.png"
PARETO_PNG = "pareto_front.png"
PLOT_FILES: tuple[str, ...] = (FITNESS_PNG, PARAMETERS_PNG, ACCURACY_PNG, PARETO_PNG)

_BEST = "#c0392b"
_DPI = 110


def render_png(fig: Figure) -> bytes:
    """The figure as PNG bytes (the figure is not kept anywhere: no pyplot registry)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI, metadata={"Software": "ga-nas"})
    return buf.getvalue()


def _figure(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=_DPI, layout="constrained")


def _empty(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="0.35")
    ax.set_xticks([])
    ax.set_yticks([])


# ---------------------------------------------------------------------------------------------
# Fig. 5.24: fitness per generation
# ---------------------------------------------------------------------------------------------
def fitness_figure(
    history: Sequence[Mapping[str, Any]], *, n_generations: int | None = None, title: str = ""
) -> Figure:
    """Maximum and mean fitness per generation (and the min-max band).

    ``history``: ``history.csv`` rows with ``generation``, ``max_fitness``, ``mean_fitness``,
    ``min_fitness``. ``n_generations``: the planned count; the axis then shows the whole run.
    """
    fig = _figure(6.4, 4.0)
    ax = fig.add_subplot()
    rows = [r for r in history if _finite(r.get("max_fitness")) and _finite(r.get("mean_fitness"))]
    if rows:
        g = np.array([r["generation"] for r in rows], dtype=float)
        high = np.array([r["max_fitness"] for r in rows], dtype=float)
        mean = np.array([r["mean_fitness"] for r in rows], dtype=float)
        low = np.array([r.get("min_fitness") if _finite(r.get("min_fitness")) else np.nan for r in rows], dtype=float)
        if np.isfinite(low).all():
            ax.fill_between(g, low, high, color="C0", alpha=0.12, lw=0, label="range of the population")
        ax.plot(g, high, "o-", color="C0", label="maximum")
        ax.plot(g, mean, "s--", color="C1", label="mean")
        ax.legend(loc="lower right")
        if n_generations and n_generations > len(rows):
            ax.set_xlim(-0.5, n_generations - 0.5)
            ax.text(0.02, 0.97, f"{len(rows)} of {n_generations} generations done", transform=ax.transAxes,
                    va="top", color="0.35")
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.grid(True, alpha=0.3)
    else:
        _empty(ax, "no finished generation yet")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    ax.set_title(title or "Maximum and mean fitness of the successive populations")
    return fig


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value)


# ---------------------------------------------------------------------------------------------
# Fig. 5.23: parameter evolution
# ---------------------------------------------------------------------------------------------
def parameter_figure(
    evolution: ParameterEvolution, *, hidden_max: Sequence[int] = (), title: str = ""
) -> Figure:
    """Six panels: number of inputs, use of each input, hidden-1 and hidden-2 sizes, hidden and
    output activations. Sizes are drawn as bubbles (area: share of the population), shares as
    heat maps; the red line / marks follow each generation's best member."""
    fig = _figure(12.0, 7.0)
    axes = fig.subplots(2, 3)
    fig.suptitle(title or "Evolution of the architecture parameters (population of each generation)")
    ax_n, ax_use, ax_h1, ax_h2, ax_act, ax_out = axes.ravel()
    g = np.asarray(evolution.generations, dtype=float)
    if not len(g):
        for ax in axes.ravel():
            _empty(ax, "no finished generation yet")
        return fig
    sizes = np.asarray(evolution.n_members, dtype=float)

    _bubbles(ax_n, g, sizes, evolution.n_inputs, "inputs used")
    ax_n.set_ylim(-0.3, len(evolution.candidate_inputs) + 0.3)

    names = list(evolution.candidate_inputs)
    _heat(ax_use, g, names, [evolution.input_use[n] for n in names],
          [evolution.best_inputs[n] for n in names], "share of members using each input")

    for i, (ax, label) in enumerate(((ax_h1, "hidden layer 1 nodes"), (ax_h2, "hidden layer 2 nodes"))):
        if i < len(evolution.hidden):
            _bubbles(ax, g, sizes, evolution.hidden[i], label + " (0: no layer)")
            if i < len(hidden_max):
                ax.set_ylim(-0.5, hidden_max[i] + 0.5)
        else:
            _empty(ax, f"the search space has no hidden layer {i + 1}")
            ax.set_title(label, fontsize=10)

    hidden_layers = [layer for layer in evolution.layer_names if layer != "output"]
    rows, values, best = [], [], []
    for layer in hidden_layers:
        for act in evolution.activation_names[layer]:
            rows.append(f"{layer}: {act}")
            values.append(evolution.activations[layer][act])
            best.append(tuple(b == act for b in evolution.best_activations[layer]))
    if rows:
        _heat(ax_act, g, rows, values, best, "hidden activations (share of members with the layer)")
    else:
        _empty(ax_act, "no hidden layer in the search space")
    outs = evolution.activation_names["output"]
    _heat(ax_out, g, list(outs), [evolution.activations["output"][a] for a in outs],
          [tuple(b == a for b in evolution.best_activations["output"]) for a in outs], "output activation")
    for ax in axes[1]:
        ax.set_xlabel("generation")
    return fig


def _bubbles(ax, g: np.ndarray, sizes: np.ndarray, dist: Distribution, label: str) -> None:
    for x, n, counts in zip(g, sizes, dist.counts, strict=True):
        values = np.fromiter(counts, dtype=float)
        share = np.fromiter(counts.values(), dtype=float) / n
        ax.scatter(np.full_like(values, x), values, s=20 + 260 * share, color="C0", alpha=0.35, lw=0)
    ax.plot(g, dist.mean, "--", color="0.4", lw=1, label="mean")
    ax.plot(g, dist.best, "o-", color=_BEST, ms=3.5, lw=1.4, label="best member")
    ax.set_title(label, fontsize=10)
    ax.legend(fontsize=7, loc="best")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.grid(True, alpha=0.3)


def _heat(ax, g: np.ndarray, rows: Sequence[str], values: Sequence[Sequence[float]],
          best: Sequence[Sequence[bool]], label: str) -> None:
    data = np.asarray(values, dtype=float).reshape(len(rows), len(g))
    masked = np.ma.masked_invalid(data)
    extent = (g[0] - 0.5, g[-1] + 0.5, len(rows) - 0.5, -0.5)
    image = ax.imshow(masked, aspect="auto", cmap="Blues", vmin=0.0, vmax=1.0, extent=extent, interpolation="nearest")
    marks = np.asarray(best, dtype=bool).reshape(len(rows), len(g))
    yy, xx = np.nonzero(marks)
    ax.scatter(g[xx], yy, marker="o", s=14, color=_BEST, label="best member")
    ax.set_yticks(range(len(rows)), rows, fontsize=8)
    ax.set_title(label, fontsize=10)
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.figure.colorbar(image, ax=ax, fraction=0.05, pad=0.02)


# ---------------------------------------------------------------------------------------------
# accuracy against size
# ---------------------------------------------------------------------------------------------
def accuracy_size_figure(
    members: Sequence[Mapping[str, Any]],
    *,
    evaluated: Sequence[Mapping[str, Any]] = (),
    best_key: str | None = None,
    title: str = "",
) -> Figure:
    """Validation accuracy against the number of parameters.

    ``members``: the population to show (the final one), with ``n_params``, ``accuracy`` and
    ``status``; ``evaluated``: every evaluated network (drawn in grey, with the front of the
    most accurate network at each size or smaller); ``best_key``: marked with a star.
    """
    fig = _figure(6.4, 4.2)
    ax = fig.add_subplot()
    shown = _trained(members)
    everything = _trained(evaluated)
    if not shown and not everything:
        _empty(ax, "no trained network yet")
    else:
        if everything:
            n = np.array([m.n_params for m in everything], dtype=float)
            acc = np.array([m.accuracy for m in everything], dtype=float)
            ax.scatter(n, acc, s=12, color="0.7", lw=0, label=f"all evaluated ({len(everything)})")
            front_n, front_acc = _front(n, acc)
            ax.step(front_n, front_acc, where="post", color="0.45", lw=1, label="most accurate up to this size")
        if shown:
            n = np.array([m.n_params for m in shown], dtype=float)
            acc = np.array([m.accuracy for m in shown], dtype=float)
            ax.scatter(n, acc, s=30, color="C0", alpha=0.8, label=f"final population ({len(shown)})")
        star = next((m for m in (*shown, *everything) if m.key == best_key), None)
        if star is not None:
            ax.scatter([star.n_params], [star.accuracy], marker="*", s=160, color=_BEST, zorder=5,
                       label="best member")
        ax.set_xscale("log")
        _plain_log_ticks(ax, [m.n_params for m in (*shown, *everything)])
        _legend_below(fig, ax)
        ax.grid(True, alpha=0.3, which="both")
    ax.set_xlabel("number of parameters (weights and biases)")
    ax.set_ylabel("validation accuracy")
    ax.set_title(title or "Accuracy against network size")
    return fig


def _plain_log_ticks(ax, sizes: Sequence[float]) -> None:
    """Parameter counts as plain numbers (15, not 1.5x10^1); minor ticks labelled over a short span."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    plain = FuncFormatter(lambda value, _pos: f"{value:g}")
    ax.xaxis.set_major_formatter(plain)
    short = max(sizes) / min(sizes) < 30
    ax.xaxis.set_minor_formatter(plain if short else NullFormatter())
    ax.tick_params(axis="x", which="minor", labelsize=7)


def _trained(members: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    return [
        m for m in members
        if str(m.status) in ("ok", "diverged") and _finite(m.accuracy) and _finite(m.n_params)
        and m.n_params > 0
    ]


def _front(n: np.ndarray, acc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The running maximum of the accuracy over networks of increasing size."""
    order = np.lexsort((-acc, n))
    sizes, best = [], []
    top = -np.inf
    for i in order:
        if acc[i] > top:
            top = acc[i]
            sizes.append(n[i])
            best.append(top)
    sizes.append(n.max())
    best.append(top)
    return np.asarray(sizes), np.asarray(best)


# ---------------------------------------------------------------------------------------------
# the Pareto front
# ---------------------------------------------------------------------------------------------
def pareto_figure(
    evaluated: Sequence[Mapping[str, Any]],
    front: Sequence[Any],
    hypervolumes: Sequence[tuple[int, float]],
    *,
    chosen_key: str | None = None,
    objectives: Sequence[str] = ("accuracy", "n_params"),
) -> Figure:
    """Left: accuracy against parameters, every evaluated network, the Pareto front (``pareto.csv``'s
    members, :class:`ga_nas.storage.pareto.ParetoMember`) and the chosen member; right: the
    front's hypervolume after each generation."""
    fig = _figure(11.0, 4.2)
    ax, hv_ax = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
    everything = _trained(evaluated)
    star = None
    if not everything:
        _empty(ax, "no trained network yet")
    else:
        n = np.array([m.n_params for m in everything], dtype=float)
        acc = np.array([m.accuracy for m in everything], dtype=float)
        ax.scatter(n, acc, s=12, color="0.7", lw=0, label=f"all evaluated ({len(everything)})")
        if front:
            fn = np.array([m.n_params for m in front], dtype=float)
            fa = np.array([m.accuracy for m in front], dtype=float)
            ax.plot(fn, fa, "o-", color="C0", ms=5, lw=1,
                    label=f"Pareto front ({len(front)}; {', '.join(objectives)})")
        star = next((m for m in everything if m.key == chosen_key), None)
        if star is not None:
            ax.scatter([star.n_params], [star.accuracy], marker="*", s=160, color=_BEST, zorder=5,
                       label="chosen member (best Eq. 4.14)")
        ax.set_xscale("log")
        _plain_log_ticks(ax, list(n))
        _legend_below(fig, ax)
        ax.grid(True, alpha=0.3, which="both")
    ax.set_xlabel("number of parameters (weights and biases)")
    ax.set_ylabel("validation accuracy")
    ax.set_title("Pareto front: accuracy against size (numbers: pareto:K)")
    if hypervolumes:
        g = [h[0] for h in hypervolumes]
        hv_ax.plot(g, [h[1] for h in hypervolumes], "o-", color="C2", ms=4)
        hv_ax.xaxis.get_major_locator().set_params(integer=True)
        hv_ax.grid(True, alpha=0.3)
    else:
        _empty(hv_ax, "no finished generation yet")
    hv_ax.set_xlabel("generation")
    hv_ax.set_ylabel("hypervolume (accuracy x parameter fraction)")
    hv_ax.set_title("Hypervolume of the accuracy-parameters front")
    if everything and front:
        _label_front(ax, front, star)
    return fig


def _label_front(ax, front: Sequence[Any], star: Mapping[str, Any] | None) -> None:
    """Each front member's K (``pareto:K``) beside its point, no two labels overlapping (on the
    laid-out figure: call it last). Where the front is too crowded for some, a note says how many
    are left out, and the labels are placed again around it."""
    from ga_nas.report.labels import place_labels

    def place(avoid=()):
        return place_labels(ax, [(m.n_params, m.accuracy) for m in front], [str(m.rank) for m in front],
                            marks=[(star.n_params, star.accuracy)] if star is not None else [],
                            mark_pt=7.0, avoid=avoid, fontsize=7, color="C0")

    def note_text(left_out: int) -> str:
        return f"{left_out} of {len(front)} numbers left out where the front is crowded (pareto.csv lists every K)"

    placement = place()
    if not placement.left_out:
        return
    placement.remove()
    note = ax.text(0.01, 0.99, note_text(len(front)), transform=ax.transAxes, ha="left", va="top", fontsize=7,
                   color="0.35", in_layout=False)  # as wide as its text can get
    note.set_text(note_text(place(avoid=[note]).left_out))


def _legend_below(fig: Figure, ax) -> None:
    """The legend of ``ax`` under the figure's axes, where it covers no point (constrained layout
    makes room for it)."""
    handles, labels = ax.get_legend_handles_labels()
    columns = 2 if fig.get_figwidth() < 8 else 3  # the widest entries side by side fit the figure
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(handles), columns), fontsize=8,
               frameon=False)


def _largest_params(space: Mapping[str, Any], outputs: Sequence[str]) -> int | None:
    from ga_nas.encoding import Architecture

    inputs = space["candidate_inputs"]
    if not inputs or not outputs:
        return None
    hidden = [h for h in space["hidden_max"] if h > 0]
    return Architecture(inputs, outputs, hidden, [space["hidden_activations"][0]] * len(hidden)).n_params


# ---------------------------------------------------------------------------------------------
# the plots of a run
# ---------------------------------------------------------------------------------------------
def run_plots(snapshot: RunSnapshot) -> dict[str, bytes]:
    """The PNGs of a run: :data:`FITNESS_PNG`, :data:`PARAMETERS_PNG`, :data:`ACCURACY_PNG`."""
    space = search_space_of(snapshot.config)
    evolution = parameter_evolution(
        snapshot.populations,
        candidate_inputs=space["candidate_inputs"] or _inputs_seen(snapshot),
        n_hidden_layers=space["n_hidden_layers"],
        hidden_activations=space["hidden_activations"],
        output_activations=space["output_activations"],
    )
    ranking = snapshot.ranking()
    final = snapshot.final_population
    if final is None:
        members: list[Mapping[str, Any]] = []
        accuracy_title = "Accuracy against network size (no finished generation yet: all evaluated so far)"
    else:
        members = final
        accuracy_title = f"Accuracy against network size (population of generation {snapshot.populations[-1].generation})"
    return {
        FITNESS_PNG: render_png(fitness_figure([row.to_json() for row in snapshot.history],
                                               n_generations=snapshot.n_generations)),
        PARAMETERS_PNG: render_png(parameter_figure(evolution, hidden_max=space["hidden_max"])),
        ACCURACY_PNG: render_png(
            accuracy_size_figure(
                members, evaluated=list(snapshot.records.values()),
                best_key=ranking[0].key if ranking else None, title=accuracy_title,
            )
        ),
        PARETO_PNG: render_png(_pareto_of(snapshot, space, ranking)),
    }


def _pareto_of(snapshot: RunSnapshot, space: Mapping[str, Any], ranking: Sequence[Mapping[str, Any]]) -> Figure:
    from ga_nas.storage.pareto import hypervolume_by_generation, pareto_front

    objectives = snapshot.objectives
    records = list(snapshot.records.values())
    front = pareto_front(records, objectives)  # what pareto.csv holds, from the journal read defensively
    largest = _largest_params(space, snapshot.outputs) or max((r.n_params for r in records), default=1)
    return pareto_figure(
        records, front, hypervolume_by_generation(records, largest),
        chosen_key=ranking[0].key if ranking else None, objectives=objectives,
    )


def _inputs_seen(snapshot: RunSnapshot) -> list[str]:
    seen: dict[str, None] = {}
    for pop in snapshot.populations:
        for m in pop.members:
            for name in m.architecture.inputs:
                seen[name] = None
    return list(seen)
