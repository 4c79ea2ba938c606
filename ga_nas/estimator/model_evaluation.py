"""``ga-nas evaluate`` of any model: a network's accuracy per output and split
(:mod:`ga_nas.prediction.evaluate`) and, for a friction model (outputs ``alpha`` and ``mu`` or
``mu_u`` of known tyre signals) or a look-up table, the estimator's accuracy by utilised
friction (:func:`ga_nas.estimator.evaluation.evaluate_files`, Pasterkamp Fig. 5.33). Units are
those of the data (SI, radians) everywhere: the JSON report, the CSV files and the printed tables.

Files (in the folder ``out``): ``metrics.csv`` (one row per split and output), and for a friction
model also ``accuracy.csv`` and ``accuracy.png``.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from ga_nas.atomic import refuse_existing
from ga_nas.columns import SPLITS
from ga_nas.errors import ConfigError, option
from ga_nas.prediction.evaluate import ALL_ROWS, evaluate_outputs, evaluation_files, write_evaluation_files
from ga_nas.prediction.predict import load_model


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
    labels: str = "measured",
) -> dict[str, Any]:
    """The report of ``ga-nas evaluate`` (JSON-ready); ``labels``: ``measured`` or ``exact``
    (:func:`ga_nas.datasets.labels.with_labels`).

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
        refuse_existing(evaluation_files(folder), force=force)

    from ga_nas.estimator.chain import is_chain

    if not model_path.is_dir() or is_chain(model_path):  # a look-up table or a chain: the friction report only
        return {"kind": "friction", **evaluate_files(
            model, data, baseline=baseline, tyre=tyre, split=split, filter=filter, series=series,
            n_bins=n_bins, out=out, force=force, labels=labels)}

    network, doc = load_model(model_path)
    friction = is_friction_model(network, doc)
    if not friction and (baseline is not None or tyre is not None):
        raise ConfigError(
            f"{option('baseline')} and {option('tyre')} are for friction models (outputs alpha and mu or mu_u); {model_path} gives "
            f"{', '.join(network.architecture.outputs)}"
        )
    if friction:  # a signal the estimator needs and the data lacks: refused, with the reason, before any work
        _check_friction_signals(network, doc, model_path, data)
    from ga_nas.columns import base_columns
    from ga_nas.models.data_split import with_run_split
    from ga_nas.prediction.selection import select_split

    arch = network.architecture
    dataset = read_dataset(data, columns=list(dict.fromkeys([*base_columns(arch.inputs), *arch.outputs])), labels=labels)
    splits = with_run_split(dataset.frame, dataset.fingerprint, model_path, doc, str(dataset.path))
    select_split(splits.frame, split, str(dataset.path), note=splits.note)  # a split the data lacks: refused
    evaluation = evaluate_outputs(network, splits.frame, model=str(model), data_name=str(dataset.path))
    if friction:
        with _said_once():
            report = {"kind": "friction", **evaluate_files(
                model, data, baseline=baseline, tyre=tyre, split=split, filter=filter, series=series,
                n_bins=n_bins, out=out, force=force, labels=labels)}
    else:
        report = {"kind": "network", "model": str(model), "data": str(dataset.path),
                  "data_fingerprint": dataset.fingerprint, "splits": splits.describe(),
                  "architecture": arch.describe(), "n_params": int(arch.n_params)}
    report["outputs"] = evaluation.to_dict()
    if folder is not None:
        written = write_evaluation_files(evaluation, folder)
        report["files"] = [*report.get("files", []), *map(str, written)]
    return report


def _check_friction_signals(network: Any, doc: Mapping[str, Any], model_path: Path, data: str | os.PathLike[str]) -> None:
    from ga_nas.errors import DataError
    from ga_nas.estimator.evaluation import header_of
    from ga_nas.estimator.network import FrictionEstimator
    from ga_nas.models import MODEL_JSON

    columns = header_of(Path(data))
    if columns is None:
        return
    estimator = FrictionEstimator(network, source=str(model_path / MODEL_JSON), metadata=doc)
    problem = estimator.missing_columns_message(columns, str(data))
    if problem:
        raise DataError(problem)


__all__ = ["evaluate_model_files", "is_friction_model"]
