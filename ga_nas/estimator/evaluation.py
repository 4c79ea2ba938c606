"""Running an estimator over a data file: estimates to a file, accuracy by utilisation, the
baseline. These are the public functions behind ``ga-nas estimate`` and ``ga-nas evaluate``.

Every data file is read through :func:`ga_nas.datasets.io.read_dataset` (columns present,
numeric, finite). Outputs are checked before anything is computed -- an existing output is
refused unless ``force`` -- and written atomically, so a failed command writes nothing.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ga_nas.atomic import refuse_existing
from ga_nas.errors import ConfigError, DataError, ModelFileError, option
from ga_nas.estimator.accuracy import AccuracyTable, accuracy_by_utilisation, plot_accuracy, write_csv
from ga_nas.estimator.base import ESTIMATE_COLUMNS, FILTER_COLUMNS, BaseFrictionEstimator, SeriesSpec
from ga_nas.estimator.settings import FilterSettings, LookupSettings, ReliabilitySettings
from ga_nas.prediction.selection import SPLIT_ALL, check_output_file, select_split

#: Files that ``evaluate`` writes into its output folder.
ACCURACY_CSV = "accuracy.csv"
ACCURACY_PNG = "accuracy.png"


def load_estimator(path: str | os.PathLike[str], *, reliability: ReliabilitySettings | None = None) -> BaseFrictionEstimator:
    """A model folder (``model.json`` + weights) -> :class:`~ga_nas.estimator.FrictionEstimator`;
    a chain folder (``chain.json``, ``ga-nas export`` with the option ``chain``) -> :class:`~ga_nas.estimator.chain.ChainedEstimator`;
    a ``.npz`` file -> :class:`~ga_nas.estimator.LookupTableEstimator`."""
    from ga_nas.estimator.chain import ChainedEstimator, is_chain
    from ga_nas.estimator.lookup import LookupTableEstimator
    from ga_nas.estimator.network import FrictionEstimator

    path = Path(path)
    if is_chain(path):
        return ChainedEstimator.load(path, reliability=reliability)
    if path.is_dir():
        return FrictionEstimator.load(path, reliability=reliability)
    if path.suffix.lower() == ".npz":
        return LookupTableEstimator.load(path, reliability=reliability)
    if not path.exists():
        raise ModelFileError(f"{path}: no such model folder or look-up table file")
    raise ModelFileError(
        f"{path}: neither a model folder (model.json + model.safetensors) nor a look-up table (.npz)"
    )



def read_for(estimator: BaseFrictionEstimator, data: str | os.PathLike[str], extra: tuple[str, ...] = (),
             *, labels: str = "measured") -> Any:
    """``data`` read for ``estimator`` (its :attr:`~BaseFrictionEstimator.required_columns` and
    ``extra``): a file that lacks a signal the estimator needs is refused first, with the
    estimator's reason (:meth:`~BaseFrictionEstimator.missing_columns_message`). ``labels``:
    as for :func:`~ga_nas.datasets.io.read_dataset` (``measured`` or ``exact``)."""
    from ga_nas.datasets.io import read_dataset

    columns = header_of(Path(data))
    if columns is not None:
        problem = estimator.missing_columns_message(columns, str(data))
        if problem:
            raise DataError(problem)
    return read_dataset(data, columns=list(dict.fromkeys([*estimator.required_columns, *extra])), labels=labels)


def header_of(path: Path) -> list[str] | None:
    """The column names of a CSV or Parquet file (``None`` where they cannot be read: then
    :func:`~ga_nas.datasets.io.read_dataset` says why)."""
    try:
        if path.suffix.lower() == ".csv":
            return [str(c) for c in pd.read_csv(path, nrows=0, encoding="utf-8-sig").columns]
        if path.suffix.lower() in (".parquet", ".pq"):
            import pyarrow.parquet as pq

            return [str(c) for c in pq.read_schema(path).names]
    except Exception:  # noqa: BLE001 - read_dataset reports a broken file
        return None
    return None


def split_of(estimator: BaseFrictionEstimator, dataset: Any) -> Any:
    """The split of ``dataset``'s rows for ``estimator`` (:func:`ga_nas.models.data_split.with_run_split`:
    the data's column, or the run's split that the network's model folder records)."""
    model_dir = getattr(estimator, "model_dir", None)
    if model_dir is None:  # a look-up table, or a network not read from a folder
        from ga_nas.models.data_split import FROM_DATA, DataSplit

        has = "split" in dataset.frame.columns
        return DataSplit(dataset.frame, FROM_DATA if has else None, "" if has else "it has no 'split' column")
    from ga_nas.models.data_split import with_run_split

    return with_run_split(dataset.frame, dataset.fingerprint, model_dir, estimator.metadata, str(dataset.path))


