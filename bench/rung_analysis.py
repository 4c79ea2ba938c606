"""How much a first rung can save and how well it ranks (docs/benchmarks.md, "Search at equal compute").

    python bench/rung_analysis.py bench/out/eq_train_quick.json [--first 25] [--full 200]

From a ``search_peers.py --train-cache`` file: over the (seed, network) pairs trained both
straight to ``--full`` epochs and to ``--first`` epochs, the Spearman correlation of the two
fitnesses; the median epochs a straight training spends; the share of first-rung trainings that
are complete (every restart stopped on its own rules before the cap); and, over the pairs
trained both straight to ``--full`` and rung by rung to it (a promoted training, continued from
each rung's weights with the optimiser's state afresh), how the continued training's fitness
differs from the straight one's (whether the rungs change what a full training reaches).
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path


def main() -> None:
    from scipy.stats import spearmanr  # the bench extra

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cache", type=Path)
    parser.add_argument("--first", type=int, default=25)
    parser.add_argument("--full", type=int, default=200)
    args = parser.parse_args()
    full, first, continued = {}, {}, {}
    for entry in json.loads(args.cache.read_text()):
        chain = tuple(entry.get("bench_chain") or (args.full,))
        slot = (entry["bench_seed"], entry["key"])
        if chain == (args.full,):
            full[slot] = entry
        elif chain == (args.first,):
            first[slot] = entry
        elif len(chain) > 1 and chain[-1] == args.full and entry.get("fidelity") == args.full:
            continued[slot] = entry  # (one chain per network here: the rungs are the same for all)
    both = [s for s in first if s in full]
    rho = spearmanr([first[s]["fitness"] for s in both], [full[s]["fitness"] for s in both]).statistic
    complete = sum(first[s].get("fidelity") == args.full for s in first) / max(len(first), 1)
    spent = statistics.median(full[s]["epochs_spent"] for s in full)
    print(f"{len(both)} networks trained both ways: Spearman {rho:.3f} between the fitness at {args.first} epochs and "
          f"at {args.full}; a straight training spends a median {spent:g} epochs; {complete:.1%} of the "
          f"{args.first}-epoch trainings are complete")
    pairs = [s for s in continued if s in full and full[s].get("fitness") is not None
             and continued[s].get("fitness") is not None]
    diffs = [continued[s]["fitness"] - full[s]["fitness"] for s in pairs]
    effect = None
    if diffs:
        effect = {"networks": len(diffs), "median": statistics.median(diffs), "mean": statistics.fmean(diffs),
                  "better": sum(d > 1e-12 for d in diffs), "equal": sum(abs(d) <= 1e-12 for d in diffs),
                  "worse": sum(d < -1e-12 for d in diffs), "min": min(diffs), "max": max(diffs)}
        print(f"{len(diffs)} networks trained to {args.full} epochs both straight and rung by rung: the continued "
              f"training's fitness minus the straight one's, median {effect['median']:+.4f} (mean {effect['mean']:+.4f}, "
              f"min {effect['min']:+.4f}, max {effect['max']:+.4f}); better / equal / worse "
              f"{effect['better']} / {effect['equal']} / {effect['worse']}")
    print(json.dumps({"bench": "rung_analysis", "networks": len(both), "spearman": rho, "median_epochs_full": spent,
                      "complete_share_first": complete, "continued_minus_straight": effect}))


if __name__ == "__main__":
    main()
