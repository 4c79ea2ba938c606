"""The search strategies side by side: ga-nas GA, NSGA-II; Optuna TPE, NSGA-II, TPE + pruners; DEHB; random.

    python bench/search_peers.py [--budget 150] [--seeds 5] [--methods ga nsga2 tpe optuna_nsga2 random] \
        [--json bench/out/search_peers.json] [--plot docs/search_peers.png]
    python bench/search_peers.py --budget-epochs N [--epoch-fraction 1/3] \
        --methods tpe_hyperband tpe_sh dehb random_sh random [--min-epochs 25 --eta 3 --bracket 27]
    python bench/search_peers.py --from-json bench/out/*.json --plot docs/search_peers.png

The problem is a run config's (default ``configs/quickstart.yaml``: 3 candidate inputs, up to 16
and 8 hidden nodes, logistic/tanh hidden activations, linear output, Levenberg-Marquardt 200
epochs x 2 restarts, Eq. 4.14). A budget is counted in trainings (``--budget``: a network is
trained the first time a contender asks for it; asking again is a cache hit, free, counted) or in
epochs (``--budget-epochs``: every training is charged the epochs of all its restarts,
``epochs_spent``; :mod:`search_budget` says how it is enforced), or both. Each network is trained
with ``evaluation_seed(seed, key)``, so within a seed every contender sees the same landscape and
only the search strategy differs; trainings are shared between a seed's contenders, keyed by the
chain of epoch caps they went through (a training continued 25 -> 75 -> 200 is not a straight one).

Contenders (all in this process, one thread, one after the other, interleaved by seed):

- ``ga``: ga-nas's GA with the config's settings (quickstart: population 16, tournament 3,
  one-point crossover 0.8, bit flip 0.05, elitism 1, 10 % immigrants), selection on Eq. 4.14;
- ``ga_gray``: the same with ``encoding.code: gray`` (the same networks and codes per network,
  each field read as a reflected Gray code, so a one-bit flip steps to the next node count);
- ``nsga2``: the same with ``ga.selection: {kind: nsga2}`` on (accuracy, n_params);
- ``tpe``: Optuna's ``TPESampler`` maximising Eq. 4.14;
- ``optuna_nsga2``: Optuna's ``NSGAIISampler`` (population 16) on (accuracy max, n_params min);
- ``random``: random genomes (uniform bits, as the GA's generation 0);
- ``tpe_hyperband``, ``tpe_sh``: ``TPESampler`` with ``HyperbandPruner(min_resource=--min-epochs,
  max_resource=training.epochs, reduction_factor=--eta)`` or ``SuccessiveHalvingPruner(min_resource,
  reduction_factor)``; a trial is trained rung by rung (25, 75, 200 epochs, each continued from
  the previous rung's weights) and reports the Eq. 4.14 fitness ga-nas's trainer gives at that rung;
- ``dehb``: DEHB (``dehb`` 0.1.2) with epochs as its fidelity (min --min-epochs, max training.epochs,
  eta --eta), minimising 1 - Eq. 4.14;
- ``random_sh``: random genomes in synchronous successive-halving brackets (--bracket new networks
  at the first rung, the best ceil(n / eta) continue from their weights to the next rung, ...);
- ``ga_sh``: ga-nas's GA with its multi-fidelity policy (a hook: :func:`search_budget.run_ga_sh`).

The Optuna and DEHB search space is the genome's, as parameters: one boolean per input (none
selected = all, as in the genome), ``hidden1`` 0..16, ``hidden2`` 0..8 (read only when
``hidden1`` > 0), an activation per present layer.

Measured per contender and seed: its answer is its best full-fidelity network (one trained only
to a lower rung does not count); the best full-fidelity Eq. 4.14 after every training and against
the epochs spent, the hypervolume of the accuracy-parameters front of its full-fidelity networks
(:func:`ga_nas.storage.pareto.hypervolume`, reference accuracy 0 and the largest network of the
space), the cache hits, and the time. A training's measured time is charged to every contender
that asks for it: ``time_s`` = the contender's own search time + the training time of its
trainings. Fitness figures are deterministic; times depend on the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from ga_nas.config import load_config  # noqa: E402
from ga_nas.config.run import RunConfig  # noqa: E402
from ga_nas.encoding import GenomeLayout  # noqa: E402
from ga_nas.errors import ConfigError  # noqa: E402
from ga_nas.evolution import GeneticAlgorithm  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from search_budget import (  # noqa: E402,F401  (re-exported)
    Budget,
    BudgetSpent,
    Fidelity,
    Problem,
    load_problem,
    optuna_architecture,
    problem_key,
)
from search_report import (  # noqa: E402,F401  (re-exported)
    LABELS,
    analyse,
    compute_table,
    genome_shares,
    markdown_table,
    noise_band,
    paired,
    paired_table,
    plot,
    plot_epochs,
    sign_test_p,
    summarise,
    tpe_epochs,
    training_noise,
)

ROOT = Path(__file__).resolve().parents[1]
BUDGETS = ROOT / "bench" / "results" / "epoch_budgets.json"  # the measured epoch budget per problem
METHODS = ("ga", "ga_gray", "nsga2", "tpe", "optuna_nsga2", "random", "tpe_hyperband", "tpe_sh", "dehb", "random_sh",
           "ga_sh")
#: the contenders that train at several fidelities (their budget is in epochs)
MULTI_FIDELITY = ("tpe_hyperband", "tpe_sh", "dehb", "random_sh", "ga_sh")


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
    max_trials = 50 * (budget.budget or budget.budget_epochs)  # a sampler that only repeats itself ends here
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
    for _ in range(50 * (budget.budget or budget.budget_epochs)):
        if budget.spent:
            return
        budget.evaluate(problem.layout.decode(problem.layout.random(rng)))


def run_one(problem: Problem, method: str, seed: int, budget_n: int | None = None, *,
            budget_epochs: int | None = None, fidelity: Fidelity | None = None) -> dict[str, Any]:
    """One contender on one seed, against ``budget_n`` trainings and / or ``budget_epochs`` epochs."""
    budget = Budget(problem, seed, budget_n, budget_epochs)
    started = time.perf_counter()
    clock_before = problem.train_clock_s
    contender(method)(problem, budget, seed, fidelity or Fidelity())
    elapsed = time.perf_counter() - started
    search_s = max(elapsed - (problem.train_clock_s - clock_before), 0.0)
    full = budget.full
    best = max(full.values(), key=lambda r: (float(r["fitness"]), r["key"])) if full else None
    return {
        "method": method,
        "seed": seed,
        "budget": budget_n,
        "budget_epochs": budget_epochs,
        "trainings": len(budget.records),
        "full_trainings": len(full),
        "epochs_spent": budget.epochs_spent,
        "asked": budget.asked,
        "cache_hits": budget.cache_hits,
        "best_fitness": budget.best_fitness,
        "best_key": best["key"] if best else None,
        "best_n_params": best["n_params"] if best else None,
        "hypervolume": budget.hv_curve[-1] if budget.hv_curve else 0.0,
        "best_curve": budget.best_curve,
        "hv_curve": budget.hv_curve,
        "epoch_curve": budget.epoch_curve,
        "distinct_by_ask": budget.distinct_by_ask,
        "search_s": search_s,
        "train_s": budget.train_s,
        "time_s": search_s + budget.train_s,
        "front": sorted(
            [(float(r["accuracy"]), int(r["n_params"]), r["key"]) for r in full.values() if r["status"] == "ok"],
            key=lambda t: t[1],
        ),
    }


def contender(method: str) -> Any:
    """``method``'s search, as ``f(problem, budget, seed, fidelity)``."""
    import search_budget as sb

    table = {
        "ga": lambda p, b, s, f: run_ga(p, b, s, multiobjective=False),
        "nsga2": lambda p, b, s, f: run_ga(p, b, s, multiobjective=True),
        "ga_gray": lambda p, b, s, f: run_ga(p, b, s, multiobjective=False, code="gray"),
        "tpe": lambda p, b, s, f: run_optuna(p, b, s, "tpe"),
        "optuna_nsga2": lambda p, b, s, f: run_optuna(p, b, s, "nsga2"),
        "random": lambda p, b, s, f: run_random(p, b, s),
        "tpe_hyperband": lambda p, b, s, f: sb.run_optuna_pruned(p, b, s, "hyperband", f),
        "tpe_sh": lambda p, b, s, f: sb.run_optuna_pruned(p, b, s, "successive_halving", f),
        "dehb": sb.run_dehb,
        "random_sh": sb.run_random_sh,
        "ga_sh": sb.run_ga_sh,
    }
    if method not in table:
        raise SystemExit(f"search_peers: unknown method {method!r}; allowed: {', '.join(METHODS)}")
    return table[method]


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=None,
                        help="trainings per contender and seed (default 150 when no --budget-epochs and no "
                             "multi-fidelity contender)")
    parser.add_argument("--budget-epochs", type=int, default=None,
                        help="epochs per contender and seed (every training charged its epochs_spent); default for "
                             "the multi-fidelity contenders: the problem's entry in bench/results/epoch_budgets.json")
    parser.add_argument("--epoch-fraction", type=Fraction, default=Fraction(1),
                        help="run at this share of the epoch budget (e.g. 1/3); the results are named method@1/3")
    parser.add_argument("--min-epochs", type=int, default=25, help="the first rung (multi-fidelity contenders)")
    parser.add_argument("--eta", type=int, default=3, help="the reduction factor (multi-fidelity contenders)")
    parser.add_argument("--bracket", type=int, default=27, help="random_sh: new networks per bracket")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 1..N")
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--methods", nargs="+", default=None, help=f"of {', '.join(METHODS)}; default: the first six")
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "quickstart.yaml")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a value of --config, as ga-nas run --set (repeatable), e.g. ga.population=10")
    parser.add_argument("--json", type=Path, default=ROOT / "bench" / "out" / "search_peers.json")
    parser.add_argument("--plot", type=Path, default=None, help="write the figure here (PNG)")
    parser.add_argument("--from-json", nargs="+", default=None,
                        help="only report the results of these files (seeds and budgets are merged); "
                             "FILE:m1,m2 takes only those contenders of FILE")
    parser.add_argument("--keep-incomplete", action="store_true",
                        help="with --from-json: keep the seeds not every contender finished")
    parser.add_argument("--analyse", type=Path, nargs="+", default=None,
                        help="training caches (--train-cache files) to analyse where each contender searched")
    parser.add_argument("--noise", type=float, nargs="+", default=[0.005],
                        help="with --analyse: the Eq. 4.14 band(s) below each seed's best to count networks in")
    parser.add_argument("--train-cache", type=Path, default=None,
                        help="JSON file of trainings (seed, key, chain of epoch caps) -> record, read and extended: "
                             "training is deterministic, so a rerun trains only what was not trained before")
    args = parser.parse_args(argv)
    unknown = [m for m in args.methods or () if m not in METHODS]
    if unknown:
        parser.error(f"unknown methods {unknown}; allowed: {', '.join(METHODS)}")
    return args


