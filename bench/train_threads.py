"""``ga-nas train``: time per epoch by torch thread count (what the default of --threads rests on).

Trains the 3-30-2 tanh/linear network (inputs Fy, Mz, Fz; outputs alpha, mu_u) with
Levenberg-Marquardt for ``--epochs`` epochs on the quick-start dataset (2,000 training rows,
generated into a temporary folder), once per thread count and repeat, the thread counts
interleaved so that a change of the machine's load hits all of them alike. Each training is
a fresh ``python -m ga_nas train --threads N --json`` process; the figure is its
``time_per_epoch_s`` (training only, no start-up).

Run: ``python bench/train_threads.py [--epochs 100] [--repeats 3] [--threads 1,2]``; prints
min and median per thread count, their ratio to one thread, and one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", default=",".join(str(t) for t in sorted({1, os.cpu_count() or 1})))
    args = parser.parse_args()
    counts = [int(t) for t in args.threads.split(",")]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "quickstart.parquet"
        subprocess.run([sys.executable, "-m", "ga_nas", "dataset", "make", str(ROOT / "configs/datasets/quickstart.yaml"),
                        "--out", str(data)], check=True, env=env, capture_output=True)
        times: dict[int, list[float]] = {t: [] for t in counts}
        for _ in range(args.repeats):
            for t in counts:
                out = subprocess.run(
                    [sys.executable, "-m", "ga_nas", "train", "--data", str(data), "--inputs", "Fy,Mz,Fz",
                     "--outputs", "alpha,mu_u", "--hidden", "30", "--epochs", str(args.epochs), "--threads", str(t),
                     "--json"], check=True, env=env, capture_output=True, text=True).stdout
                doc = json.loads(out)
                times[t].append(float(doc.get("result", doc)["time_per_epoch_s"]))
    summary = {t: {"min_ms": min(v) * 1e3, "median_ms": statistics.median(v) * 1e3} for t, v in times.items()}
    base = summary[counts[0]]["median_ms"]
    print(f"3-30(tanh)-2(linear) LM, 2,000 rows, {args.epochs} epochs, {args.repeats} repeats, "
          f"{os.cpu_count()} CPU(s), load {os.getloadavg()[0]:.1f}")
    for t, s in summary.items():
        print(f"threads {t:>2}: min {s['min_ms']:8.2f} ms/epoch  median {s['median_ms']:8.2f} ms/epoch  "
              f"median / {counts[0]} thread(s): {s['median_ms'] / base:.2f}x")
    print(json.dumps({"epochs": args.epochs, "repeats": args.repeats, "cpus": os.cpu_count(),
                      "load": os.getloadavg()[0], "per_thread_count": summary}))


if __name__ == "__main__":
    main()