@dataclass(frozen=True)
class Evaluation:
    """One estimator's estimates and accuracy table on one selection of rows."""

    label: str
    estimator: BaseFrictionEstimator
    split: str | None
    filter: FilterSettings | None
    estimates: pd.DataFrame
    table: AccuracyTable
    #: the filter's lag and steady-state error per surface (:func:`ga_nas.estimator.lag.filter_lag`)
    lag: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        from ga_nas.estimator.lag import lag_summary

        lag = {} if self.lag is None else {"lag": {**self.lag, "summary": lag_summary(self.lag)}}
        return {
            "label": self.label,
            "estimator": self.estimator.describe(),
            "split": self.split or SPLIT_ALL,
            "rows": len(self.estimates),
            "reliable": int(self.estimates["reliable"].sum()),
            "filter": None if self.filter is None else self.filter.model_dump(),
            **self.table.to_dict(),
            **lag,
        }


def evaluate_estimator(
    estimator: BaseFrictionEstimator,
    frame: pd.DataFrame,
    *,
    split: str | None = "test",
    filter: FilterSettings | None = None,
    series: SeriesSpec = "auto",
    n_bins: int = 10,
    data_name: str = "data",
    label: str = "estimator",
) -> Evaluation:
    """Estimate the rows of ``split`` (the filter runs over those rows only, series by series,
    so that no estimate of another split leaks in) and tabulate the accuracy by utilisation;
    with a filter and a surface column, also the filter's lag (:mod:`ga_nas.estimator.lag`)."""
    from ga_nas.estimator.base import series_codes
    from ga_nas.estimator.lag import filter_lag, series_names

    rows = select_split(frame, split, data_name)
    estimates = estimator.predict(rows, filter=filter, series=series, data_name=data_name)
    table = accuracy_by_utilisation(rows, estimates, n_bins=n_bins, data_name=data_name)
    lag = None
    if filter is not None:
        codes = series_codes(rows, series, data_name)
        lag = filter_lag(rows, estimates, codes, names=series_names(rows, codes))
    return Evaluation(label, estimator, split, filter, estimates, table, lag)


# --------------------------------------------------------------------------- files


@dataclass(frozen=True)
class EstimateResult:
    """What :func:`estimate_file` wrote."""

    path: Path
    rows: int
    reliable: int
    accepted: int | None
    estimator: BaseFrictionEstimator


def estimate_file(
    model: str | os.PathLike[str],
    data: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    filter: FilterSettings | None = FilterSettings(),  # noqa: B008 - frozen settings
    series: SeriesSpec = "auto",
    force: bool = False,
) -> EstimateResult:
    """Estimate every row of ``data`` with the estimator at ``model`` and write the data's
    columns followed by the estimates (:data:`ESTIMATE_COLUMNS`, with a filter also
    :data:`FILTER_COLUMNS`) to ``out`` (``.csv`` or ``.parquet``)."""
    from ga_nas.datasets.io import format_of, frame_writer, write_atomic

    out = Path(out)
    fmt = check_output_file(out, force, format_of)
    estimator = load_estimator(model)
    dataset = read_for(estimator, data)
    frame = split_of(estimator, dataset).frame  # with the run's split column, for the run's own data
    added = [*ESTIMATE_COLUMNS, *(FILTER_COLUMNS if filter is not None else ())]
    clash = [c for c in added if c in frame.columns]
    if clash:
        raise DataError(f"{dataset.path}: already has column{'s' if len(clash) > 1 else ''} "
                        f"{', '.join(map(repr, clash))} that the estimates would overwrite")
    estimates = estimator.predict(frame, filter=filter, series=series, data_name=str(dataset.path))
    result = pd.concat([frame, estimates], axis=1)

    write_atomic({out: frame_writer(result, fmt)})
    accepted = int(estimates["accepted"].sum()) if filter is not None else None
    return EstimateResult(out, len(result), int(estimates["reliable"].sum()), accepted, estimator)


