"""Pasterkamp (1997) Sec. 4.3.3 on the thesis's terms: the inverse mapping (Fy, Mz) -> mu of the
TVD3 tyre at 4000 N, mu in (0, 1.2], 100 random training points, a regular 20 x 12 test grid, no
validation set (configs/datasets/thesis_inverse_mapping.yaml). Test error std over seeds for the
thesis's 2-5-2-1 sigmoid network (30 parameters) and for single-hidden-layer networks of 29
parameters, with 1 and with 5 Levenberg-Marquardt restarts (1000 epochs, no early stopping).

Each restart ``j`` of seed ``s`` is trained on its own from the initial weights the trainer gives
restart ``j`` of seed ``s`` (``train_from``; a restart's arithmetic is the same alone or in a
batch), and the 5-restart result is the restart the trainer keeps: the lowest training MSE among
the restarts that did not diverge. So ``restarts = 1`` is restart 0 and both figures come from
the same 5 x seeds trainings, exactly as ``LMTrainer(LMConfig(restarts=1 | 5))`` would give them.

    nice -n 5 python bench/inverse_mapping.py [--seeds 10] [--network NAME ...]

Prints a table and one JSON line per network. One torch thread; the figures are accuracies.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

import torch

SPEC = Path(__file__).resolve().parents[1] / "configs" / "datasets" / "thesis_inverse_mapping.yaml"
THESIS_TEST_STD = 0.0138
RESTARTS = 5

NETWORKS = {  # name -> (hidden sizes, hidden activations); output linear
    "2-5-2-1-logistic": ((5, 2), ("logistic", "logistic")),
    "2-7-1-logistic": ((7,), ("logistic",)),
    "2-7-1-tanh": ((7,), ("tanh",)),
}


def main() -> None:
    from ga_nas.config.training import LMConfig
    from ga_nas.datasets.make import load_dataset_spec, make_dataset
    from ga_nas.encoding import Architecture
    from ga_nas.models.layout import ParameterLayout
    from ga_nas.training import LMTrainer, TrainingData
    from ga_nas.training.init import initial_parameters_batch

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--epochs", type=int, default=1000)
    parser.add_argument("--network", nargs="+", choices=list(NETWORKS), default=list(NETWORKS))
    args = parser.parse_args()
    torch.set_num_threads(1)

    frame, _ = make_dataset(load_dataset_spec(SPEC), spec_path=SPEC)
    data = TrainingData.from_frame(frame, ["Fy", "Mz"], ["mu"])
    print(f"data: {data.train.n} train, {data.val.n} val, {data.test.n} test rows; "
          f"mu {frame['mu'].min():.4f} .. {frame['mu'].max():.4f}", flush=True)
    config = LMConfig(restarts=1, epochs=args.epochs)
    trainer = LMTrainer(config)
    for name in args.network:
        hidden, acts = NETWORKS[name]
        arch = Architecture(("Fy", "Mz"), ("mu",), hidden, acts, "linear")
        layout = ParameterLayout.of(arch)
        t0 = time.perf_counter()
        per_seed = []
        for seed in range(args.seeds):
            theta = initial_parameters_batch(layout, config.init, seed, RESTARTS)
            runs = []
            for j in range(RESTARTS):
                r = trainer.train_from(arch, data, theta[j : j + 1], seed=seed, restart_ids=[j])
                runs.append({"restart": j, "status": r.restarts[0].status, "train_mse": r.restarts[0].train_mse,
                             "test_std": r.errors["test"].error_std["mu"],
                             "train_std": r.errors["train"].error_std["mu"]})
            ok = [x for x in runs if x["status"] == "ok"] or runs
            best = min(ok, key=lambda x: (x["train_mse"] if math.isfinite(x["train_mse"]) else math.inf, x["restart"]))
            per_seed.append({"seed": seed, "restarts": runs, "best_of_5": best["restart"]})
        wall = time.perf_counter() - t0
        row = {"network": name, "n_params": arch.n_params, "seeds": args.seeds, "time_s": round(wall, 1)}
        for k, pick in ((1, lambda s: s["restarts"][0]), (RESTARTS, lambda s: s["restarts"][s["best_of_5"]])):
            test = [pick(s)["test_std"] for s in per_seed]
            train = [pick(s)["train_std"] for s in per_seed]
            row[f"restarts_{k}"] = {
                "test_std": test, "train_std": train, "test_std_median": statistics.median(test),
                "test_std_mean": statistics.fmean(test), "test_std_min": min(test), "test_std_max": max(test),
                "n_at_or_below_thesis": sum(v <= THESIS_TEST_STD for v in test),
                "train_std_median": statistics.median(train),
            }
            s = row[f"restarts_{k}"]
            print(f"{name:18s} {arch.n_params:3d} params, {k} restart(s): test std median {s['test_std_median']:.4f} "
                  f"mean {s['test_std_mean']:.4f} min {s['test_std_min']:.4f} max {s['test_std_max']:.4f}, "
                  f"{s['n_at_or_below_thesis']}/{args.seeds} <= {THESIS_TEST_STD}; train std median "
                  f"{s['train_std_median']:.4f}", flush=True)
        row["per_seed"] = per_seed
        print(json.dumps({"bench": "inverse_mapping", "epochs": args.epochs, **row}), flush=True)


if __name__ == "__main__":
    main()