def epoch_budget(args: argparse.Namespace, methods: list[str]) -> tuple[int | None, int | None]:
    """The budgets in trainings and in epochs (the latter times ``--epoch-fraction``) of this run."""
    trainings, epochs = args.budget, args.budget_epochs
    if epochs is None and (args.epoch_fraction != 1 or any(m in MULTI_FIDELITY for m in methods)):
        table = json.loads(BUDGETS.read_text()) if BUDGETS.is_file() else {}
        entry = table.get(args.config.stem)
        if entry is None:
            raise SystemExit(f"search_peers: no epoch budget for {args.config.stem} in {BUDGETS}: give --budget-epochs "
                             "(measure it: --methods tpe --budget 150 prints the epochs TPE spends)")
        epochs = int(entry["epochs"])
    if trainings is None and epochs is None:
        trainings = 150
    if epochs is not None:
        epochs = round(epochs * args.epoch_fraction)
    return trainings, epochs


def run_all(args: argparse.Namespace) -> tuple[list[dict[str, Any]], list[str]]:
    try:
        problem = load_problem(args.config, args.overrides)
    except ConfigError as exc:  # a bad --config or --set: its one-line message, exit 2
        print(f"search_peers: error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    if args.train_cache is not None and args.train_cache.is_file():
        print(f"{problem.load_cache(args.train_cache)} trainings from {args.train_cache}", flush=True)
    methods = list(args.methods or METHODS[:6])
    trainings, epochs = epoch_budget(args, methods)
    suffix = "" if args.epoch_fraction == 1 else f"@{args.epoch_fraction}"
    fidelity = Fidelity(args.min_epochs, args.eta, args.bracket)
    print(f"budget: {trainings} trainings, {epochs} epochs per contender and seed", flush=True)
    results: list[dict[str, Any]] = []
    started = time.perf_counter()
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        for method in methods:
            result = run_one(problem, method, seed, trainings, budget_epochs=epochs, fidelity=fidelity)
            result["method"] += suffix
            results.append(result)
            print(f"seed {seed} {result['method']:13} best {result['best_fitness']:.4f} hv {result['hypervolume']:.4f} "
                  f"trainings {result['trainings']} (full {result['full_trainings']}) epochs {result['epochs_spent']} "
                  f"asked {result['asked']} hits {result['cache_hits']} "
                  f"time {result['time_s']:.1f} s (search {result['search_s']:.1f} s)", flush=True)
            if args.train_cache is not None:
                problem.save_cache(args.train_cache)
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps({
                "budget": trainings, "budget_epochs": epochs, "epoch_fraction": str(args.epoch_fraction),
                "fidelity": {"min_epochs": fidelity.min_epochs, "eta": fidelity.eta, "bracket": fidelity.bracket},
                "methods": [m + suffix for m in methods], "config": str(args.config), "set": args.overrides,
                "max_params": problem.max_params, "wall_s": time.perf_counter() - started, "results": results,
            }))
    return results, [m + suffix for m in methods]