def evaluate_files(
    model: str | os.PathLike[str],
    data: str | os.PathLike[str],
    *,
    baseline: str | None = None,
    tyre: str | None = None,
    split: str | None = "test",
    filter: FilterSettings | None = FilterSettings(),  # noqa: B008 - frozen settings
    series: SeriesSpec = "auto",
    n_bins: int = 10,
    out: str | os.PathLike[str] | None = None,
    force: bool = False,
    labels: str = "measured",
) -> dict[str, Any]:
    """The accuracy report of the estimator at ``model`` on ``data`` (JSON-ready).

    ``baseline``: ``"lookup"`` (a look-up table built from ``tyre`` -- a .tir spec such as
    ``builtin:tvd3`` -- or from the tyre named in the data's sidecar) or the path of a saved
    estimator; its table goes under ``"baseline"``. ``labels``: score against the ``measured``
    labels or the ``exact`` ones (:func:`ga_nas.datasets.labels.with_labels`). ``out``: a folder to write
    ``accuracy.csv`` (every table, an ``estimator`` column naming each) and ``accuracy.png``
    into, and for time series (columns ``t`` and ``manoeuvre``) one figure per manoeuvre of the
    estimator's estimates (:mod:`ga_nas.estimator.timeseries`, Figs. 5.19-5.22); existing files
    are refused unless ``force``.
    """
    targets = _accuracy_targets(out, force)
    if baseline is not None and baseline != "lookup" and not Path(baseline).exists():
        raise ConfigError(f"{option('baseline')} {baseline!r}: give 'lookup' or the path of a saved estimator")
    if tyre is not None and baseline != "lookup":
        raise ConfigError(f"{option('tyre')} goes with {option('baseline')} lookup")

    estimator = load_estimator(model)
    dataset = read_for(estimator, data, ("alpha", "mu"), labels=labels)
    name = str(dataset.path)
    splits = split_of(estimator, dataset)
    frame = splits.frame
    select_split(frame, split, name, note=splits.note)  # a split the data lacks: refused before any work
    evaluations = {"estimator": evaluate_estimator(
        estimator, frame, split=split, filter=filter, series=series, n_bins=n_bins, data_name=name,
        label=str(model))}
    if baseline is not None:
        base = _baseline_estimator(baseline, tyre, dataset)
        missing = [c for c in base.required_columns if c not in dataset.frame.columns]
        if missing:
            raise DataError(f"{name}: missing column(s) {', '.join(map(repr, missing))} that the baseline needs")
        evaluations["baseline"] = evaluate_estimator(
            base, frame, split=split, filter=filter, series=series, n_bins=n_bins, data_name=name,
            label=baseline)

    report: dict[str, Any] = {
        "model": str(model),
        "data": name,
        "data_fingerprint": dataset.fingerprint,
        "splits": splits.describe(),
        **evaluations["estimator"].to_dict(),
    }
    if "baseline" in evaluations:
        report["baseline"] = {"kind": baseline if baseline == "lookup" else "file",
                              **evaluations["baseline"].to_dict()}
    if targets:
        from ga_nas.estimator.timeseries import plot_timeseries, timeseries_targets

        # Figs. 5.19-5.22: one time-series figure per manoeuvre, refused if present before anything is written
        rows = frame.loc[evaluations["estimator"].estimates.index]
        refuse_existing(timeseries_targets(rows, targets[0].parent).values(), force=force)
        tables = {ev.label if k == "estimator" else f"baseline: {ev.label}": ev.table for k, ev in evaluations.items()}
        targets[0].parent.mkdir(parents=True, exist_ok=True)
        write_csv(tables, targets[0])
        plot_accuracy(tables, targets[1], title=f"{Path(name).name}, split {split or SPLIT_ALL}: absolute error "
                                                  "by utilised friction (last bin includes |mu_u| >= 1)")
        targets += plot_timeseries(rows, evaluations["estimator"].estimates, targets[0].parent, title=Path(name).name)
        report["files"] = [str(p) for p in targets]
    return report


