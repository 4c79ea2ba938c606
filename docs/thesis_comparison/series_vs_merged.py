"""The series of Fig. 5.17 against the merged network (issue 19, point 3): tables and a figure from
``ga-nas evaluate --json``.

    python docs/thesis_comparison/series_vs_merged.py --work /tmp/i19s/eval \
        --model merged=/tmp/i19s/run2/export@/tmp/i19s/car_only.parquet \
        --model series=/tmp/i19s/series@/tmp/i19s/car_only.parquet \
        --model tyre_true=/tmp/i19s/tyre/export@/tmp/i19s/manoeuvres_thesis.parquet \
        --figure docs/thesis_comparison/series_vs_merged.png --json docs/thesis_comparison/series_vs_merged.json

Each ``--model LABEL=MODEL@DATA`` is evaluated on DATA's test rows with ``ga-nas evaluate MODEL DATA
--filter 100,0.3 --json`` (run as ``python -m ga_nas.cli``) (the filter's setting of docs/thesis_comparison.md): once on the whole test
set (the per-|mu_u|-bin figures and the overall means) and once per test manoeuvre, on a copy of DATA
holding only that manoeuvre's rows (``ga-nas evaluate`` reports no per-manoeuvre figures; the filter
and the fallback restart per manoeuvre, so a manoeuvre's rows alone give the figures it has in the
whole). The JSONs are kept under ``--work`` (``LABEL.json``, ``LABEL__MANOEUVRE.json``) and read back
where they exist (delete them to evaluate again); ``--overall-only``: the whole test set only. Printed: Markdown tables of the mean |error| of
alpha [deg], mu_u, mu and the filtered mu, overall, per manoeuvre and per bin of the true |mu_u|;
for labels ``GROUP_sK`` (one training per seed K) also the min, median and max over each group.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import subprocess
import sys
from pathlib import Path

import pandas as pd

QUANTITIES = (("alpha", "alpha [deg]"), ("mu_u", "mu_u"), ("mu", "mu"), ("mu_filtered", "mu filtered"))


def _evaluate(model: str, data: Path, out: Path, filter_: str) -> dict:
    if not out.is_file():
        result = subprocess.run([sys.executable, "-m", "ga_nas.cli", "evaluate", model, str(data), "--filter", filter_, "--json"],
                                check=True, capture_output=True, text=True)
        out.write_text(result.stdout, encoding="utf-8")
    return json.loads(out.read_text(encoding="utf-8"))


def _means(overall: dict) -> dict[str, float]:
    """Mean |error| of each quantity from an evaluate JSON's ``overall`` (alpha in degrees)."""
    return {"alpha": overall["alpha_mean"] * 180 / math.pi, "mu_u": overall["mu_u_mean"], "mu": overall["mu_mean"],
            "mu_filtered": overall["mu_filtered_mean"], "rows": overall["count"]}


def _bin_means(bin_: dict) -> dict[str, float]:
    if not bin_["count"]:
        return {"alpha": math.nan, "mu_u": math.nan, "mu": math.nan, "mu_filtered": math.nan, "rows": 0}
    return {"alpha": bin_["alpha"]["mean"] * 180 / math.pi, "mu_u": bin_["mu_u"]["mean"], "mu": bin_["mu"]["mean"],
            "mu_filtered": bin_["filtered"]["mu"]["mean"], "rows": bin_["count"]}


def _architecture(described: dict) -> str:
    """The architecture of an evaluate JSON's ``estimator`` (a chain's parts joined by ' -> ')."""
    if "chain" in described:
        return " -> ".join(part["architecture"] for part in described["chain"])
    return described["architecture"]


