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
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from ga_nas.atomic import refuse_existing
from ga_nas.columns import SPLITS
from ga_nas.errors import ConfigError, option
from ga_nas.prediction.evaluate import (
    ALL_ROWS,
    OutputEvaluation,
    evaluate_outputs,
    evaluation_files,
    write_evaluation_files,
)
from ga_nas.prediction.predict import load_model


@dataclass(frozen=True)
class ModelEvaluation:
    """What ``ga-nas evaluate`` found (:func:`evaluate_model_files`).

    Attributes:
        kind: ``network`` (any network) or ``friction`` (a friction model, a chain, a look-up table).
        outputs: every output's RMSE, MAE and R2 per split (``None`` for a look-up table or a chain,
            which have no network of their own to score output by output).
        friction: the friction report (:func:`ga_nas.estimator.evaluation.evaluate_files`: the bins
            by utilised friction, the filter, its lag, the baseline), for ``kind`` friction.
        network: for a plain network: the model, the data and its fingerprint, the splits, the
            architecture and its parameters.
        files: the files written (``out``).
    """

    kind: Literal["network", "friction"]
    outputs: OutputEvaluation | None = None
    friction: Mapping[str, Any] | None = None
    network: Mapping[str, Any] | None = None
    files: tuple[str, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The JSON of ``ga-nas evaluate`` (its keys as before this type)."""
        doc: dict[str, Any] = {"kind": self.kind, **(self.friction if self.kind == "friction" else self.network or {})}
        if self.outputs is not None:
            doc["outputs"] = self.outputs.to_dict()
        if self.files:
            doc["files"] = list(self.files)
        return doc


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
) -> ModelEvaluation:
    """The report of ``ga-nas evaluate`` (:meth:`ModelEvaluation.to_json` is its JSON); ``labels``: ``measured`` or ``exact``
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
        friction_report = evaluate_files(model, data, baseline=baseline, tyre=tyre, split=split, filter=filter,
                                         series=series, n_bins=n_bins, out=out, force=force, labels=labels)
        return ModelEvaluation("friction", friction=friction_report, files=tuple(friction_report.get("files", ())))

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
    friction_report = network_report = None
    if friction:
        with _said_once():
            friction_report = evaluate_files(model, data, baseline=baseline, tyre=tyre, split=split, filter=filter,
                                             series=series, n_bins=n_bins, out=out, force=force, labels=labels)
    else:
        network_report = {"model": str(model), "data": str(dataset.path), "data_fingerprint": dataset.fingerprint,
                          "splits": splits.describe(), "architecture": arch.describe(), "n_params": int(arch.n_params)}
    files = list((friction_report or {}).get("files", ()))
    if folder is not None:
        files += map(str, write_evaluation_files(evaluation, folder))
    return ModelEvaluation("friction" if friction else "network", outputs=evaluation, friction=friction_report,
                           network=network_report, files=tuple(files))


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


__all__ = ["ModelEvaluation", "evaluate_model_files", "is_friction_model"]
