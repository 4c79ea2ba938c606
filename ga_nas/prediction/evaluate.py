"""``ga-nas evaluate`` for any network: RMSE, MAE and R^2 per output and split.

:func:`evaluate_outputs` scores a network on a frame (every split label the data has, and all
rows); :func:`evaluate_model_files` is the command's public function: it reads the model and
the data, scores every output, and for a friction model (outputs ``alpha`` and ``mu`` or
``mu_u`` of known tyre signals) adds the estimator's accuracy by utilised friction
(:func:`ga_nas.estimator.evaluation.evaluate_files`, Pasterkamp Fig. 5.33). Units are those of
the data (SI, radians) everywhere: the JSON report, the CSV files and the printed tables.

Files (in the folder ``out``): ``metrics.csv`` (one row per split and output), and for a friction
model also ``accuracy.csv`` and ``accuracy.png``. :func:`write_evaluation_files` writes them
from an :class:`OutputEvaluation`; further figures are added there.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ga_nas.atomic import atomic_write_text
from ga_nas.datasets.columns import SPLITS, unit_of
from ga_nas.errors import ConfigError, OutputExistsError, option
from ga_nas.prediction.metrics import regression_metrics
from ga_nas.prediction.predict import load_model, predict_frame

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


def is_friction_model(network: Any, doc: Mapping[str, Any]) -> bool:
    """Whether the friction estimator takes this network (outputs alpha and mu or mu_u, inputs
    known tyre signals with their registry units)."""
    from ga_nas.estimator.base import check_signal_unit
    from ga_nas.estimator.network import check_network_signals

    arch = network.architecture
    if check_network_signals(arch.inputs, arch.outputs):
        return False
    for group in ("inputs", "outputs"):
        for i, item in enumerate(doc.get(group, [])):
            if check_signal_unit(item["name"], item.get("unit", ""), f"{group}[{i}]"):
                return False
    return True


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


@contextlib.contextmanager
def _said_once() -> Iterator[None]:
    """The friction report reads the model and the data again: the warnings that load_model and
    evaluate_outputs (all rows) gave are not repeated."""
    import warnings

    from ga_nas.models.data_split import SplitMismatchWarning
    from ga_nas.models.integrity import ModelIntegrityWarning
    from ga_nas.models.ranges import InputRangeWarning

    with warnings.catch_warnings():
        for said in (InputRangeWarning, ModelIntegrityWarning, SplitMismatchWarning):
            warnings.simplefilter("ignore", said)
        yield


def evaluate_model_files(
    model: str | os.PathLike[str],
    data: str | os.PathLike[str],
    *,
    baseline: str | None = None,
    tyre: str | None = None,
    split: str | None = "test",
    filter: Any = None,
    series: Any = "auto",
    n_bins: int = 10,
    out: str | os.PathLike[str] | None = None,
    force: bool = False,
) -> dict[str, Any]:
    """The report of ``ga-nas evaluate`` (JSON-ready).

    ``model``: a network folder, or a look-up table (``.npz``, friction only). The rows' split is
    the data's ``split`` column, or, for the data of the model's own run (recognised by its
    fingerprint), the split that run made (:func:`ga_nas.models.data_split.with_run_split`;
    ``"splits"`` in the report says which); a ``split`` the data then lacks is refused (other
    than ``all``), naming the splits it has. Every network
    gets ``"outputs"`` (:meth:`OutputEvaluation.to_dict`); a friction model (and a look-up
    table) also the bins by utilised friction of the rows of ``split`` with the ``filter``,
    ``series``, ``n_bins`` and ``baseline`` of :func:`ga_nas.estimator.evaluation.evaluate_files`,
    whose keys the report keeps. ``out``: a folder for the files; existing ones are refused
    unless ``force``, before anything is computed.
    """
    from ga_nas.datasets.io import read_dataset
    from ga_nas.estimator.evaluation import evaluate_files

    model_path = Path(model)
    if split is not None and split not in (*SPLITS, ALL_ROWS):
        raise ConfigError(f"{option('split')} {split!r}: allowed are {', '.join(SPLITS)} and {ALL_ROWS}")
    folder = Path(out) if out is not None else None
    if folder is not None:
        if folder.exists() and not folder.is_dir():
            raise ConfigError(f"{option('out')} {folder}: exists and is not a folder")
        existing = [str(p) for p in evaluation_files(folder) if p.exists()]
        if existing and not force:
            raise OutputExistsError(f"{' and '.join(existing)} already exist; use {option('force')} to overwrite")

    if not model_path.is_dir():  # a look-up table: the friction report only
        return {"kind": "friction", **evaluate_files(
            model, data, baseline=baseline, tyre=tyre, split=split, filter=filter, series=series,
            n_bins=n_bins, out=out, force=force)}

    network, doc = load_model(model_path)
    friction = is_friction_model(network, doc)
    if not friction and (baseline is not None or tyre is not None):
        raise ConfigError(
            f"{option('baseline')} and {option('tyre')} are for friction models (outputs alpha and mu or mu_u); {model_path} gives "
            f"{', '.join(network.architecture.outputs)}"
        )
    from ga_nas.datasets.columns import base_columns
    from ga_nas.estimator.evaluation import select_split
    from ga_nas.models.data_split import with_run_split

    arch = network.architecture
    dataset = read_dataset(data, columns=list(dict.fromkeys([*base_columns(arch.inputs), *arch.outputs])))
    splits = with_run_split(dataset.frame, dataset.fingerprint, model_path, doc, str(dataset.path))
    select_split(splits.frame, split, str(dataset.path), note=splits.note)  # a split the data lacks: refused
    evaluation = evaluate_outputs(network, splits.frame, model=str(model), data_name=str(dataset.path))
    if friction:
        with _said_once():
            report = {"kind": "friction", **evaluate_files(
                model, data, baseline=baseline, tyre=tyre, split=split, filter=filter, series=series,
                n_bins=n_bins, out=out, force=force)}
    else:
        report = {"kind": "network", "model": str(model), "data": str(dataset.path),
                  "data_fingerprint": dataset.fingerprint, "splits": splits.describe(),
                  "architecture": arch.describe(), "n_params": int(arch.n_params)}
    report["outputs"] = evaluation.to_dict()
    if folder is not None:
        written = write_evaluation_files(evaluation, folder)
        report["files"] = [*report.get("files", []), *map(str, written)]
    return report
