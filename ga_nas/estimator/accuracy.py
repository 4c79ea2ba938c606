"""Accuracy by friction utilisation (Pasterkamp 1997, end of Sec. 5.4.5 and Fig. 5.33).

The samples are sorted into ``n_bins`` (10) bins of the *true* absolute utilised friction
``|mu_u|`` from 0 to 1, each ``1/n_bins`` wide and closed below, open above
(``[0, 0.1), [0.1, 0.2), ...``); the last bin also takes every ``|mu_u| >= 1`` (a Magic Formula
tyre can slightly exceed 1 beyond the peak). Per bin: the number of samples and the mean and
the standard deviation (population, ``ddof = 0``) of the absolute errors ``|alpha_hat - alpha|``
[rad], ``|mu_u_hat - mu_u|`` and ``|mu_hat - mu|`` -- before filtering, as in the thesis -- and,
where the estimates were filtered, of ``|mu_filtered - mu|``. The filter acts on the friction
coefficient only, so there is no filtered figure for ``alpha`` and ``mu_u``. An empty bin has a
count of 0 and no statistics (NaN in the table, ``null`` in JSON).

The true ``mu_u`` is the data's ``mu_u`` column, or ``sgn(Fy) sqrt(Fx^2 + Fy^2) / (mu Fz)``
where the data has none.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.errors import DataError

#: What each bin reports (error of ...), and the filtered estimate's.
ERROR_QUANTITIES: tuple[str, ...] = ("alpha", "mu_u", "mu")
FILTERED_QUANTITIES: tuple[str, ...] = ("mu",)
LAST_BIN_NOTE = "bins are [lo, hi) of the true |mu_u|; the last bin also holds every |mu_u| >= {upper:g}"


@dataclass(frozen=True)
class AccuracyTable:
    """The table of errors per bin of ``|mu_u|``.

    ``frame`` columns: ``bin``, ``lo``, ``hi``, ``count``, ``alpha_mean``, ``alpha_std``,
    ``mu_u_mean``, ``mu_u_std``, ``mu_mean``, ``mu_std`` and, if filtered,
    ``mu_filtered_mean``, ``mu_filtered_std``; ``overall``: the same statistics over all rows;
    ``filtered``: whether the filtered columns are present.
    """

    frame: pd.DataFrame
    overall: Mapping[str, Any]
    filtered: bool
    upper: float = 1.0

    @property
    def note(self) -> str:
        return LAST_BIN_NOTE.format(upper=self.upper)

    def bins(self) -> list[dict[str, Any]]:
        """The JSON form of the bins: ``{"lo", "hi", "count", "alpha": {"mean", "std"},
        "mu_u": {...}, "mu": {...}}`` each, plus ``"filtered": {"mu": {...}}`` when filtered
        and ``"includes_above": true`` on the last bin."""
        out = []
        rows = self.frame.to_dict("records")
        for k, row in enumerate(rows):
            entry: dict[str, Any] = {"lo": float(row["lo"]), "hi": float(row["hi"]), "count": int(row["count"])}
            for q in ERROR_QUANTITIES:
                entry[q] = {"mean": _num(row[f"{q}_mean"]), "std": _num(row[f"{q}_std"])}
            if self.filtered:
                entry["filtered"] = {q: {"mean": _num(row[f"{q}_filtered_mean"]), "std": _num(row[f"{q}_filtered_std"])}
                                     for q in FILTERED_QUANTITIES}
            if k == len(rows) - 1:
                entry["includes_above"] = True
            out.append(entry)
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``note``, ``bins`` (:meth:`bins`) and ``overall``."""
        return {"note": self.note, "bins": self.bins(), "overall": _jsonable(self.overall)}


def true_utilisation(truth: pd.DataFrame, data_name: str = "data") -> np.ndarray:
    """The true ``mu_u`` of each row (see the module docstring)."""
    if "mu_u" in truth.columns:
        return truth["mu_u"].to_numpy(dtype=np.float64)
    need = [c for c in ("Fy", "Fz", "mu") if c not in truth.columns]
    if need:
        raise DataError(f"{data_name}: needs a 'mu_u' column, or {', '.join(map(repr, need))} to compute it")
    Fy = truth["Fy"].to_numpy(dtype=np.float64)
    Fx = truth["Fx"].to_numpy(dtype=np.float64) if "Fx" in truth.columns else np.zeros_like(Fy)
    return np.where(Fy < 0, -1.0, 1.0) * np.sqrt(Fx * Fx + Fy * Fy) / (
        truth["mu"].to_numpy(dtype=np.float64) * truth["Fz"].to_numpy(dtype=np.float64)
    )


