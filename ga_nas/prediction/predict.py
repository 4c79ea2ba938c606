"""``ga-nas predict``: a saved network's outputs for every row of a data file.

The network is read from its folder (``model.json`` + ``model.safetensors``, as ``ga-nas
export`` and ``ga-nas train`` write it; nothing is unpickled). Its input columns must be
in the data, numeric and finite; derived inputs (``Fy_Fz = Fy / Fz`` and the like,
:data:`ga_nas.columns.DERIVED`) are computed from their base columns. The output file
holds the data's columns followed by one column ``<output>_hat`` per network output, in the
output's original units.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.errors import DataError

#: The suffix of a predicted column: ``y`` -> ``y_hat``.
PREDICTION_SUFFIX = "_hat"


@dataclass(frozen=True)
class PredictResult:
    """What :func:`predict_file` wrote; ``split_source``: where the output's ``split`` column
    came from (``"data"``, ``"run"``: the model's run split of this data, or ``None``: no such column)."""

    path: Path
    rows: int
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    split_source: str | None = None


def load_model(path: str | os.PathLike[str]) -> tuple[Any, dict[str, Any]]:
    """The network at ``path`` (a model folder) and its ``model.json`` document.

    A signal that ga-nas knows (:data:`ga_nas.columns.COLUMNS`) must carry its unit
    (``Mz`` in ``N m``, not ``kN m``): :class:`~ga_nas.errors.ModelFileError` otherwise; other
    names may have any unit.
    """
    from ga_nas.columns import COLUMNS
    from ga_nas.errors import ModelFileError
    from ga_nas.models import MODEL_JSON, load_network_with_metadata

    if (Path(path) / "chain.json").is_file() and not (Path(path) / MODEL_JSON).exists():
        raise ModelFileError(f"{path}: a chain of two networks (chain.json), not one network; estimate with it "
                             "(ga-nas estimate, ga-nas evaluate), or predict with each part (first/, second/)")
    network, doc = load_network_with_metadata(path)
    for group in ("inputs", "outputs"):
        for i, item in enumerate(doc[group]):
            col = COLUMNS.get(item["name"])
            if col is not None and item.get("unit", "") != col.unit:
                raise ModelFileError(
                    f"{Path(path) / MODEL_JSON}: {group}[{i}] {item['name']!r} has unit {item.get('unit', '')!r}, "
                    f"but ga-nas measures {item['name']} in {col.unit!r}"
                )
    return network, doc


def predict_frame(network: Any, frame: pd.DataFrame, data_name: str = "data") -> pd.DataFrame:
    """The network's outputs for every row of ``frame``: columns ``<output>_hat``, same index.

    Warns (:class:`ga_nas.models.ranges.InputRangeWarning`, one per column) for inputs far
    outside the range the network was trained on; the outputs are the same either way.
    """
    from ga_nas.columns import with_derived
    from ga_nas.models.ranges import warn_outside_training_range

    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"predict_frame: frame must be a pandas DataFrame with the network's input columns; "
                        f"got {type(frame).__name__}")
    arch = network.architecture
    try:
        frame = with_derived(frame, arch.inputs)
    except DataError as exc:
        raise DataError(f"{data_name}: {exc.raw_message}") from None
    missing = [c for c in arch.inputs if c not in frame.columns]
    if missing:
        raise DataError(f"{data_name}: missing input column(s) {', '.join(map(repr, missing))} of the network")
    x = frame[list(arch.inputs)].to_numpy(dtype=np.float64)
    warn_outside_training_range(network, x, data_name)
    y = network.predict(x)
    return pd.DataFrame({f"{name}{PREDICTION_SUFFIX}": y[:, i] for i, name in enumerate(arch.outputs)},
                        index=frame.index)


def _check_output(out: Path, force: bool) -> str:
    from ga_nas.datasets.io import format_of
    from ga_nas.prediction.selection import check_output_file

    return check_output_file(out, force, format_of)


def predict_file(
    model: str | os.PathLike[str],
    data: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    force: bool = False,
) -> PredictResult:
    """Predict every row of ``data`` with the network at ``model``; write the data's columns and
    the predictions to ``out`` (``.csv`` or ``.parquet``, atomically; an existing file only with
    ``force``). For the data of the model's own run, recognised by its fingerprint, without a
    ``split`` column, the run's split of every row is added as one
    (:func:`ga_nas.models.data_split.with_run_split`)."""
    from ga_nas.columns import base_columns
    from ga_nas.datasets.io import frame_writer, read_dataset, write_atomic
    from ga_nas.models.data_split import with_run_split

    out = Path(out)
    fmt = _check_output(out, force)
    network, doc = load_model(model)
    arch = network.architecture
    dataset = read_dataset(data, columns=base_columns(arch.inputs))
    split = with_run_split(dataset.frame, dataset.fingerprint, Path(model), doc, str(dataset.path))
    predictions = predict_frame(network, split.frame, str(dataset.path))
    clash = [c for c in predictions.columns if c in split.frame.columns]
    if clash:
        raise DataError(f"{dataset.path}: already has column(s) {', '.join(map(repr, clash))} that the "
                        "predictions would overwrite")
    result = pd.concat([split.frame, predictions], axis=1)

    write_atomic({out: frame_writer(result, fmt)})
    return PredictResult(out, len(result), tuple(arch.inputs), tuple(arch.outputs), split.source)
