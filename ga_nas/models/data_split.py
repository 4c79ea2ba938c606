"""The run's split of its data, carried by an exported model: which rows were train, val and test.

A run that makes its own split (a random or by-value ``data.split``) writes the split of every
row of its data into its run directory (``split.csv``, :class:`ga_nas.datasets.splits.RowSplit`);
the export copies it into the model folder and names it in ``model.json``::

    "data_split": {"file": "split.csv", "data_fingerprint": "<the run's data fingerprint>",
                   "rows": <rows of the data>, "counts": {"train": ..., "val": ..., "test": ...}}

``split.csv`` is one of the files whose SHA-256 ``model.json`` records. :func:`with_run_split`
gives ``predict``, ``evaluate`` and ``estimate`` the split of their data:

- the data's own ``split`` column when it has one (a warning if it disagrees with the run's split
  of the same data);
- else, for the run's own data (recognised by its fingerprint), the run's split from
  ``split.csv``: a ``split`` column is added (empty for rows the run left out);
- else none: ``evaluate`` then refuses a ``split`` other than ``all``, saying why.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.columns import SPLITS
from ga_nas.datasets.splits import RowSplit
from ga_nas.errors import DataError, GaNasWarning, ModelFileError
from ga_nas.models.integrity import FILES_KEY, sha256_hex

#: The split table's file name in a model folder.
SPLIT_CSV = "split.csv"
#: The key of ``model.json`` that describes it.
DATA_SPLIT_KEY = "data_split"

#: Where the split of a data frame came from (:attr:`DataSplit.source`).
FROM_DATA, FROM_RUN = "data", "run"


class SplitMismatchWarning(GaNasWarning):
    """The data's own split column differs from the split the model's run made of the same data."""


@dataclass(frozen=True)
class DataSplit:
    """A frame with the split it is known by.

    ``frame``: the data, with a ``split`` column where one is known; ``source``:
    :data:`FROM_DATA` (the data's column), :data:`FROM_RUN` (the model's run, ``split.csv``)
    or ``None``; ``note``: what the data lacks, for a message that refuses a split.
    """

    frame: pd.DataFrame
    source: str | None
    note: str = ""

    def describe(self) -> dict[str, Any]:
        """JSON-ready: the source and the rows per split."""
        counts = None
        if "split" in self.frame.columns:
            labels = self.frame["split"].to_numpy(dtype=object)
            counts = {name: int(np.count_nonzero(labels == name)) for name in SPLITS}
        return {"source": self.source, "rows": counts}


def data_split_entry(row_split: RowSplit, fingerprint: str | None) -> dict[str, Any]:
    """``model.json``'s ``data_split`` for ``row_split`` of the data with ``fingerprint``."""
    return {
        "file": SPLIT_CSV,
        "data_fingerprint": fingerprint,
        "rows": row_split.n_rows,
        "counts": row_split.counts(),
        "meaning": "the split of every row of the run's data (row: its position in the data, from 0; an empty "
                   "split: a row the run left out); predict, evaluate and estimate use it for data with this "
                   "fingerprint and no split column of its own",
    }


def with_run_split(frame: pd.DataFrame, fingerprint: str, model_dir: Path | None, doc: Mapping[str, Any] | None,
                   data_name: str = "data") -> DataSplit:
    """The split of ``frame`` (the whole data file as read, with its ``fingerprint``) for the
    model in ``model_dir`` whose ``model.json`` is ``doc`` (see the module docstring)."""
    entry = (doc or {}).get(DATA_SPLIT_KEY)
    entry = entry if isinstance(entry, Mapping) else None
    same_data = entry is not None and entry.get("data_fingerprint") == fingerprint
    if "split" in frame.columns:
        if same_data and model_dir is not None:
            _warn_if_different(frame, _read_split(model_dir, doc or {}, entry, len(frame)), data_name)
        return DataSplit(frame, FROM_DATA)
    if same_data and model_dir is not None:
        recorded = _read_split(model_dir, doc or {}, entry, len(frame))
        return DataSplit(frame.assign(split=recorded.column()), FROM_RUN)
    note = "it has no 'split' column"
    if entry is not None:
        note += (f", and it is not the data the model's run split (fingerprint {fingerprint[:12]}..., the run's "
                 f"{str(entry.get('data_fingerprint'))[:12]}...)")
    elif doc is not None:
        note += ", and the model records no split of its run's data"
    return DataSplit(frame, None, note)


def _read_split(model_dir: Path, doc: Mapping[str, Any], entry: Mapping[str, Any], n_rows: int) -> RowSplit:
    name = entry.get("file", SPLIT_CSV)
    path = model_dir / str(name)
    if not isinstance(name, str) or "/" in name or "\\" in name or name in ("", ".", ".."):
        raise ModelFileError(f"{model_dir / 'model.json'}: {DATA_SPLIT_KEY}.file {name!r} must be a file of the folder")
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ModelFileError(f"{path}: missing; model.json's {DATA_SPLIT_KEY} names it (export the network again)") from None
    recorded = (doc.get(FILES_KEY) or {}).get(name)
    if recorded is not None and sha256_hex(data) != recorded:
        raise ModelFileError(f"{path}: its SHA-256 is {sha256_hex(data)[:16]}..., model.json records "
                             f"{str(recorded)[:16]}...; the file was changed after ga-nas wrote it")
    try:
        split = RowSplit.from_csv(data.decode("utf-8"), source=str(path))
    except (DataError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{path}: {exc}") from None
    if split.n_rows != n_rows:
        raise ModelFileError(f"{path}: holds {split.n_rows} rows, the data {n_rows}")
    return split


def _warn_if_different(frame: pd.DataFrame, recorded: RowSplit, data_name: str) -> None:
    own = frame["split"].to_numpy(dtype=object)
    used = recorded.labels != ""
    differ = int(np.count_nonzero(own[used] != recorded.labels[used]))
    if differ:
        warnings.warn(
            f"{data_name}: its split column differs from the split the model's run made of this data in {differ} "
            f"of {int(used.sum())} rows; the data's own column is used",
            SplitMismatchWarning,
            stacklevel=3,
        )


__all__ = ["DATA_SPLIT_KEY", "FROM_DATA", "FROM_RUN", "SPLIT_CSV", "DataSplit", "SplitMismatchWarning",
           "data_split_entry", "with_run_split"]
