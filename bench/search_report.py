"""The search benchmark's report: tables, paired tests per seed, the figures, where contenders searched.

Used by ``bench/search_peers.py``.
"""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.encoding import GenomeLayout

LABELS = {
    "ga": "ga-nas GA (Eq. 4.14)",
    "ga_gray": "ga-nas GA, Gray code",
    "nsga2": "ga-nas NSGA-II",
    "tpe": "Optuna TPE",
    "optuna_nsga2": "Optuna NSGA-II",
    "random": "random search",
    "tpe_hyperband": "Optuna TPE + Hyperband pruner",
    "tpe_sh": "Optuna TPE + successive-halving pruner",
    "dehb": "DEHB",
    "random_sh": "random search + successive halving",
    "ga_sh": "ga-nas GA, successive halving",
    "oracle": "the best any contender found",
}


def label(method: str) -> str:
    """``ga_sh@1/3`` -> "ga-nas GA, successive halving at 1/3 of the epochs"."""
    base, _, share = method.partition("@")
    return LABELS.get(base, base) + (f" at {share} of the epochs" if share else "")


def analyse(results: list[dict[str, Any]], methods: list[str], caches: list[Path], top: int = 20) -> str:
    """Where each contender spent its trainings, against every network trained for the seed.

    Per seed, the networks that any contender trained are ranked by Eq. 4.14; for each
    contender: the share of its trainings among the ``top`` of them, the share on networks with
    one hidden layer and every input (where the best Eq. 4.14 lies in every seed here), and the
    place of its best network in that ranking (1 = the best any contender found).
    """
    fitness: dict[int, dict[str, float]] = {}
    for path in caches:
        for entry in json.loads(path.read_text()):
            fitness.setdefault(int(entry["bench_seed"]), {})[entry["key"]] = float(entry["fitness"])
    lines = [f"| contender | share of trainings in the seed's top {top} | share on one hidden layer, all inputs | "
             "place of its best among all networks trained for the seed |", "|---|---|---|---|"]
    for m in methods:
        shares, region, places = [], [], []
        for r in (r for r in results if r["method"] == m and r["seed"] in fitness):
            ranked = sorted(fitness[r["seed"]], key=lambda k: -fitness[r["seed"]][k])
            best_of_seed = set(ranked[:top])
            keys = [k for _, _, k in r["front"]]
            shares.append(sum(k in best_of_seed for k in keys) / r["trainings"])
            region.append(sum(_one_layer_all_inputs(k) for k in keys) / r["trainings"])
            places.append(ranked.index(r["best_key"]) + 1)
        if shares:
            lines.append(f"| {label(m)} | {statistics.median(shares):.0%} | {statistics.median(region):.0%} | "
                         f"median {statistics.median(places):g} (seeds: {', '.join(map(str, places))}) |")
    return "\n".join(lines)


#: The paired comparisons the report makes: (contender, against, measure).
PAIRS = (
    ("ga", "random", "best_fitness"),
    ("ga", "tpe", "best_fitness"),
    ("ga_gray", "random", "best_fitness"),
    ("ga_gray", "tpe", "best_fitness"),
    ("ga_gray", "ga", "best_fitness"),
    ("nsga2", "optuna_nsga2", "hypervolume"),
    ("oracle", "random", "best_fitness"),  # the most any search could gain over random search here
    # at equal epochs (issue 22): the multi-fidelity GA against the multi-fidelity peers and the full GA
    ("ga_sh", "tpe_hyperband", "best_fitness"),
    ("ga_sh", "dehb", "best_fitness"),
    ("ga_sh", "tpe_sh", "best_fitness"),
    ("ga_sh", "random_sh", "best_fitness"),
    ("ga_sh", "ga", "best_fitness"),
    ("ga_sh@1/3", "tpe", "best_fitness"),  # the issue's target: a third of TPE's epochs for 150 trainings
    ("tpe_hyperband", "tpe", "best_fitness"),
    ("tpe_sh", "tpe", "best_fitness"),
    ("dehb", "tpe", "best_fitness"),
    ("random_sh", "random", "best_fitness"),
    ("tpe_hyperband", "dehb", "best_fitness"),
)


def sign_test_p(wins: int, losses: int) -> float:
    """Two-sided exact sign test (ties left out): the chance of a split at least this uneven."""
    n = wins + losses
    if n == 0:
        return 1.0
    k = min(wins, losses)
    return min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n)


