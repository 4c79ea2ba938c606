"""How much a first rung can save and how well it ranks (docs/benchmarks.md, "Search at equal compute").

    python bench/rung_analysis.py bench/out/eq_train_quick.json [--first 25] [--full 200]

From a ``search_peers.py --train-cache`` file: over the (seed, network) pairs trained both
straight to ``--full`` epochs and to ``--first`` epochs, the Spearman correlation of the two
fitnesses; the median epochs a straight training spends; the share of first-rung trainings that
are complete (every restart stopped on its own rules before the cap).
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
    full, first = {}, {}
    for entry in json.loads(args.cache.read_text()):
        chain = tuple(entry.get("bench_chain") or (args.full,))
        slot = (entry["bench_seed"], entry["key"])
        if chain == (args.full,):
            full[slot] = entry
        elif chain == (args.first,):
            first[slot] = entry
    both = [s for s in first if s in full]
    rho = spearmanr([first[s]["fitness"] for s in both], [full[s]["fitness"] for s in both]).statistic
    complete = sum(first[s].get("fidelity") == args.full for s in first) / max(len(first), 1)
    spent = statistics.median(full[s]["epochs_spent"] for s in full)
    print(f"{len(both)} networks trained both ways: Spearman {rho:.3f} between the fitness at {args.first} epochs and "
          f"at {args.full}; a straight training spends a median {spent:g} epochs; {complete:.1%} of the "
          f"{args.first}-epoch trainings are complete")
    print(json.dumps({"bench": "rung_analysis", "networks": len(both), "spearman": rho, "median_epochs_full": spent,
                      "complete_share_first": complete}))


if __name__ == "__main__":
    main()