def from_json(paths: list[str] | list[Path], only: list[str] | None, keep_incomplete: bool = False,
              ) -> tuple[list[dict[str, Any]], list[str]]:
    """The results of saved runs; a seed is kept only where every contender finished it (unless
    ``keep_incomplete``: then each contender's table row has its own seeds, each pair the seeds both have)."""
    results, methods = [], []
    for spec in paths:
        path, _, picked = str(spec).partition(":")
        saved = json.loads(Path(path).read_text())
        taken = [m for m in saved["methods"] if not picked or m in picked.split(",")]
        for r in saved["results"]:
            r.setdefault("budget", saved["budget"])
            r.setdefault("budget_epochs", saved.get("budget_epochs"))
        results += [r for r in saved["results"] if r["method"] in taken]
        methods += [m for m in taken if m not in methods and (not only or m.split("@")[0] in only)]
    results = [r for r in results if r["method"] in methods]
    complete = sorted({r["seed"] for r in results
                       if all(any(o["seed"] == r["seed"] and o["method"] == m for o in results) for m in methods)})
    dropped = sorted({r["seed"] for r in results} - set(complete))
    if keep_incomplete:
        for m in methods:
            print(f"{m}: seeds {sorted(r['seed'] for r in results if r['method'] == m)}", flush=True)
        return results, methods
    if dropped:
        print(f"left out seeds {dropped}: not every contender finished them", flush=True)
    print(f"seeds {complete}", flush=True)
    return [r for r in results if r["seed"] in complete], methods


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    results, methods = (from_json(args.from_json, args.methods, args.keep_incomplete) if args.from_json
                        else run_all(args))
    rows = summarise(results, methods)
    budgets = sorted({r["budget"] for r in results if r.get("budget")})
    print(markdown_table(rows, budgets))
    print(compute_table(results, methods))
    print(tpe_epochs(results))
    pairs_md, pairs = paired_table(results)
    print(pairs_md)
    if args.analyse:
        print(analyse(results, methods, args.analyse))
        config = load_config(args.config, RunConfig)
        layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
        for tol in args.noise:
            print(noise_band(args.analyse, layout, budgets[0] if budgets else 150, tol))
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
    print(json.dumps({"bench": "search_peers", "budget": budgets, "medians": {
        r["method"]: {"best_fitness": r["best_fitness"][0], "hypervolume": r["hypervolume"][0],
                      "epochs_spent": r["epochs_spent"][0], "cache_hits": r["cache_hits"][0],
                      "time_s": r["time_s"][0]} for r in rows}, **ratios}))
    if args.plot is not None:
        plot([r for r in results if r.get("budget")], methods, args.plot)  # x: trainings, for budgets in trainings
        curves = args.plot.with_name(args.plot.stem + "_epochs" + args.plot.suffix)
        plot_epochs(results, methods, curves)
        print(f"wrote {args.plot} and {curves}")


if __name__ == "__main__":
    main()