def paired(results: list[dict[str, Any]], a: str, b: str, measure: str) -> dict[str, Any] | None:
    """``a`` against ``b`` seed by seed on ``measure``: wins/ties/losses, median difference, sign test, Wilcoxon."""
    va = {r["seed"]: float(r[measure]) for r in results if r["method"] == a}
    vb = {r["seed"]: float(r[measure]) for r in results if r["method"] == b}
    seeds = sorted(set(va) & set(vb))
    if not seeds:
        return None
    diffs = [va[s] - vb[s] for s in seeds]
    wins, losses = sum(d > 0 for d in diffs), sum(d < 0 for d in diffs)
    wilcoxon_p = 1.0
    if wins + losses:
        from scipy.stats import wilcoxon  # the bench extra

        wilcoxon_p = float(wilcoxon(diffs, zero_method="wilcox").pvalue)  # ties (equal values) left out
    return {"a": a, "b": b, "measure": measure, "seeds": seeds, "wins": wins, "ties": len(seeds) - wins - losses,
            "losses": losses, "median_diff": statistics.median(diffs), "mean_diff": statistics.mean(diffs),
            "sign_p": sign_test_p(wins, losses), "wilcoxon_p": wilcoxon_p,
            "per_seed": {s: (va[s], vb[s]) for s in seeds}}


def paired_table(results: list[dict[str, Any]]) -> tuple[str, list[dict[str, Any]]]:
    lines = ["| contender vs peer | measure | seeds | wins / ties / losses | median (mean) difference | "
             "sign test p | Wilcoxon p |", "|---|---|---|---|---|---|---|"]
    out = []
    best: dict[int, float] = {}
    for r in results:
        best[r["seed"]] = max(best.get(r["seed"], -math.inf), float(r["best_fitness"]))
    with_oracle = [*results, *({"method": "oracle", "seed": s, "best_fitness": f} for s, f in best.items())]
    for a, b, measure in PAIRS:
        row = paired(with_oracle, a, b, measure)
        if row is None:
            continue
        out.append(row)
        seeds = row["seeds"]
        span = f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else ",".join(map(str, seeds))
        lines.append(f"| {label(a)} vs {label(b)} | {measure.replace('_', ' ')} | {span} | "
                     f"{row['wins']} / {row['ties']} / {row['losses']} | {row['median_diff']:+.4f} "
                     f"({row['mean_diff']:+.4f}) | {row['sign_p']:.3f} | {row['wilcoxon_p']:.3f} |")
    return "\n".join(lines), out


def genome_shares(layout: GenomeLayout) -> dict[str, float]:
    """Key -> the share of all genomes that decode to it (the chance a uniform random genome is that network)."""
    from ga_nas.encoding import Genome

    counts: dict[str, int] = {}
    n = 2**layout.length
    for i in range(n):
        key = layout.key(Genome(format(i, f"0{layout.length}b")))
        counts[key] = counts.get(key, 0) + 1
    return {k: c / n for k, c in counts.items()}


def noise_band(caches: list[Path], layout: GenomeLayout, budget: int, tol: float) -> str:
    """Per seed: the networks within ``tol`` of the best any contender trained, their genome share ``p``
    and random search's chance ``1 - (1 - p) ** budget`` to train at least one of them."""
    fitness: dict[int, dict[str, float]] = {}
    for path in caches:
        for entry in json.loads(path.read_text()):
            fitness.setdefault(int(entry["bench_seed"]), {})[entry["key"]] = float(entry["fitness"])
    shares = genome_shares(layout)
    lines = [f"| seed | networks trained (any contender) | best Eq. 4.14 | networks within {tol} of it | "
             f"their share of the genomes | random search's chance to train one in {budget} |",
             "|---|---|---|---|---|---|"]
    for seed in sorted(fitness):
        f = fitness[seed]
        best = max(f.values())
        band = [k for k, v in f.items() if v >= best - tol]
        p = sum(shares[k] for k in band)
        lines.append(f"| {seed} | {len(f)} | {best:.4f} | {len(band)} | {p:.2%} | {1 - (1 - p) ** budget:.0%} |")
    return "\n".join(lines)


