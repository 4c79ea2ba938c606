"""The tables of docs/thesis_comparison.md's "Over ten seeds" section, from the two study folders.

    python docs/thesis_comparison/study_tables.py docs/thesis_comparison/study_run1 docs/thesis_comparison/study_run2

prints the Markdown between the markers ``<!-- study tables -->`` and ``<!-- /study tables -->``
of the page; ``tests/test_thesis_study_tables.py`` checks that the page holds exactly this output
for the study folders committed beside it (the tables cannot drift from their artefacts).
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

INPUTS = ("steer_wheel", "wishbone", "wishbone_other", "kingpin_Fx", "kingpin_Fy", "link_force")


def _rows(folder: Path, name: str) -> list[dict[str, str]]:
    with open(folder / "tables" / f"{name}.csv", newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _share(row: dict[str, str]) -> str:
    return f"{row['k']}/{row['n']} [{float(row['low']):.2f}, {float(row['high']):.2f}]"


def _summary(folder: Path, group: str, quantity: str, digits: int, scale: float = 1.0) -> str:
    (row,) = [r for r in _rows(folder, "summary") if r["group"] == group and r["quantity"] == quantity]
    f = lambda key: f"{float(row[key]) * scale:.{digits}f}"  # noqa: E731
    return f"{f('median')} ({f('q1')}-{f('q3')}; {f('min')}-{f('max')})"


def _winners(folder: Path) -> list[dict[str, str]]:
    return _rows(folder, "winners")


def column(folder: Path) -> dict[str, str]:
    """Every row's cell for one study."""
    inputs = {r["input"]: r for r in _rows(folder, "inputs") if r["group"] == "winners"}
    acts = {(r["layer"], r["activation"]): r for r in _rows(folder, "activations") if r["group"] == "winners"}
    winners = _winners(folder)
    n = len(winners)
    keys = [w["key"] for w in winners]
    all_six = sum(set(INPUTS) <= set(k.split("|")[0].removeprefix("in=").split("+")) for k in keys)
    one_layer = sum("," not in k.split("|")[1] for k in keys)
    config = json.loads((folder / "study.json").read_text(encoding="utf-8"))["config"]
    cap = config["encoding"]["hidden1"]["max"]
    nodes = [int(k.split("|")[1].split("=")[1].split(":")[0]) for k in keys]
    cell = {f"`{name}` in the winner": _share(inputs[name]) for name in INPUTS if name in inputs}
    cell["all six inputs"] = f"{all_six}/{n}"
    cell["one hidden layer"] = f"{one_layer}/{n}"
    cell["first-layer nodes, median (quartiles; range)"] = _summary(folder, "winners", "hidden 1 nodes", 1)
    cell["first layer at the encoding's maximum"] = f"{sum(v == cap for v in nodes)}/{n} (maximum {cap})"
    for act in ("logistic", "tanh", "linear"):
        row = acts.get(("hidden 1", act))
        if row is not None and row["n"] not in ("", "0"):
            cell[f"hidden activation {act}"] = _share(row)
    for act in ("linear", "logistic", "tanh"):
        row = acts.get(("output", act))
        if row is not None and row["n"] not in ("", "0"):
            cell[f"output activation {act}"] = _share(row)
    cell["fitness"] = _summary(folder, "winners", "fitness", 4)
    cell["test RMSE alpha [deg]"] = _summary(folder, "winners", "RMSE test alpha", 3, scale=57.29577951308232)
    cell["test RMSE mu_u"] = _summary(folder, "winners", "RMSE test mu_u", 3)
    cell["test RMSE mu"] = _summary(folder, "winners", "RMSE test mu", 3)
    base = "baseline 6-30tanh-3linear"
    if any(r["group"] == base for r in _rows(folder, "summary")):
        cell["6-30-3 (tanh, linear) test RMSE mu"] = _summary(folder, base, "RMSE test mu", 3)
        cell["6-30-3 test RMSE mu_u"] = _summary(folder, base, "RMSE test mu_u", 3)
        cell["6-30-3 test RMSE alpha [deg]"] = _summary(folder, base, "RMSE test alpha", 3, scale=57.29577951308232)
    return cell


def tables(folders: list[Path]) -> str:
    cells = [column(f) for f in folders]
    names = list(dict.fromkeys(k for c in cells for k in c))
    head = "| over seeds 1-10 | " + " | ".join(f"run {i + 1}" for i in range(len(folders))) + " |"
    lines = [head, "|---|" + "---|" * len(folders)]
    for name in names:
        lines.append(f"| {name} | " + " | ".join(c.get(name, "-") for c in cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.stdout.write(tables([Path(p) for p in sys.argv[1:]]))