def collect(models: list[tuple[str, str, Path]], work: Path, filter_: str, *, per_manoeuvre: bool = True) -> dict:
    """Evaluate every model on its data's test set and (``per_manoeuvre``) per test manoeuvre; the
    figures as a dict."""
    work.mkdir(parents=True, exist_ok=True)
    out: dict = {"filter": filter_, "models": {}}
    parts: dict[Path, dict[str, Path]] = {}
    for label, model, data in models:
        if data not in parts and per_manoeuvre:
            frame = pd.read_parquet(data)
            test = frame[frame["split"] == "test"]
            parts[data] = {}
            for name in dict.fromkeys(test["manoeuvre"]):
                path = work / f"{data.stem}__{name}.parquet"
                if not path.is_file():
                    test[test["manoeuvre"] == name].to_parquet(path, index=False)
                parts[data][name] = path
        whole = _evaluate(model, data, work / f"{label}.json", filter_)
        entry = {"model": model, "data": str(data), "estimator": _architecture(whole["estimator"]),
                 "overall": _means(whole["overall"]),
                 "bins": [{"lo": b["lo"], "hi": b["hi"], **_bin_means(b)} for b in whole["bins"]], "manoeuvres": {},
                 "lag": None, "steady_state": {}}
        if whole.get("lag"):  # a surface column (friction) in the data: the filter's lag per change of surface
            entry["lag"] = whole["lag"]["summary"]
            entry["steady_state"] = {f"{s['surface']:.3f}": s["mu_filtered_mean_abs_error"]
                                     for s in whole["lag"]["steady_state"]}
        for name, path in parts.get(data, {}).items():
            entry["manoeuvres"][name] = _means(_evaluate(model, path, work / f"{label}__{name}.json", filter_)["overall"])
        out["models"][label] = entry
    return out


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def tables(summary: dict) -> str:
    labels = list(summary["models"])
    head = [q[1] for q in QUANTITIES]
    lines = ["Overall (test set):", "", _row(["estimator", "rows", *head]), _row(["---"] * (2 + len(head)))]
    for label, m in summary["models"].items():
        lines.append(_row([label, str(m["overall"]["rows"]), *(f"{m['overall'][q]:.4f}" for q, _ in QUANTITIES)]))
    lines += ["", "The filter's lag (the changes of surface of the test set) and steady-state error:", "",
              _row(["estimator", "settled within 0.1 / changes", "mean lag to 0.1 [s]", "steady-state error per surface"]),
              _row(["---"] * 4)]
    for label, m in summary["models"].items():
        if not m["lag"]:
            lines.append(_row([label, "-", "-", "-"]))
            continue
        lag = m["lag"]["0.1"]
        mean = "-" if lag["mean_s"] is None else f"{lag['mean_s']:.2f}"
        steady = ", ".join(f"{v:.4f} at {k}" for k, v in m["steady_state"].items())
        lines.append(_row([label, f"{lag['settled']} / {lag['changes']}", mean, steady]))
    first = summary["models"][labels[0]]
    if not first["manoeuvres"]:
        return "\n".join(lines)
    lines += ["", "Per manoeuvre (estimator: alpha [deg] / mu_u / mu / mu filtered):", "",
              _row(["manoeuvre", "rows", *labels]), _row(["---"] * (2 + len(labels)))]
    for name, m0 in first["manoeuvres"].items():
        cells = [" / ".join(f"{summary['models'][lab]['manoeuvres'][name][q]:.3f}" for q, _ in QUANTITIES) for lab in labels]
        lines.append(_row([name, str(m0["rows"]), *cells]))
    lines += ["", "Per bin of the true |mu_u| (estimator: alpha [deg] / mu_u / mu / mu filtered):", "",
              _row(["|mu_u|", "rows", *labels]), _row(["---"] * (2 + len(labels)))]
    for k, b0 in enumerate(first["bins"]):
        cells = []
        for lab in labels:
            b = summary["models"][lab]["bins"][k]
            cells.append("-" if not b["rows"] else " / ".join(f"{b[q]:.3f}" for q, _ in QUANTITIES))
        lines.append(_row([f"{b0['lo']:.1f}-{b0['hi']:.1f}", str(b0["rows"]), *cells]))
    return "\n".join(lines)


def spread(summary: dict) -> str:
    """Min / median / max over the labels ``GROUP_sK`` of each group (trainings with seeds K); empty if none."""
    groups: dict[str, list[dict]] = {}
    for label, m in summary["models"].items():
        found = re.fullmatch(r"(.+)_s\d+", label)
        if found:
            groups.setdefault(found.group(1), []).append(m["overall"])
    if not groups:
        return ""
    head = [q[1] for q in QUANTITIES]
    lines = ["Over the seeds (min / median / max):", "", _row(["estimator", "seeds", *head]),
             _row(["---"] * (2 + len(head)))]
    for group, runs in groups.items():
        cells = []
        for q, _ in QUANTITIES:
            values = sorted(r[q] for r in runs)
            cells.append(f"{values[0]:.4f} / {statistics.median(values):.4f} / {values[-1]:.4f}")
        lines.append(_row([group, str(len(runs)), *cells]))
    return "\n".join(lines)


def figure(summary: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, (q, title) in zip(axes.flat, QUANTITIES, strict=True):
        for label, m in summary["models"].items():
            bins = [b for b in m["bins"] if b["rows"]]
            ax.plot([(b["lo"] + b["hi"]) / 2 for b in bins], [b[q] for b in bins], marker="o", label=label)
        ax.set_title(f"mean |error| of {title}")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("true |mu_u| (bin centre)")
    axes[0, 0].legend()
    fig.suptitle(f"Sec. 5.4.4 test set, filter {summary['filter']}: series (Fig. 5.17) against merged")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", action="append", required=True, metavar="LABEL=MODEL@DATA")
    parser.add_argument("--work", type=Path, required=True)
    parser.add_argument("--filter", default="100,0.3", metavar="N,THRESHOLD")
    parser.add_argument("--figure", type=Path)
    parser.add_argument("--json", type=Path)
    parser.add_argument("--overall-only", action="store_true", help="only the whole test set (no per-manoeuvre runs)")
    args = parser.parse_args()
    models = []
    for spec in args.model:
        label, rest = spec.split("=", 1)
        model, data = rest.rsplit("@", 1)
        models.append((label, model, Path(data)))
    summary = collect(models, args.work, args.filter, per_manoeuvre=not args.overall_only)
    print(tables(summary))
    if spread(summary):
        print("\n" + spread(summary))
    if args.figure:
        figure(summary, args.figure)
    if args.json:
        args.json.write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
