"""The filter's trade-off between accuracy and lag (Pasterkamp 1997, Sec. 5.4.4; issue 19, point 5).

For a saved friction estimator and a data file: the estimates are made once (they do not depend on
the filter), then for every buffer length ``N`` and threshold of ``--lengths`` x ``--thresholds``
the weighted moving average runs over the rows of ``--split`` (series by series, as ``ga-nas
evaluate``), and two figures are measured:

* accuracy: the mean ``|mu_filtered - mu|`` over the rows;
* lag: over the changes of surface (the lane changes), the mean time until ``mu_filtered`` stays
  within ``--tol`` (0.1) of the true mu (:mod:`ga_nas.estimator.lag`); a change that never settles
  counts as its segment's duration (so that an unsettled change is not a short lag), and
  the count of unsettled changes is printed.

The settings not beaten in both by another (the accuracy-lag front) are marked. Writes a figure
(``--out``, PNG: accuracy against lag, the front joined, the default and the thesis-comparison
setting circled) and prints a table and one JSON line.

Run: ``python bench/filter_sweep.py MODEL DATA [--split test] [--lengths 10,20,50,100,200]
[--thresholds 0.1,0.2,0.3,0.4] [--tol 0.1] [--out filter_sweep.png]``. One thread; a few
seconds per setting on the thesis's test set.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402


def sweep(model: str, data: str, split: str, lengths: list[int], thresholds: list[float], tol: float) -> list[dict[str, Any]]:
    from ga_nas.datasets.io import read_dataset
    from ga_nas.estimator import FilterSettings, filter_batch, load_estimator
    from ga_nas.estimator.base import series_codes
    from ga_nas.estimator.lag import filter_lag
    from ga_nas.prediction.selection import select_split

    estimator = load_estimator(model)
    frame = read_dataset(data, columns=[*estimator.required_columns, "alpha", "mu"]).frame
    rows = select_split(frame, split, data)
    est = estimator.predict(rows, series="auto")
    codes = series_codes(rows, "auto")
    truth = rows["mu"].to_numpy(dtype=np.float64)
    out = []
    for length in lengths:
        for threshold in thresholds:
            settings = FilterSettings(length=length, threshold=threshold)
            filtered, _ = filter_batch(est["mu_hat"].to_numpy(), est["mu_u_hat"].to_numpy(), est["reliable"].to_numpy(),
                                       settings, codes=codes)
            frame_f = est.assign(mu_filtered=filtered)
            lag = filter_lag(rows, frame_f, codes, tolerances=(tol,))
            changes = [s for s in (lag or {"segments": []})["segments"] if s["kind"] == "change"]
            lags, unsettled = [], 0
            for seg in changes:
                lag_tol = seg["lag"][f"{tol:g}"]
                unsettled += lag_tol["samples"] is None
                if seg["t"] is None:  # no time column: samples
                    lags.append(float(seg["rows"] if lag_tol["samples"] is None else lag_tol["samples"]))
                else:  # never settled: the whole segment
                    lags.append(seg["duration_s"] if lag_tol["s"] is None else lag_tol["s"])
            out.append({"length": length, "threshold": threshold,
                        "mean_abs_error": float(np.mean(np.abs(filtered - truth))),
                        "mean_lag_s": float(np.mean(lags)) if lags else None, "changes": len(changes),
                        "unsettled": unsettled})
    _mark_front(out)
    return out


def _mark_front(results: list[dict[str, Any]]) -> None:
    for r in results:
        r["front"] = r["mean_lag_s"] is not None and not any(
            o is not r and o["mean_lag_s"] is not None
            and o["mean_abs_error"] <= r["mean_abs_error"] and o["mean_lag_s"] <= r["mean_lag_s"]
            and (o["mean_abs_error"] < r["mean_abs_error"] or o["mean_lag_s"] < r["mean_lag_s"])
            for o in results)


def draw(results: list[dict[str, Any]], path: str, tol: float, marked: list[tuple[int, float]]) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4.5), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    thresholds = sorted({r["threshold"] for r in results})
    for th in thresholds:
        sel = [r for r in results if r["threshold"] == th and r["mean_lag_s"] is not None]
        ax.plot([r["mean_lag_s"] for r in sel], [r["mean_abs_error"] for r in sel], marker="o", label=f"threshold {th:g}")
        for r in sel:
            ax.annotate(f"N={r['length']}", (r["mean_lag_s"], r["mean_abs_error"]), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
    front = sorted((r for r in results if r["front"]), key=lambda r: r["mean_lag_s"])
    ax.plot([r["mean_lag_s"] for r in front], [r["mean_abs_error"] for r in front], "k--", lw=1, label="front")
    for length, th in marked:
        r = next((r for r in results if r["length"] == length and r["threshold"] == th), None)
        if r is not None and r["mean_lag_s"] is not None:
            ax.plot(r["mean_lag_s"], r["mean_abs_error"], "o", ms=12, mfc="none", mec="red")
    ax.set_xlabel(f"mean time until mu_filtered stays within {tol:g} of mu after a change of surface [s]")
    ax.set_ylabel("mean |mu_filtered - mu|")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.savefig(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model")
    parser.add_argument("data")
    parser.add_argument("--split", default="test")
    parser.add_argument("--lengths", default="10,20,50,100,200")
    parser.add_argument("--thresholds", default="0.1,0.2,0.3,0.4")
    parser.add_argument("--tol", type=float, default=0.1)
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    lengths = [int(x) for x in args.lengths.split(",")]
    thresholds = [float(x) for x in args.thresholds.split(",")]
    results = sweep(args.model, args.data, args.split, lengths, thresholds, args.tol)
    table = pd.DataFrame(results)
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    if args.out:
        draw(results, args.out, args.tol, [(20, 0.3), (100, 0.3)])
        print(f"wrote {args.out}")
    print(json.dumps({"bench": "filter_sweep", "model": args.model, "data": args.data, "split": args.split,
                      "tol": args.tol, "results": results}))


if __name__ == "__main__":
    main()
