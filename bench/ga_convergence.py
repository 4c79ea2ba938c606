"""How often, and how fast, the GA finds a known optimum (synthetic fitness; no training).

    python bench/ga_convergence.py [--seeds 100] [--generations 30 50]

For each target architecture, encoding code (binary as in thesis Table 4.2, or Gray) and
generation budget, it reports the fraction of seeds that reach the optimum, the median number
of generations needed, the mean number of distinct networks evaluated, and the time per run.
Settings: the thesis' (population 20, tournament of 3, one-point crossover 0.8, bit flip 0.05,
elitism 1, 10 % immigrants), search space of the first thesis run (3 inputs, 16 and 8 nodes).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ga_nas.config.ga import GaConfig  # noqa: E402
from ga_nas.encoding import Architecture, GenomeLayout  # noqa: E402
from ga_nas.evolution import GeneticAlgorithm, evolve  # noqa: E402

INPUTS = ("Fy", "Mz", "Fz")
OUTPUTS = ("alpha", "mu")
TARGETS = {
    "3-10(tanh)-2(linear)": Architecture(INPUTS, OUTPUTS, [10], ["tanh"], "linear"),
    "2-12(tanh)-3(logistic)-2(linear)": Architecture(("Fy", "Fz"), OUTPUTS, [12, 3], ["tanh", "logistic"]),
    "3-9(tanh)-5(tanh)-2(linear)": Architecture(INPUTS, OUTPUTS, [9, 5], ["tanh", "tanh"]),
}


def peaked_at(target: Architecture):
    def padded(values, fill):
        return [*values, *[fill] * (2 - len(values))]

    th, ta = padded(target.hidden, 0), padded(target.activations, None)

    def fitness(arch: Architecture, seed: int) -> float:
        h = padded(arch.hidden, 0)
        d = len(set(arch.inputs) ^ set(target.inputs)) + abs(h[0] - th[0]) / 4 + abs(h[1] - th[1]) / 2
        d += sum(a != b for a, b in zip(padded(arch.activations, None), ta, strict=True))
        d += arch.output_activation != target.output_activation
        return 1.0 / (1.0 + d)

    return fitness


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--generations", type=int, nargs="+", default=[30, 50])
    args = parser.parse_args()
    print(f"{'target':36} {'code':6} {'gens':>4} {'found':>6} {'median gen':>10} {'evals':>6} {'ms/run':>7}")
    for name, target in TARGETS.items():
        fitness = peaked_at(target)
        for code in ("binary", "gray"):
            layout = GenomeLayout(INPUTS, OUTPUTS, hidden=[(0, 16), (0, 8)], code=code)
            for generations in args.generations:
                config = GaConfig.model_validate({"generations": generations, "stop": {"fitness_goal": 1.0}})
                found, needed, evals = 0, [], []
                start = time.perf_counter()
                for seed in range(args.seeds):
                    result = evolve(GeneticAlgorithm(layout, config, seed), fitness)
                    found += result.best.fitness == 1.0
                    needed.append(len(result.history))
                    evals.append(result.n_evaluations)
                ms = (time.perf_counter() - start) / args.seeds * 1e3
                print(
                    f"{name:36} {code:6} {generations:4d} {found / args.seeds:6.0%} "
                    f"{statistics.median(needed):10.0f} {statistics.mean(evals):6.0f} {ms:7.1f}"
                )


if __name__ == "__main__":
    main()
