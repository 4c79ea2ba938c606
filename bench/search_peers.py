"""The search strategy side by side: ga-nas GA and NSGA-II against Optuna (TPE, NSGA-II) and random search.

    python bench/search_peers.py [--budget 150] [--seeds 5] [--methods ga nsga2 tpe optuna_nsga2 random]
        [--json bench/out/search_peers.json] [--plot docs/search_peers.png]
    python bench/search_peers.py --from-json bench/out/search_peers.json --plot docs/search_peers.png

The problem is the quickstart's (``configs/quickstart.yaml``): the same data, search space
(3 candidate inputs, up to 16 and 8 hidden nodes, logistic/tanh hidden activations, linear
output), trainer (Levenberg-Marquardt, 200 epochs, 2 restarts) and Eq. 4.14 fitness. Every
contender is given the same budget counted in trainings: a network is trained the first time a
contender asks for it; asking again is a cache hit (free, counted). Each network is trained with
``evaluation_seed(seed, key)``, so within a seed every contender sees the same landscape and
only the search strategy differs.

Contenders (all in this process, one thread, one after the other, interleaved by seed):

- ``ga``: ga-nas's GA with the quickstart's settings (population 16, tournament 3, one-point
  crossover 0.8, bit flip 0.05, elitism 1, 10 % immigrants), selection on Eq. 4.14;
- ``ga_gray``: the same with ``encoding.code: gray`` (the same networks and codes per network,
  each field read as a reflected Gray code, so a one-bit flip steps to the next node count);
- ``nsga2``: the same with ``ga.selection: {kind: nsga2}`` on (accuracy, n_params);
- ``tpe``: Optuna's ``TPESampler`` maximising Eq. 4.14;
- ``optuna_nsga2``: Optuna's ``NSGAIISampler`` (population 16) on (accuracy max, n_params min);
- ``random``: random genomes (uniform bits, as the GA's generation 0).

The Optuna search space is the genome's, as Optuna parameters: one boolean per input (none
selected = all, as in the genome), ``hidden1`` 0..16, ``hidden2`` 0..8 (asked only when
``hidden1`` > 0), an activation per present layer.

Measured per contender and seed: the best Eq. 4.14 fitness after every training, the
hypervolume of the accuracy-parameters front of all networks it evaluated
(:func:`ga_nas.storage.pareto.hypervolume`, reference accuracy 0 and the largest network of the
space), the cache hits, and the time. Training is the same work for every contender, so each
network is trained once per seed and its measured training time is charged to every contender
that asks for it: ``time_s`` = the contender's own search time + the training time of its
networks. Fitness figures are deterministic; times depend on the machine's load.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from ga_nas.config import load_config  # noqa: E402
from ga_nas.config.run import RunConfig  # noqa: E402
from ga_nas.encoding import Architecture, GenomeLayout  # noqa: E402
from ga_nas.evolution import GeneticAlgorithm, evaluation_seed  # noqa: E402
from ga_nas.storage.pareto import hypervolume, non_dominated  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("ga", "ga_gray", "nsga2", "tpe", "optuna_nsga2", "random")
LABELS = {
    "ga": "ga-nas GA (Eq. 4.14)",
    "ga_gray": "ga-nas GA, Gray code",
    "nsga2": "ga-nas NSGA-II",
    "tpe": "Optuna TPE",
    "optuna_nsga2": "Optuna NSGA-II",
    "random": "random search",
    "oracle": "the best any contender found",
}


class BudgetSpent(Exception):
    pass


@dataclass
class Problem:
    config: RunConfig
    layout: GenomeLayout
    context: Any
    max_params: int
    trained: dict[tuple[int, str], dict[str, Any]] = field(default_factory=dict)  # (seed, key) -> record
    train_clock_s: float = 0.0  # seconds spent training so far (each network once per seed)

    def train(self, seed: int, arch: Architecture) -> dict[str, Any]:
        from ga_nas.fitness.evaluate import EvaluationTask, evaluate_member

        slot = (seed, arch.key)
        if slot not in self.trained:
            genome = self.layout.encode(arch)
            task = EvaluationTask(arch.key, genome.to_str(), arch.to_dict(), evaluation_seed(seed, arch.key), 0)
            started = time.perf_counter()
            record = evaluate_member(task, self.context).record.to_json()  # plain data, cached as JSON
            record["bench_train_s"] = time.perf_counter() - started
            self.train_clock_s += record["bench_train_s"]
            self.trained[slot] = record
        return self.trained[slot]


def load_problem(config_path: Path) -> Problem:
    import torch

    from ga_nas.fitness.evaluate import EvaluationContext
    from ga_nas.fitness.penalty import FitnessFunction
    from ga_nas.runner.data import load_run_data

    torch.set_num_threads(1)
    config = load_config(config_path, RunConfig)
    data = load_run_data(config.data, seed=config.seed, config_dir=config_path.parent)
    layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
    context = EvaluationContext(
        data=data.training,
        trainer_config=config.trainer_config(),
        fitness=FitnessFunction.from_config(config.fitness, layout),
    )
    hidden = [h for h in layout.hidden_max if h > 0]
    largest = Architecture(layout.inputs, layout.outputs, hidden, [layout.hidden_activations[0]] * len(hidden))
    return Problem(config, layout, context, largest.n_params)


class Budget:
    """Counts the trainings of one contender; every call after the budget raises :class:`BudgetSpent`."""

    def __init__(self, problem: Problem, seed: int, budget: int) -> None:
        self.problem, self.seed, self.budget = problem, seed, budget
        self.records: dict[str, dict[str, Any]] = {}
        self.best_curve: list[float] = []  # best Eq. 4.14 after training 1, 2, ...
        self.hv_curve: list[float] = []  # front hypervolume after training 1, 2, ...
        self.asked = 0
        self.cache_hits = 0
        self.distinct_by_ask: list[int] = []  # trainings done after each counted request
        self.train_s = 0.0
        self._front: list[tuple[float, float]] = []

    @property
    def spent(self) -> bool:
        return len(self.records) >= self.budget

    def evaluate(self, arch: Architecture, *, count: bool = True) -> dict[str, Any]:
        """The record of ``arch``: trained now (one of the budget) or from this contender's cache.

        ``count``: count the request as asked (and as a cache hit if known); the GA counts its
        requests itself (its own cache hands repeated networks their fitness without asking).
        """
        record = self.records.get(arch.key)
        if count:
            self.asked += 1
            self.cache_hits += record is not None
        if record is not None:
            if count:
                self.distinct_by_ask.append(len(self.records))
            return record
        if self.spent:
            raise BudgetSpent
        record = self.problem.train(self.seed, arch)
        self.records[arch.key] = record
        self.train_s += record["bench_train_s"]
        best = max(self.best_curve[-1] if self.best_curve else -math.inf, float(record["fitness"]))
        self.best_curve.append(best)
        if record["status"] == "ok":
            points = [*self._front, (float(record["accuracy"]), float(record["n_params"]))]
            self._front = [points[i] for i in non_dominated(points, (1.0, -1.0))]
        self.hv_curve.append(hypervolume(self._front, self.problem.max_params))
        if count:
            self.distinct_by_ask.append(len(self.records))
        return record


# -- the contenders ---------------------------------------------------------------------------
def run_ga(problem: Problem, budget: Budget, seed: int, multiobjective: bool, code: str | None = None) -> None:
    ga_config = problem.config.ga.model_copy(update={"generations": 100_000})
    layout = problem.layout
    if code is not None:  # the same networks, the genome's fields read as another code
        encoding = problem.config.encoding.model_copy(update={"code": code})
        layout = GenomeLayout.from_config(encoding, problem.config.data.inputs, problem.config.data.outputs)
    if multiobjective:
        doc = ga_config.model_dump(mode="json")
        doc["selection"] = {"kind": "nsga2"}
        ga_config = type(ga_config).model_validate(doc)
    ga = GeneticAlgorithm(layout, ga_config, seed=seed)
    while not budget.spent:
        batch = ga.ask()
        # as the runner counts: every bred member (elites are copies, not requests) whose network
        # needs no new training is a cache hit
        requested = sum(m.origin != "elite" for m in batch.members)
        budget.asked += requested
        budget.cache_hits += requested - len(batch.pending_keys)
        fitness, accuracy = {}, {}
        try:
            for key, arch in batch.pending().items():
                record = budget.evaluate(arch, count=False)
                fitness[key], accuracy[key] = float(record["fitness"]), float(record["accuracy"])
        except BudgetSpent:
            return
        ga.tell(fitness, accuracy)


def optuna_architecture(trial: Any, layout: GenomeLayout) -> Architecture:
    inputs = tuple(name for name in layout.inputs if trial.suggest_categorical(f"use_{name}", [True, False]))
    hidden: list[int] = []
    activations: list[str] = []
    hidden_choices = list(layout.hidden_activations)
    for i, high in enumerate(layout.hidden_max):
        if high == 0 or (i > 0 and not hidden):
            break
        size = trial.suggest_int(f"hidden{i + 1}", 0, high)
        if size == 0:
            break
        hidden.append(size)
        activations.append(trial.suggest_categorical(f"activation{i + 1}", hidden_choices) if len(hidden_choices) > 1
                           else hidden_choices[0])
    output_choices = list(layout.output_activations)
    output = (trial.suggest_categorical("output_activation", output_choices) if len(output_choices) > 1
              else output_choices[0])
    arch = Architecture(inputs or layout.inputs, layout.outputs, hidden, activations, output)
    # the same network as the genome would give (a check that the two search spaces agree)
    assert problem_key(layout, arch) == arch.key
    return arch


def problem_key(layout: GenomeLayout, arch: Architecture) -> str:
    return layout.decode(layout.encode(arch)).key


def run_optuna(problem: Problem, budget: Budget, seed: int, sampler_kind: str) -> None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    if sampler_kind == "tpe":
        study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=seed))
    else:
        population = problem.config.ga.population
        study = optuna.create_study(
            directions=["maximize", "minimize"],
            sampler=optuna.samplers.NSGAIISampler(seed=seed, population_size=population),
        )
    max_trials = 50 * budget.budget  # a sampler that only repeats itself ends here
    for _ in range(max_trials):
        if budget.spent:
            return
        trial = study.ask()
        arch = optuna_architecture(trial, problem.layout)
        record = budget.evaluate(arch)
        if sampler_kind == "tpe":
            study.tell(trial, float(record["fitness"]))
        else:
            study.tell(trial, [float(record["accuracy"]), float(record["n_params"])])


def run_random(problem: Problem, budget: Budget, seed: int) -> None:
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(99,)))
    for _ in range(50 * budget.budget):
        if budget.spent:
            return
        budget.evaluate(problem.layout.decode(problem.layout.random(rng)))


def run_one(problem: Problem, method: str, seed: int, budget_n: int) -> dict[str, Any]:
    budget = Budget(problem, seed, budget_n)
    started = time.perf_counter()
    clock_before = problem.train_clock_s
    if method in ("ga", "nsga2"):
        run_ga(problem, budget, seed, multiobjective=method == "nsga2")
    elif method == "ga_gray":
        run_ga(problem, budget, seed, multiobjective=False, code="gray")
    elif method in ("tpe", "optuna_nsga2"):
        run_optuna(problem, budget, seed, "tpe" if method == "tpe" else "nsga2")
    elif method == "random":
        run_random(problem, budget, seed)
    else:
        raise SystemExit(f"search_peers: unknown method {method!r}; allowed: {', '.join(METHODS)}")
    elapsed = time.perf_counter() - started
    train_s = sum(problem.trained[(seed, k)]["bench_train_s"] for k in budget.records)
    search_s = max(elapsed - (problem.train_clock_s - clock_before), 0.0)
    best = max(budget.records.values(), key=lambda r: (float(r["fitness"]), r["key"]))
    return {
        "method": method,
        "seed": seed,
        "trainings": len(budget.records),
        "asked": budget.asked,
        "cache_hits": budget.cache_hits,
        "best_fitness": budget.best_curve[-1],
        "best_key": best["key"],
        "best_n_params": best["n_params"],
        "hypervolume": budget.hv_curve[-1],
        "best_curve": budget.best_curve,
        "hv_curve": budget.hv_curve,
        "distinct_by_ask": budget.distinct_by_ask,
        "search_s": search_s,
        "train_s": train_s,
        "time_s": search_s + train_s,
        "front": sorted(
            [(float(r["accuracy"]), int(r["n_params"]), r["key"]) for r in budget.records.values() if r["status"] == "ok"],
            key=lambda t: t[1],
        ),
    }


# -- report -----------------------------------------------------------------------------------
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
            lines.append(f"| {LABELS[m]} | {statistics.median(shares):.0%} | {statistics.median(region):.0%} | "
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
        lines.append(f"| {LABELS[a]} vs {LABELS[b]} | {measure.replace('_', ' ')} | {span} | "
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
            values = [float(r[name]) for r in rs]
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
        })
    return rows


def markdown_table(rows: list[dict[str, Any]], budget: int) -> str:
    lines = [
        f"| contender | seeds | best Eq. 4.14 fitness at {budget} trainings, median [min, max] | "
        "front hypervolume, median [min, max] | cache hits, median | networks asked, median | "
        "time per search [s], median (search part) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        f, h, c, a, t, s = (r[k] for k in ("best_fitness", "hypervolume", "cache_hits", "asked", "time_s", "search_s"))
        lines.append(
            f"| {LABELS[r['method']]} | {r['n_seeds']} | {f[0]:.4f} [{f[1]:.4f}, {f[2]:.4f}] | "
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
            (line,) = ax.plot(x, med, label=f"{LABELS[m]} (median of {len(rs)})")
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
    fig.suptitle("quickstart search space: median and range over seeds")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=150, help="trainings per contender and seed")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 1..N")
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--methods", nargs="+", default=None, choices=METHODS, help="default: all")
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "quickstart.yaml")
    parser.add_argument("--json", type=Path, default=ROOT / "bench" / "out" / "search_peers.json")
    parser.add_argument("--plot", type=Path, default=None, help="write the figure here (PNG)")
    parser.add_argument("--from-json", type=Path, nargs="+", default=None,
                        help="only report the results of these files (of the same budget; seeds are merged)")
    parser.add_argument("--analyse", type=Path, nargs="+", default=None,
                        help="training caches (--train-cache files) to analyse where each contender searched")
    parser.add_argument("--noise", type=float, nargs="+", default=[0.005],
                        help="with --analyse: the Eq. 4.14 band(s) below each seed's best to count networks in")
    parser.add_argument("--train-cache", type=Path, default=None,
                        help="JSON file of trained networks (seed, key) -> record, read and extended: training is "
                             "deterministic, so a rerun trains only networks not trained before")
    args = parser.parse_args()

    if args.from_json is not None:
        results, budgets, methods = [], set(), []
        for path in args.from_json:
            saved = json.loads(path.read_text())
            results += saved["results"]
            budgets.add(saved["budget"])
            methods += [m for m in saved["methods"] if m not in methods and (not args.methods or m in args.methods)]
        if len(budgets) != 1:
            raise SystemExit(f"search_peers: the files have different budgets: {sorted(budgets)}")
        (budget_n,) = budgets
        complete = sorted({r["seed"] for r in results
                           if all(any(o["seed"] == r["seed"] and o["method"] == m for o in results) for m in methods)})
        dropped = sorted({r["seed"] for r in results} - set(complete))
        if dropped:
            print(f"left out seeds {dropped}: not every contender finished them", flush=True)
        results = [r for r in results if r["seed"] in complete]
        print(f"seeds {complete}", flush=True)
    else:
        problem = load_problem(args.config)
        if args.train_cache is not None and args.train_cache.is_file():
            for entry in json.loads(args.train_cache.read_text()):
                problem.trained[(int(entry["bench_seed"]), entry["key"])] = entry
            print(f"{len(problem.trained)} trained networks from {args.train_cache}", flush=True)
        budget_n, methods = args.budget, list(args.methods or METHODS)
        results = []
        seeds = range(args.first_seed, args.first_seed + args.seeds)
        started = time.perf_counter()
        for seed in seeds:
            for method in methods:
                result = run_one(problem, method, seed, budget_n)
                results.append(result)
                print(
                    f"seed {seed} {method:13} best {result['best_fitness']:.4f} hv {result['hypervolume']:.4f} "
                    f"trainings {result['trainings']} asked {result['asked']} hits {result['cache_hits']} "
                    f"time {result['time_s']:.1f} s (search {result['search_s']:.1f} s)",
                    flush=True,
                )
                if args.train_cache is not None:
                    entries = [{**r, "bench_seed": s} for (s, _k), r in problem.trained.items()]
                    tmp = args.train_cache.with_suffix(".tmp")
                    tmp.write_text(json.dumps(entries))
                    tmp.replace(args.train_cache)
                args.json.parent.mkdir(parents=True, exist_ok=True)
                args.json.write_text(json.dumps({
                    "budget": budget_n, "methods": methods, "config": str(args.config),
                    "max_params": problem.max_params, "wall_s": time.perf_counter() - started,
                    "results": results,
                }))
    rows = summarise(results, methods)
    print(markdown_table(rows, budget_n))
    pairs_md, pairs = paired_table(results)
    print(pairs_md)
    if args.analyse:
        print(analyse(results, methods, args.analyse))
        config = load_config(args.config, RunConfig)
        layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
        for tol in args.noise:
            print(noise_band(args.analyse, layout, budget_n, tol))
        print(training_noise(args.analyse))
    by = {r["method"]: r for r in rows}
    ratios = {}
    if "ga" in by and "tpe" in by:
        ratios["ga_minus_tpe_best"] = by["ga"]["best_fitness"][0] - by["tpe"]["best_fitness"][0]
    if "ga" in by and "random" in by:
        ratios["ga_minus_random_best"] = by["ga"]["best_fitness"][0] - by["random"]["best_fitness"][0]
    if "nsga2" in by and "optuna_nsga2" in by:
        ratios["nsga2_over_optuna_nsga2_hv"] = by["nsga2"]["hypervolume"][0] / by["optuna_nsga2"]["hypervolume"][0]
    ratios["paired"] = [{k: v for k, v in row.items() if k != "per_seed"} for row in pairs]
    print(json.dumps({"bench": "search_peers", "budget": budget_n, "medians": {
        r["method"]: {"best_fitness": r["best_fitness"][0], "hypervolume": r["hypervolume"][0],
                      "cache_hits": r["cache_hits"][0], "time_s": r["time_s"][0]} for r in rows}, **ratios}))
    if args.plot is not None:
        plot(results, methods, args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