def _accuracy_targets(out: str | os.PathLike[str] | None, force: bool) -> list[Path]:
    """``accuracy.csv`` and ``accuracy.png`` in ``out``; refused if present unless ``force``."""
    if out is None:
        return []
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"{option('out')} {folder}: exists and is not a folder")
    targets = [folder / ACCURACY_CSV, folder / ACCURACY_PNG]
    refuse_existing(targets, force=force)
    return targets


def build_lookup_file(
    tyre: str,
    out: str | os.PathLike[str],
    *,
    settings: LookupSettings | None = None,
    force: bool = False,
) -> Any:
    """Build the look-up table of ``tyre`` (a .tir spec) and save it to ``out`` (``.npz``)."""
    from ga_nas.estimator.lookup import LookupTableEstimator

    out = Path(out)
    if out.suffix != ".npz":
        raise ConfigError(f"{option('out')} {out}: a look-up table is written as a .npz file")
    refuse_existing([out], force=force)
    table = LookupTableEstimator.build(tyre, settings)
    table.save(out, overwrite=force)
    return table


def _baseline_estimator(baseline: str, tyre: str | None, dataset: Any) -> BaseFrictionEstimator:
    if baseline != "lookup":
        return load_estimator(baseline)
    from ga_nas.estimator.lookup import LookupTableEstimator

    frame = dataset.frame
    camber = "gamma" in frame.columns and bool((frame["gamma"] != 0).any())
    settings = LookupSettings(camber=camber)
    if tyre is not None:
        return LookupTableEstimator.build(tyre, settings)
    return LookupTableEstimator.build(sidecar_tyre(dataset), settings)


def sidecar_tyre(dataset: Any) -> Any:
    """The tyre model a dataset was made with, from its sidecar: the spec's ``tyre`` section
    (tyre datasets) or the tyre description (manoeuvre datasets record the vehicle's tyre)."""
    from ga_nas.datasets.sidecar import DatasetSidecar

    sidecar = DatasetSidecar.of(dataset.meta, source=f"{dataset.path}: sidecar")
    spec = sidecar.tyre_spec if sidecar is not None else None
    if spec:
        from pydantic import TypeAdapter, ValidationError

        from ga_nas.config.tyres import TyreSpec
        from ga_nas.datasets.make import build_tyre

        try:
            return build_tyre(TypeAdapter(TyreSpec).validate_python(spec)).model
        except ValidationError as exc:
            raise ConfigError(
                f"{dataset.path}: the sidecar's spec.tyre is not a valid tyre spec ({exc.errors()[0]['msg']})"
            ) from None
    described = sidecar.tyre if sidecar is not None else None
    if isinstance(described, Mapping) and described.get("kind") == "magic_formula" and described.get("tir"):
        from ga_nas.tyres import MagicFormula

        return MagicFormula.from_tir(
            described["tir"],
            limit_checks=bool(described.get("limit_checks", True)),
            scale_lmux=bool(described.get("scale_lmux", False)),
            residuals=str(described.get("residuals", "mfeval")),
            utilisation=str(described.get("utilisation", "resultant")),  # before it was recorded: resultant
        )
    raise ConfigError(
        f"{option('baseline')} lookup: {dataset.path} has no sidecar naming its tyre; give the tyre with "
        f"{option('tyre')}, e.g. {option('tyre')} builtin:tvd3"
    )





__all__ = [
    "ACCURACY_CSV",
    "ACCURACY_PNG",
    "EstimateResult",
    "Evaluation",
    "build_lookup_file",
    "estimate_file",
    "evaluate_estimator",
    "evaluate_files",
    "header_of",
    "load_estimator",
    "read_for",
    "sidecar_tyre",
    "split_of",
]
