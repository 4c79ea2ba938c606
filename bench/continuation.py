"""How close a continued training is to a straight one (docs/multi_fidelity.md).

    python bench/continuation.py [--config configs/quickstart.yaml] [--networks 30] [--seed 1]

For random networks of the config's search space: a straight training capped at ``--cap``
epochs against a training paused at ``--first`` epochs and continued to ``--cap``, as successive
halving promotes (``EvaluationTask.resume``: every restart's weights, optimiser state and
stopping bookkeeping). Prints how many give the same weights bit for bit (all of them, since the
exact continuation), and the differences of the Eq. 4.14 fitness.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from ga_nas.evolution import evaluation_seed  # noqa: E402
from ga_nas.fitness.evaluate import EvaluationTask, evaluate_member  # noqa: E402


def main() -> None:
    from search_peers import ROOT, load_problem

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "quickstart.yaml")
    parser.add_argument("--networks", type=int, default=30)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--first", type=int, default=25)
    parser.add_argument("--cap", type=int, default=75)
    args = parser.parse_args()
    problem = load_problem(args.config)
    rng = np.random.default_rng(args.seed)
    same, diffs, n = 0, [], 0
    seen: set[str] = set()
    while n < args.networks:
        arch = problem.layout.decode(problem.layout.random(rng))
        if arch.key in seen:
            continue
        seen.add(arch.key)
        task = EvaluationTask(arch.key, problem.layout.encode(arch).to_str(), arch.to_dict(),
                              evaluation_seed(args.seed, arch.key), 0)
        straight = evaluate_member(EvaluationTask(**{**task.__dict__, "epochs": args.cap}), problem.context)
        first = evaluate_member(EvaluationTask(**{**task.__dict__, "epochs": args.first}), problem.context).record
        if first.resume is None:  # complete at the first cap: a continuation is not needed
            continue
        n += 1
        cont = evaluate_member(EvaluationTask(**{**task.__dict__, "epochs": args.cap, "resume": first.resume}),
                               problem.context)
        equal = bool(np.array_equal(straight.network.parameters(), cont.network.parameters()))
        same += equal
        diffs.append(cont.record.fitness - straight.record.fitness)
    d = np.asarray(diffs)
    print(f"{same} of {n} continued trainings ({args.first} -> {args.cap} epochs) equal the straight "
          f"{args.cap}-epoch training bit for bit; fitness difference (continued - straight): median {np.median(d):+.2e}, "
          f"min {d.min():+.2e}, max {d.max():+.2e}")
    print(json.dumps({"bench": "continuation", "config": str(args.config), "networks": n, "bitwise_equal": same,
                      "fitness_diff_median": float(np.median(d)), "fitness_diff_min": float(d.min()),
                      "fitness_diff_max": float(d.max())}))


if __name__ == "__main__":
    main()