def training_noise(caches: list[Path], above: float = 0.94, min_seeds: int = 3) -> str:
    """How much a network's Eq. 4.14 moves with the seed (its training seed is the seed's): over the
    networks trained at ``min_seeds`` seeds or more whose median Eq. 4.14 is above ``above``, the
    standard deviation and the range over those seeds."""
    by_key: dict[str, dict[int, float]] = {}
    for path in caches:
        for entry in json.loads(path.read_text()):
            by_key.setdefault(entry["key"], {})[int(entry["bench_seed"])] = float(entry["fitness"])
    top = {k: list(v.values()) for k, v in by_key.items()
           if len(v) >= min_seeds and statistics.median(v.values()) > above}
    if not top:
        return f"no network trained at {min_seeds} seeds or more has a median Eq. 4.14 above {above}"
    sds = [statistics.pstdev(v) for v in top.values()]
    spans = [max(v) - min(v) for v in top.values()]
    counts = [len(v) for v in top.values()]
    return (f"training noise: {len(top)} networks trained at {min(counts)}-{max(counts)} seeds (median "
            f"{statistics.median(counts):g}) with median Eq. 4.14 > {above}: standard deviation over the seeds median "
            f"{statistics.median(sds):.4f} [{min(sds):.4f}, {max(sds):.4f}], range median "
            f"{statistics.median(spans):.4f} [max {max(spans):.4f}]")


def _one_layer_all_inputs(key: str) -> bool:
    inputs, hidden, _ = key.split("|")
    return inputs == "in=Fy+Mz+Fz" and hidden != "h=-" and "," not in hidden


def summarise(results: list[dict[str, Any]], methods: list[str]) -> list[dict[str, Any]]:
    rows = []
    for m in methods:
        rs = [r for r in results if r["method"] == m]
        if not rs:
            continue

        def stat(name: str, rs: list = rs) -> tuple[float, float, float]:
            values = [float(r.get(name) or 0.0) for r in rs]
            return statistics.median(values), min(values), max(values)

        rows.append({
            "method": m,
            "n_seeds": len(rs),
            "best_fitness": stat("best_fitness"),
            "hypervolume": stat("hypervolume"),
            "cache_hits": stat("cache_hits"),
            "asked": stat("asked"),
            "time_s": stat("time_s"),
            "search_s": stat("search_s"),
            "epochs_spent": stat("epochs_spent"),
        })
    return rows


