"""Any network's accuracy: RMSE, MAE and R^2 per output and split.

:func:`evaluate_outputs` scores a network on a frame (every split label the data has, and all
rows). Units are those of the data (SI, radians). ``ga-nas evaluate`` (the friction estimator's
report on top of these figures for a friction model) is
:func:`ga_nas.estimator.model_evaluation.evaluate_model_files`.

Files (in the folder ``out``): ``metrics.csv`` (one row per split and output), written by
:func:`write_evaluation_files` from an :class:`OutputEvaluation`.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ga_nas.atomic import atomic_write_text
from ga_nas.columns import SPLITS, unit_of
from ga_nas.prediction.metrics import regression_metrics
from ga_nas.prediction.predict import predict_frame

#: The file of the per-output figures in the folder ``out``.
METRICS_CSV = "metrics.csv"
ALL_ROWS = "all"


@dataclass(frozen=True)
class OutputEvaluation:
    """A network's predictions on a data frame and their accuracy.

    ``frame``: the data's rows; ``predictions``: ``<output>_hat`` columns, same index;
    ``metrics``: ``{split: {output: {"n", "rmse", "mae", "r2"}}}`` for every split label the
    data has (train, val, test) and ``"all"``.
    """

    model: str
    data: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    frame: pd.DataFrame
    predictions: pd.DataFrame
    metrics: dict[str, dict[str, dict[str, Any]]]

    def to_dict(self) -> dict[str, Any]:
        return {
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "units": {name: unit_of(name) for name in self.outputs},
            "metrics": self.metrics,
        }


def evaluate_outputs(network: Any, frame: pd.DataFrame, *, model: str = "model", data_name: str = "data") -> OutputEvaluation:
    """Predict every row of ``frame`` and score each output on each split and on all rows."""
    arch = network.architecture
    predictions = predict_frame(network, frame, data_name)
    groups: dict[str, Any] = {}
    if "split" in frame.columns:
        for split in SPLITS:
            mask = (frame["split"] == split).to_numpy()
            if mask.any():
                groups[split] = mask
    groups[ALL_ROWS] = slice(None)
    metrics = {
        split: {
            name: regression_metrics(frame[name].to_numpy()[rows], predictions[f"{name}_hat"].to_numpy()[rows])
            for name in arch.outputs
        }
        for split, rows in groups.items()
    }
    return OutputEvaluation(model, data_name, tuple(arch.inputs), tuple(arch.outputs), frame, predictions, metrics)


def metrics_csv_text(evaluation: OutputEvaluation) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["split", "output", "unit", "n", "rmse", "mae", "r2"])
    for split, per_output in evaluation.metrics.items():
        for name, m in per_output.items():
            writer.writerow([split, name, unit_of(name), m["n"],
                             *("" if m[k] is None else repr(m[k]) for k in ("rmse", "mae", "r2"))])
    return buf.getvalue()


def write_evaluation_files(evaluation: OutputEvaluation, folder: Path) -> list[Path]:
    """Write the per-output files of ``evaluation`` into ``folder``; returns the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / METRICS_CSV
    atomic_write_text(path, metrics_csv_text(evaluation))
    return [path]


def evaluation_files(folder: Path) -> list[Path]:
    """The files :func:`write_evaluation_files` writes into ``folder``."""
    return [folder / METRICS_CSV]


__all__ = ["ALL_ROWS", "METRICS_CSV", "OutputEvaluation", "evaluate_outputs", "evaluation_files",
           "metrics_csv_text", "write_evaluation_files"]
