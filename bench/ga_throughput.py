"""GA throughput: evaluations per second with 1 and 2 worker processes, and the cache hit rate.

Runs the same search (same config, same seed, hence the same networks trained) with
``runner.workers`` = 1 and = 2, side by side in one process, and prints the evaluations per
second of each, their ratio (target: 2 workers >= 1.7 x 1 worker on a 2-core machine), and the
share of members whose fitness came from the cache. ``--thesis-run2`` also times the whole
``configs/thesis_run2.yaml`` search (target: under 15 minutes here). Ends with one JSON line.

    python bench/ga_throughput.py [--config configs/quickstart.yaml] [--generations N] [--thesis-run2]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_once(config_path: Path, overrides: list[str], run_dir: Path) -> dict:
    from ga_nas.config import load_config
    from ga_nas.config.run import RunConfig
    from ga_nas.runner import start_run

    config = load_config(config_path, RunConfig, overrides)
    start = time.perf_counter()
    summary = start_run(config, run_dir, config_path=config_path, handle_signals=False)
    wall = time.perf_counter() - start
    with open(run_dir / "history.csv") as fh:
        rows = list(csv.DictReader(fh))
    requested = sum(int(r["n_requested"]) for r in rows)
    new = sum(int(r["n_new_keys"]) for r in rows)
    return {
        "wall_s": wall,
        "evaluations": summary.evaluations,
        "evaluations_per_s": summary.evaluations / wall,
        "requested": requested,
        "cache_hit_rate": (requested - new) / requested if requested else 0.0,
        "best": summary.best["key"] if summary.best else None,
        "best_fitness": summary.best["fitness"] if summary.best else None,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=ROOT / "configs" / "quickstart.yaml")
    parser.add_argument("--generations", type=int, default=None)
    parser.add_argument("--thesis-run2", action="store_true", help="also time configs/thesis_run2.yaml (long)")
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} CPU(s); config {args.config}")
    base = [f"ga.generations={args.generations}"] if args.generations else []
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            res = run_once(args.config, [*base, f"runner.workers={workers}", "runner.backend=loky"], Path(tmp) / f"w{workers}")
            results[workers] = res
            print(f"{workers} worker(s): {res['evaluations']} evaluations in {res['wall_s']:.1f} s = "
                  f"{res['evaluations_per_s']:.2f} evaluations/s; cache hit rate {res['cache_hit_rate']:.0%}")
        assert results[1]["best"] == results[2]["best"], "1 and 2 workers found different winners"
        ratio = results[2]["evaluations_per_s"] / results[1]["evaluations_per_s"]
        print(f"2 workers / 1 worker: {ratio:.2f}x (target >= 1.7x)")
        out = {"bench": "ga_throughput", "config": str(args.config), "cpus": os.cpu_count(),
               "one_worker": results[1], "two_workers": results[2], "speedup_2_over_1": ratio}
        if args.thesis_run2:
            res = run_once(ROOT / "configs" / "thesis_run2.yaml", [], Path(tmp) / "thesis_run2")
            print(f"thesis_run2: {res['evaluations']} evaluations in {res['wall_s'] / 60:.1f} min "
                  f"(target < 15 min); cache hit rate {res['cache_hit_rate']:.0%}; best {res['best']}")
            out["thesis_run2"] = res
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