def markdown_table(rows: list[dict[str, Any]], budgets: list[int]) -> str:
    at = "(full fidelity) at the contender's budget" + (f" ({' / '.join(map(str, budgets))} trainings or the epochs "
                                                        "of the next table)" if budgets else "")
    lines = [
        f"| contender | seeds | best Eq. 4.14 fitness {at}, median [min, max] | "
        "front hypervolume, median [min, max] | cache hits, median | networks asked, median | "
        "time per search [s], median (search part) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        f, h, c, a, t, s = (r[k] for k in ("best_fitness", "hypervolume", "cache_hits", "asked", "time_s", "search_s"))
        lines.append(
            f"| {label(r['method'])} | {r['n_seeds']} | {f[0]:.4f} [{f[1]:.4f}, {f[2]:.4f}] | "
            f"{h[0]:.4f} [{h[1]:.4f}, {h[2]:.4f}] | {c[0]:.0f} | {a[0]:.0f} | {t[0]:.0f} ({s[0]:.1f}) |"
        )
    return "\n".join(lines)


def plot(results: list[dict[str, Any]], methods: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for m in methods:
        rs = [r for r in results if r["method"] == m]
        if not rs:
            continue
        for ax, name in zip(axes, ("best_curve", "hv_curve"), strict=True):
            n = min(len(r[name]) for r in rs)
            curves = np.array([r[name][:n] for r in rs])
            x = np.arange(1, n + 1)
            med = np.median(curves, axis=0)
            (line,) = ax.plot(x, med, label=f"{label(m)} (median of {len(rs)})")
            ax.fill_between(x, curves.min(axis=0), curves.max(axis=0), color=line.get_color(), alpha=0.12)
    axes[0].set_ylabel("best Eq. 4.14 fitness so far")
    axes[1].set_ylabel("hypervolume of the accuracy-parameters front")
    for ax in axes:
        ax.set_xlabel("trainings")
        ax.grid(alpha=0.3)
    for ax, name in zip(axes, ("best_curve", "hv_curve"), strict=True):  # from the 16th training on
        lows = [np.median([r[name][min(len(r[name]) - 1, 15)] for r in results if r["method"] == m])
                for m in methods if any(r["method"] == m for r in results)]
        if lows:
            ax.set_ylim(bottom=min(lows) - 0.01)
    axes[1].legend(fontsize=8, loc="lower right")
    fig.suptitle("median and range over seeds")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)




# -- at equal compute (epochs) -----------------------------------------------------------------
def epoch_grid(results: list[dict[str, Any]], points: int = 61) -> np.ndarray:
    top = max((int(r.get("epochs_spent") or 0) for r in results), default=0)
    return np.linspace(0.0, float(top), points)


def curve_quartiles(rs: list[dict[str, Any]], grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Over the seeds ``rs``: the best full-fidelity fitness at each epoch count of ``grid``
    (rows: 25th percentile, median, 75th percentile), and the grid cut at the seeds' budget
    (the least of their epochs spent: the budget and the last training's overrun)."""
    from search_budget import on_grid

    end = min(int(r["epochs_spent"]) for r in rs)
    x = grid[grid <= end]
    values = np.array([on_grid(r.get("epoch_curve") or [], x) for r in rs])
    return x, np.percentile(values, [25, 50, 75], axis=0)


def compute_table(results: list[dict[str, Any]], methods: list[str]) -> str:
    """Per contender: its best full-fidelity fitness, its epochs spent and its trainings."""
    lines = ["| contender | seeds | epoch budget | best full-fidelity Eq. 4.14, median [quartiles] [min, max] | "
             "epochs spent, median [min, max] | trainings (of them full fidelity), median | time per search [s], "
             "median |", "|---|---|---|---|---|---|---|"]
    for m in methods:
        rs = [r for r in results if r["method"] == m]
        if not rs:
            continue
        f = np.array([float(r["best_fitness"]) for r in rs])
        e = [int(r.get("epochs_spent") or 0) for r in rs]
        budgets = sorted({str(r.get("budget_epochs") or f"{r.get('budget')} trainings") for r in rs})
        q1, med, q3 = np.percentile(f, [25, 50, 75])
        lines.append(f"| {label(m)} | {len(rs)} | {', '.join(budgets)} | {med:.4f} [{q1:.4f}, {q3:.4f}] "
                     f"[{f.min():.4f}, {f.max():.4f}] | {statistics.median(e):.0f} [{min(e)}, {max(e)}] | "
                     f"{statistics.median(r['trainings'] for r in rs):.0f} "
                     f"({statistics.median(r.get('full_trainings', r['trainings']) for r in rs):.0f}) | "
                     f"{statistics.median(float(r['time_s']) for r in rs):.0f} |")
    return "\n".join(lines)


def tpe_epochs(results: list[dict[str, Any]]) -> str:
    """The epochs TPE (no pruning) spent for its budget of trainings: the default epoch budget."""
    rs = [r for r in results if r["method"] == "tpe" and r.get("budget") and r.get("epochs_spent")]
    if not rs:
        return "no TPE run with a budget in trainings: no epoch budget measured"
    per_seed = {r["seed"]: int(r["epochs_spent"]) for r in rs}
    budgets = sorted({r["budget"] for r in rs})
    median = statistics.median(per_seed.values())
    return (f"epoch budget: Optuna TPE spent a median {median:g} epochs for {'/'.join(map(str, budgets))} trainings "
            f"(seeds {sorted(per_seed)}: {[per_seed[s] for s in sorted(per_seed)]}); a third: {round(median / 3)}")


def plot_epochs(results: list[dict[str, Any]], methods: list[str], path: Path) -> None:
    """Best full-fidelity Eq. 4.14 against epochs spent: median line and quartile band per contender."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = epoch_grid(results)
    fig, ax = plt.subplots(figsize=(8, 4.8))
    lows, highs = [], []
    for m in methods:
        rs = [r for r in results if r["method"] == m and r.get("epoch_curve")]
        if not rs:
            continue
        x, (q1, med, q3) = curve_quartiles(rs, grid)
        (line,) = ax.plot(x, med, label=f"{label(m)} (median of {len(rs)})")
        ax.fill_between(x, q1, q3, color=line.get_color(), alpha=0.15)
        lows.append(float(med[min(len(med) - 1, len(med) // 10)]))  # from a tenth of the budget on
        highs.append(float(q3.max()))
    if lows:
        ax.set_ylim(max(0.0, min(lows) - 0.005), max(highs) + 0.003)
    ax.set_xlabel("epochs spent (all restarts of every training)")
    ax.set_ylabel("best full-fidelity Eq. 4.14 fitness so far")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("median and quartiles over seeds")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
