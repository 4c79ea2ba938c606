"""Time-series figures of an evaluation, in the manner of Pasterkamp Figs. 5.19-5.22 (and 5.29-5.32):
per manoeuvre, the true and the estimated side slip angle, utilised friction and friction
coefficient against time, the filtered friction estimate as a thick dashed line.

:func:`timeseries_targets` names the files (one PNG per series: manoeuvre, and wheel where the
data has several) so that a caller can refuse existing ones before anything is written;
:func:`plot_timeseries` draws them (matplotlib's Agg canvas, atomic writes).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from ga_nas.estimator.accuracy import true_utilisation

#: File names: ``timeseries_<manoeuvre>[_<wheel>].png``.
PREFIX = "timeseries_"


def _series_keys(rows: pd.DataFrame) -> list[str]:
    keys = [c for c in ("manoeuvre", "wheel") if c in rows.columns]
    if "wheel" in keys and rows["wheel"].nunique() == 1:
        keys.remove("wheel")
    return keys


def _file_name(values: tuple) -> str:
    text = "_".join(str(v) for v in values)
    return PREFIX + (re.sub(r"[^A-Za-z0-9_.-]+", "-", text) or "series") + ".png"


def timeseries_targets(rows: pd.DataFrame, folder: str | Path) -> dict[tuple, Path]:
    """Series (tuple of label values) -> the figure's path; empty when ``rows`` has no time
    column ``t`` or no ``manoeuvre`` column (not a time series)."""
    if "t" not in rows.columns or "manoeuvre" not in rows.columns:
        return {}
    keys = _series_keys(rows)
    folder = Path(folder)
    series = rows[keys].drop_duplicates()
    return {key: folder / _file_name(key) for key in map(tuple, series.itertuples(index=False, name=None))}


def plot_timeseries(rows: pd.DataFrame, estimates: pd.DataFrame, folder: str | Path, *, title: str = "") -> list[Path]:
    """Draw one figure per series of ``rows`` (true ``alpha``, ``mu`` and ``mu_u`` or what it is
    computed from, ``t``, ``manoeuvre``) with the ``estimates`` of the same index
    (``alpha_hat``, ``mu_u_hat``, ``mu_hat`` and, if present, ``mu_filtered``); returns the paths."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ga_nas.atomic import atomic_open

    targets = timeseries_targets(rows, folder)
    if not targets:
        return []
    keys = _series_keys(rows)
    mu_u_true = pd.Series(true_utilisation(rows), index=rows.index)
    written = []
    for key, part in rows.groupby(keys, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        est = estimates.loc[part.index]
        t = part["t"].to_numpy(dtype=np.float64)
        fig = Figure(figsize=(9, 7.5), dpi=100)
        FigureCanvasAgg(fig)
        axes = fig.subplots(3, 1, sharex=True)
        deg = 180.0 / np.pi
        panels = [
            (axes[0], part["alpha"].to_numpy() * deg, est["alpha_hat"].to_numpy() * deg, "alpha [deg]"),
            (axes[1], mu_u_true.loc[part.index].to_numpy(), est["mu_u_hat"].to_numpy(), "mu_u [-]"),
            (axes[2], part["mu"].to_numpy(), est["mu_hat"].to_numpy(), "mu [-]"),
        ]
        for ax, true, hat, label in panels:
            ax.plot(t, true, color="black", linewidth=1.2, label="true")
            ax.plot(t, hat, color="tab:blue", linewidth=0.8, label="estimated")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        if "mu_filtered" in est.columns:
            axes[2].plot(t, est["mu_filtered"].to_numpy(), color="tab:red", linewidth=2.5, linestyle="--",
                         label="filtered")
        axes[2].set_ylim(0.0, max(1.2, float(np.nanmax(part["mu"].to_numpy())) * 1.3))
        axes[2].set_xlabel("t [s]")
        axes[2].legend(fontsize=8, loc="upper right")
        fig.suptitle(f"{title}{' ' if title else ''}{', '.join(map(str, key))}: estimation of alpha, mu_u and mu",
                     fontsize=10)
        fig.tight_layout()
        path = targets[key]
        with atomic_open(path, "wb", encoding=None) as fh:
            fig.savefig(fh, format="png")
        written.append(path)
    return written


__all__ = ["PREFIX", "plot_timeseries", "timeseries_targets"]