def accuracy_by_utilisation(
    truth: pd.DataFrame,
    estimates: pd.DataFrame,
    *,
    n_bins: int = 10,
    upper: float = 1.0,
    data_name: str = "data",
) -> AccuracyTable:
    """Errors of ``estimates`` (``alpha_hat``, ``mu_u_hat``, ``mu_hat``, optionally
    ``mu_filtered``; rows aligned with ``truth``) against ``truth`` (``alpha``, ``mu`` and
    ``mu_u``, see :func:`true_utilisation`), in ``n_bins`` bins of ``|mu_u|`` over ``[0, upper]``."""
    if n_bins < 1:
        raise ValueError("n_bins must be >= 1")
    missing = [c for c in ("alpha", "mu") if c not in truth.columns]
    if missing:
        raise DataError(
            f"{data_name}: the accuracy needs the true values; missing column{'s' if len(missing) > 1 else ''} "
            f"{', '.join(map(repr, missing))}"
        )
    if len(truth) != len(estimates):
        raise ValueError(f"truth has {len(truth)} rows, estimates {len(estimates)}")
    mu_u = true_utilisation(truth, data_name)
    errors = {
        "alpha": np.abs(estimates["alpha_hat"].to_numpy() - truth["alpha"].to_numpy(dtype=np.float64)),
        "mu_u": np.abs(estimates["mu_u_hat"].to_numpy() - mu_u),
        "mu": np.abs(estimates["mu_hat"].to_numpy() - truth["mu"].to_numpy(dtype=np.float64)),
    }
    filtered = "mu_filtered" in estimates.columns
    if filtered:
        errors["mu_filtered"] = np.abs(estimates["mu_filtered"].to_numpy() - truth["mu"].to_numpy(dtype=np.float64))
    # |mu_u| * n / upper rather than |mu_u| / (upper / n): 0.3 / 0.1 < 3 in floating point
    index = np.minimum(np.floor(np.abs(mu_u) * n_bins / upper), n_bins - 1).astype(np.intp)
    rows = []
    for k in range(n_bins):
        mask = index == k
        row: dict[str, Any] = {"bin": k, "lo": k * upper / n_bins, "hi": (k + 1) * upper / n_bins,
                               "count": int(mask.sum())}
        row.update(_stats(errors, mask))
        rows.append(row)
    frame = pd.DataFrame(rows)
    overall = {"count": len(truth), **_stats(errors, np.ones(len(truth), dtype=bool))}
    return AccuracyTable(frame, overall, filtered, upper)


def _stats(errors: Mapping[str, np.ndarray], mask: np.ndarray) -> dict[str, float]:
    out = {}
    for name, err in errors.items():
        e = err[mask]
        out[f"{name}_mean"] = float(e.mean()) if e.size else float("nan")
        out[f"{name}_std"] = float(e.std()) if e.size else float("nan")
    return out


def _num(value: Any) -> float | None:
    value = float(value)
    return value if np.isfinite(value) else None


def _jsonable(mapping: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (_num(v) if isinstance(v, float) else v) for k, v in mapping.items()}


# --------------------------------------------------------------------------- output


def tables_frame(tables: Mapping[str, AccuracyTable]) -> pd.DataFrame:
    """One frame of several tables, with an ``estimator`` column naming each."""
    parts = [t.frame.assign(estimator=label) for label, t in tables.items()]
    frame = pd.concat(parts, ignore_index=True)
    return frame[["estimator", *[c for c in frame.columns if c != "estimator"]]]


def write_csv(tables: Mapping[str, AccuracyTable], path: str | Path) -> None:
    """The tables as one CSV (atomic write)."""
    from ga_nas.atomic import atomic_write_text

    atomic_write_text(path, tables_frame(tables).to_csv(index=False))


def plot_accuracy(tables: Mapping[str, AccuracyTable], path: str | Path, *, title: str | None = None) -> None:
    """:func:`accuracy_figure` as a PNG at ``path``, drawn on matplotlib's Agg canvas (no display,
    no global backend change). Atomic write."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from ga_nas.atomic import atomic_open

    fig = accuracy_figure(tables, title=title)
    FigureCanvasAgg(fig)
    with atomic_open(path, "wb", encoding=None) as fh:
        fig.savefig(fh, format="png")


def accuracy_figure(tables: Mapping[str, AccuracyTable], *, title: str | None = None) -> Any:
    """A figure in the manner of Fig. 5.33: per quantity (alpha in degrees, mu_u, mu) the mean
    absolute error per bin (solid) and the mean plus one standard deviation (dashed), for each
    table; the filtered friction estimate in the mu panel. The legend is under the panels (one
    row per table), where it covers no line."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 3.8), dpi=110, layout="constrained")
    axes = fig.subplots(1, 3)
    labels = {"alpha": "|error of alpha| [deg]", "mu_u": "|error of mu_u| [-]", "mu": "|error of mu| [-]"}
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    per_table = 2
    for c, (label, table) in enumerate(tables.items()):
        f = table.frame
        centre = 0.5 * (f["lo"] + f["hi"])
        colour = colours[c % len(colours)]
        series = [("alpha", "alpha", ""), ("mu_u", "mu_u", ""), ("mu", "mu", "")]
        if table.filtered:
            series.append(("mu", "mu_filtered", " (filtered)"))
            per_table = 4
        for panel, column, suffix in series:
            ax = axes[ERROR_QUANTITIES.index(panel)]
            scale = 180.0 / np.pi if panel == "alpha" else 1.0
            mean = f[f"{column}_mean"] * scale
            std = f[f"{column}_std"] * scale
            style = dict(color=colour, marker="s" if suffix else "o", markersize=4,
                         alpha=0.6 if suffix else 1.0)
            ax.plot(centre, mean, linestyle="-", label=f"{label}{suffix} mean", **style)
            ax.plot(centre, mean + std, linestyle="--", label=f"{label}{suffix} mean + std", **style)
    for q, ax in zip(ERROR_QUANTITIES, axes, strict=True):
        ax.set_xlabel("|mu_u| (true)")
        ax.set_ylabel(labels[q])
        ax.set_xlim(0.0, max(t.upper for t in tables.values()))
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
    handles, names = axes[2].get_legend_handles_labels()  # the mu panel holds every series
    fig.legend(handles, names, loc="outside lower center", ncols=per_table, fontsize=7, frameon=False)
    fig.suptitle(title or "Absolute error by utilised friction (last bin includes |mu_u| >= 1)", fontsize=10)
    return fig


__all__ = [
    "ERROR_QUANTITIES",
    "FILTERED_QUANTITIES",
    "AccuracyTable",
    "accuracy_by_utilisation",
    "accuracy_figure",
    "plot_accuracy",
    "tables_frame",
    "true_utilisation",
    "write_csv",
]
