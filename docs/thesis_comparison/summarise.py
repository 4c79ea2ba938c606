"""The numbers of docs/thesis_comparison.md, from the two run directories and the evaluation of run 2's winner.

    python docs/thesis_comparison/summarise.py runs/thesis-run1 runs/thesis-run2 \
        runs/thesis-run2/export datasets/manoeuvres_thesis.parquet [--filter 100,0.3] > summary.json

Per run: the winner, its generation, and what the last population holds (the share of members using
each input, the first hidden layer's size, a second layer, the activations). For the winner of the
second run on the test set (and the training set, Fig. 5.18): the mean absolute errors of alpha, mu_u
and mu per manoeuvre and by bins of the true |mu_u| (unfiltered and filtered mu), and the error of the
filtered mu where the filter has an estimate.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter

import numpy as np

from ga_nas.datasets.io import read_dataset
from ga_nas.estimator.accuracy import accuracy_by_utilisation, true_utilisation
from ga_nas.estimator.evaluation import load_estimator
from ga_nas.estimator.settings import FilterSettings
from ga_nas.storage.reader import read_run


def run_summary(path: str) -> dict:
    snap = read_run(path)
    cfg = snap.config
    candidates = cfg["data"]["inputs"]
    last = snap.populations[-1].to_json()["members"]  # the typed snapshot's parts as their JSON
    records = [r.to_json() for r in snap.records.values()]
    ok = [m for m in last if m.get("architecture")]
    best = max(records, key=lambda r: r.get("fitness") or -1)
    first_best = next(h["generation"] for h in snap.history if h["best_key"] == snap.history[-1]["best_key"])
    arch = best["architecture"]
    return {
        "run": path,
        "generations": len(snap.history),
        "evaluations": len(records),
        "wall_time_s": sum(h["time_s"] for h in snap.history),
        "winner": best["key"],
        "winner_fitness": best["fitness"],
        "winner_accuracy": best["accuracy"],
        "winner_nrmse_val": best.get("nrmse"),
        "winner_rmse_test": best.get("errors", {}).get("test"),
        "winner_params": best["n_params"],
        "winner_first_generation": first_best,
        "winner_inputs": arch["inputs"],
        "winner_hidden": arch["hidden"],
        "winner_activations": arch["activations"],
        "winner_output_activation": arch["output_activation"],
        "hidden1_max": cfg["encoding"]["hidden1"]["max"],
        "last_population": {
            "members": len(ok),
            "input_share": {name: sum(name in m["architecture"]["inputs"] for m in ok) / len(ok) for name in candidates},
            "hidden1": sorted(m["architecture"]["hidden"][0] if m["architecture"]["hidden"] else 0 for m in ok),
            "second_layer_share": sum(len(m["architecture"]["hidden"]) > 1 for m in ok) / len(ok),
            "hidden_activations": dict(Counter(m["architecture"]["activations"][0] if m["architecture"]["activations"]
                                               else "none" for m in ok)),
            "output_activations": dict(Counter(m["architecture"]["output_activation"] for m in ok)),
        },
        "max_fitness_by_generation": [h["max_fitness"] for h in snap.history],
        "mean_fitness_by_generation": [h["mean_fitness"] for h in snap.history],
    }


def errors(model: str, data: str, split: str, settings: FilterSettings) -> dict:
    estimator = load_estimator(model)
    frame = read_dataset(data).frame
    rows = frame[frame["split"] == split]
    est = estimator.predict(rows, filter=settings)
    table = accuracy_by_utilisation(rows, est)
    signed = true_utilisation(rows)
    mu_u = np.abs(signed)
    out = {"rows": len(rows), "bins": table.to_dict()["bins"], "overall": table.to_dict()["overall"], "manoeuvres": {}}
    err = {
        "alpha_deg": np.abs(est["alpha_hat"] - rows["alpha"]) * 180 / np.pi,
        "mu_u": np.abs(est["mu_u_hat"] - signed),
        "mu": np.abs(est["mu_hat"] - rows["mu"]),
        "mu_filtered": np.abs(est["mu_filtered"] - rows["mu"]),
    }
    above = mu_u > settings.threshold
    out["all"] = {k: float(v.mean()) for k, v in err.items()}
    out["all"]["mu_where_abs_mu_u_above_threshold"] = float(err["mu"][above].mean())
    out["all"]["share_abs_mu_u_above_threshold"] = float(above.mean())
    # by road surface: the road's mu is the tyre's friction scale times its reference peak mu (about 0.4 or 0.8)
    high = rows["friction"] > 0.5 * (rows["friction"].min() + rows["friction"].max())
    out["surfaces"] = {}
    for label, part in (("high", rows[high]), ("low", rows[~high])):
        if len(part):
            out["surfaces"][label] = {
                "rows": len(part),
                "mean_abs_mu_u_true": float(np.abs(true_utilisation(part)).mean()),
                **{k: float(v.loc[part.index].mean()) for k, v in err.items()},
            }
    for name, part in rows.groupby("manoeuvre", sort=False):
        idx = part.index
        out["manoeuvres"][name] = {
            "mean_abs_mu_u_true": float(np.abs(true_utilisation(part)).mean()),
            **{k: float(v.loc[idx].mean()) for k, v in err.items()},
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("run1")
    parser.add_argument("run2")
    parser.add_argument("model")
    parser.add_argument("data")
    parser.add_argument("--filter", default="100,0.3", metavar="N,THRESHOLD")
    args = parser.parse_args()
    length, threshold = args.filter.split(",")
    settings = FilterSettings(length=int(length), threshold=float(threshold))
    summary = {
        "run1": run_summary(args.run1),
        "run2": run_summary(args.run2),
        "filter": settings.model_dump(),
        "test": errors(args.model, args.data, "test", settings),
        "train": errors(args.model, args.data, "train", settings),
    }
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
