"""Reading datasets (generated or users' own), their fingerprint, and atomic file writes.

Every command that consumes data (train, run, estimate, ``dataset info``) loads it through
:func:`read_dataset`, which refuses what would otherwise fail later or silently train on
garbage: a missing or unparsable file, an empty one, repeated column names (read from the
file's header, which pandas would rename silently), missing columns, text or NaN/inf in a used
column, and split labels other than train/val/test.

Files are CSV (``.csv``) or Parquet (``.parquet``, ``.pq``), chosen by the suffix. A JSON
sidecar ``<stem>.json`` next to the file, written by ``ga-nas dataset make``, is read into
``Dataset.sidecar`` when present (:mod:`ga_nas.datasets.sidecar`).
"""

from __future__ import annotations

import hashlib
import json
import struct
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.atomic import write_all
from ga_nas.columns import COLUMNS, LABEL_COLUMNS, SPLITS, unit_of
from ga_nas.datasets.sidecar import SIDECAR_SCHEMA, DatasetSidecar, read_sidecar, sidecar_path
from ga_nas.datasets.splits import check_split_column, split_sizes
from ga_nas.errors import DataError

_FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}

# Exact float parsing, so that a CSV round trip keeps the data (and its fingerprint): the
# default from pandas 3 on, an option (deprecated since) before.
_EXACT_FLOATS: dict[str, Any] = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


@dataclass(frozen=True, eq=False)
class Dataset:
    """A validated dataset.

    ``path``: the file read; ``frame``: its rows (all columns, index 0..n-1); ``sidecar``:
    the sidecar written by ``dataset make`` (``None`` for a file without one); ``fingerprint``:
    :func:`fingerprint` of ``frame``.
    """

    path: Path
    frame: pd.DataFrame
    sidecar: DatasetSidecar | None = None
    fingerprint: str = ""

    @property
    def meta(self) -> Mapping[str, Any]:
        """The sidecar's JSON document (``{}`` without a sidecar), for code that reads its keys."""
        return self.sidecar if self.sidecar is not None else {}

    @property
    def utilisation(self) -> str | None:
        """The ``mu_u`` definition the sidecar records for the data's tyre (``None``: not recorded)."""
        return self.sidecar.utilisation if self.sidecar is not None else None

    @property
    def format(self) -> str:
        """``"csv"`` or ``"parquet"``."""
        return _FORMATS[self.path.suffix.lower()]

    @property
    def split_sizes(self) -> dict[str, int] | None:
        """Rows per split label, or ``None`` if the data has no ``split`` column."""
        if "split" not in self.frame.columns:
            return None
        return split_sizes(self.frame["split"])

    def rows(self, split: str) -> pd.DataFrame:
        """The rows labelled ``split`` (train, val or test); needs a ``split`` column."""
        if split not in SPLITS:
            raise ValueError(f"split must be one of {', '.join(SPLITS)}; got {split!r}")
        if "split" not in self.frame.columns:
            raise DataError(f"{self.path}: has no 'split' column to select {split!r} rows by")
        return self.frame[self.frame["split"] == split]


# --------------------------------------------------------------------------- fingerprint


def column_kind(values: pd.Series) -> str:
    """``"number"`` (any integer or float dtype), ``"bool"`` or ``"text"`` (anything else)."""
    if pd.api.types.is_bool_dtype(values):
        return "bool"
    if pd.api.types.is_numeric_dtype(values):
        return "number"
    return "text"


def fingerprint(frame: pd.DataFrame) -> str:
    """SHA-256 (hex) of the data of ``frame`` in a canonical form.

    Covered: the number of rows and columns, the column names in order, each column's kind
    (:func:`column_kind`) and its values in row order. Numbers are hashed as little-endian
    float64 with ``-0.0`` taken as ``0.0`` and one NaN, so an integer column and a float column
    of the same values agree (integers beyond 2**53 lose their low bits). Text is hashed as
    UTF-8, with missing values distinct from any string. Not covered: the index, dtype details
    within a kind (int32 vs float64, object vs category), and metadata.

    The same data therefore gives the same fingerprint across runs, platforms, and CSV or
    Parquet round trips (CSV read back by :func:`read_dataset`, which parses floats exactly).
    """
    h = hashlib.sha256(b"ga-nas fingerprint v1\n")
    h.update(struct.pack("<QQ", len(frame), frame.shape[1]))
    for name in frame.columns:
        values = frame[name]
        kind = column_kind(values)
        _update_text(h, str(name))
        _update_text(h, kind)
        if kind == "number":
            arr = values.to_numpy(dtype=np.float64, na_value=np.nan)
            arr = np.where(arr == 0.0, 0.0, arr)  # -0.0 -> 0.0
            arr[np.isnan(arr)] = np.nan
            h.update(arr.astype("<f8", copy=False).tobytes())
        elif kind == "bool":
            h.update(values.to_numpy(dtype=np.uint8, na_value=2).tobytes())
        else:
            codes, uniques = pd.factorize(values.astype(object), use_na_sentinel=True)
            h.update(struct.pack("<Q", len(uniques)))
            for value in uniques:
                _update_text(h, str(value))
            h.update(codes.astype("<i8", copy=False).tobytes())
    return h.hexdigest()


def _update_text(h: Any, text: str) -> None:
    data = text.encode("utf-8")
    h.update(struct.pack("<Q", len(data)))
    h.update(data)


# --------------------------------------------------------------------------- reading


def format_of(path: str | Path) -> str:
    """``"csv"`` or ``"parquet"`` by the suffix of ``path``; :class:`DataError` otherwise."""
    suffix = Path(path).suffix.lower()
    if suffix not in _FORMATS:
        raise DataError(
            f"{path}: unsupported file type {suffix or '(no suffix)'!r}; datasets are .csv, .parquet or .pq files"
        )
    return _FORMATS[suffix]


def _read_frame(path: Path) -> pd.DataFrame:
    fmt = format_of(path)
    if not path.exists():
        raise DataError(f"{path}: no such dataset file")
    if not path.is_file():
        raise DataError(f"{path}: is not a file")
    if path.stat().st_size == 0:
        raise DataError(f"{path}: the file is empty")
    try:
        _refuse_repeated_names(path, _header_names(path, fmt))
        if fmt == "csv":
            return pd.read_csv(
                path,
                dtype={name: str for name in LABEL_COLUMNS},
                encoding="utf-8-sig",  # spreadsheet exports often start with a byte-order mark
                low_memory=False,
                **_EXACT_FLOATS,
            )
        return pd.read_parquet(path)
    except DataError:
        raise
    except pd.errors.EmptyDataError:
        raise DataError(f"{path}: the file holds no data") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: not a readable CSV file: {exc}".rstrip()) from None
    except OSError as exc:
        raise DataError(f"{path}: cannot be read: {exc}") from None
    except Exception as exc:  # pyarrow raises its own types for broken Parquet files
        if fmt == "parquet":
            raise DataError(f"{path}: not a readable Parquet file: {exc}") from None
        raise


def _header_names(path: Path, fmt: str) -> list[str]:
    """The column names as the file spells them. pandas' CSV reader renames a repeated name
    (the second ``Fy`` becomes ``Fy.1``), and pyarrow refuses to read one from Parquet, so both
    are read from the header itself: the CSV's first row, the Parquet schema."""
    if fmt == "csv":
        header = pd.read_csv(path, header=None, nrows=1, dtype=str, encoding="utf-8-sig", keep_default_na=False)
        return [str(v) for v in header.iloc[0].tolist()] if len(header) else []
    import pyarrow.parquet as pq

    return [str(name) for name in pq.read_schema(path).names]


def _refuse_repeated_names(path: Path, names: Sequence[str]) -> None:
    positions: dict[str, list[int]] = {}
    for i, name in enumerate(names):
        if name.strip():  # empty header cells get distinct names ("Unnamed: 3")
            positions.setdefault(name, []).append(i + 1)
    repeated = {name: where for name, where in positions.items() if len(where) > 1}
    if repeated:
        shown = "; ".join(f"{name!r} (columns {', '.join(map(str, where))})" for name, where in repeated.items())
        raise DataError(f"{path}: column names must be unique; repeated: {shown}; rename or remove the copies")


def _row_ref(path: Path, row: int) -> str:
    """How a message points at data row ``row`` (0-based): with the CSV line number too."""
    if format_of(path) == "csv":
        return f"row {row} (line {row + 2} of the file)"
    return f"row {row}"


def _check_numeric(path: Path, frame: pd.DataFrame, name: str) -> None:
    values = frame[name]
    if pd.api.types.is_bool_dtype(values) or not pd.api.types.is_numeric_dtype(values):
        parsed = pd.to_numeric(values, errors="coerce")
        bad = parsed.isna() & values.notna()
        if pd.api.types.is_bool_dtype(values) or not bad.any():
            raise DataError(f"{path}: column {name!r} must be numeric; it holds {values.dtype} values")
        rows = np.flatnonzero(bad.to_numpy())
        raise DataError(
            f"{path}: column {name!r} must be numeric; {len(rows)} values are not numbers, "
            f"first at {_row_ref(path, int(rows[0]))}: {values.iloc[rows[0]]!r}"
        )
    arr = values.to_numpy(dtype=np.float64, na_value=np.nan)
    finite = np.isfinite(arr)
    if not finite.all():
        rows = np.flatnonzero(~finite)
        raise DataError(
            f"{path}: column {name!r} must hold finite numbers; {len(rows)} values are NaN, inf or empty, "
            f"first at {_row_ref(path, int(rows[0]))}: {_as_written(path, frame, name, int(rows[0]), arr[rows[0]])}"
        )


def _as_written(path: Path, frame: pd.DataFrame, name: str, row: int, value: float) -> str:
    """A cell as the file holds it: in a CSV file the text (``'n/a'``, ``''``, ``'NaN'``), which
    the reader took for a missing number, read again for the message; in Parquet the value."""
    if format_of(path) != "csv":
        return str(value)
    column = frame.columns.get_loc(name)
    if not isinstance(column, int):
        return str(value)
    try:
        raw = pd.read_csv(path, usecols=[column], dtype=str, keep_default_na=False, encoding="utf-8-sig",
                          skiprows=range(1, row + 1), nrows=1)
        return repr(str(raw.iloc[0, 0]))
    except (OSError, ValueError, IndexError, pd.errors.ParserError):
        return str(value)


def _used_columns(frame: pd.DataFrame, columns: Sequence[str] | None) -> list[str]:
    """The columns checked for numbers: those asked for, else every column that ga-nas knows
    as numeric and every other column of a numeric dtype."""
    if columns is not None:
        return [c for c in columns if c not in LABEL_COLUMNS]
    used = []
    for name in frame.columns:
        if name in LABEL_COLUMNS:
            continue
        if name in COLUMNS or column_kind(frame[name]) != "text":
            used.append(name)
    return used


def read_dataset(path: str | Path, *, columns: Sequence[str] | None = None, labels: str = "measured") -> Dataset:
    """Read and validate a dataset file.

    Parameters
    ----------
    path: a ``.csv``, ``.parquet`` or ``.pq`` file.
    columns: the columns the caller will use. Each must be present; each (other than the
        label columns ``split``, ``manoeuvre``, ``wheel``) must be numeric and finite. Without
        ``columns``, every numeric column and every column ga-nas knows as numeric is checked.

    labels: ``measured`` (the labels as they are) or ``exact`` (each ``<label>_exact`` column in
        place of its label, :func:`ga_nas.datasets.labels.with_labels`; the fingerprint stays
        that of the file's rows).

    A ``split`` column, if present, may hold only train, val and test. Errors are
    :class:`DataError` naming the file, the column, the count of bad values and the first bad
    row (0-based; for CSV also the line of the file).
    """
    path = Path(path)
    frame = _read_frame(path)
    if frame.shape[1] == 0 or len(frame) == 0:
        raise DataError(f"{path}: holds no rows" + ("" if frame.shape[1] else " and no columns"))
    frame.columns = [str(c) for c in frame.columns]
    duplicated = sorted({c for c in frame.columns if list(frame.columns).count(c) > 1})
    if duplicated:
        raise DataError(f"{path}: column names must be unique; repeated: {', '.join(duplicated)}")
    if columns is not None:
        missing = [c for c in columns if c not in frame.columns]
        if missing:
            hint = ""
            if frame.shape[1] == 1 and ";" in frame.columns[0]:
                hint = "; the file seems to separate its columns by ';' - ga-nas reads comma-separated files"
            raise DataError(
                f"{path}: missing column{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))}; "
                f"the file has {', '.join(frame.columns)}{hint}"
            )
    for name in _used_columns(frame, columns):
        _check_numeric(path, frame, name)
        # one dtype for numbers, whichever way the file spelt them (4000 or 4000.0)
        if frame[name].dtype != np.float64:
            frame[name] = frame[name].astype(np.float64)
    if "split" in frame.columns:
        frame["split"] = check_split_column(frame["split"], source=str(path))
    frame = frame.reset_index(drop=True)
    digest = fingerprint(frame)
    if labels != "measured":
        from ga_nas.datasets.labels import with_labels

        frame = with_labels(frame, labels, source=str(path))
    return Dataset(path=path, frame=frame, sidecar=read_sidecar(path), fingerprint=digest)


# --------------------------------------------------------------------------- summaries


def _finite_or_none(value: Any) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if np.isfinite(value) else None


def column_summary(frame: pd.DataFrame) -> dict[str, dict[str, Any]]:
    """Per column: ``unit`` (``""`` if unknown), ``kind``, ``dtype`` and, for numbers, ``min``
    and ``max`` (``None`` for text or where not finite)."""
    summary: dict[str, dict[str, Any]] = {}
    for name in frame.columns:
        values = frame[name]
        kind = column_kind(values)
        entry: dict[str, Any] = {"unit": unit_of(name), "kind": kind, "dtype": str(values.dtype)}
        if kind == "number":
            entry["min"] = _finite_or_none(values.min())
            entry["max"] = _finite_or_none(values.max())
        else:
            entry["min"] = entry["max"] = None
        summary[name] = entry
    return summary


def describe_dataset(dataset: Dataset) -> dict[str, Any]:
    """A JSON-ready summary: path, format, rows, columns (unit, kind, dtype, min, max), split
    sizes (``None`` without a ``split`` column), fingerprint, and what the sidecar says, with
    ``fingerprint_matches`` telling whether the file still holds the data it was made with."""
    made = dataset.sidecar
    sidecar = None
    if made is not None:
        sidecar = {
            "path": str(sidecar_path(dataset.path)),
            "name": made.name,
            "seed": made.seed,
            "ga_nas_version": made.ga_nas_version,
            "spec_file": made.spec_file,
            "fingerprint": made.fingerprint,
            "fingerprint_matches": made.fingerprint == dataset.fingerprint,
        }
    return {
        "path": str(dataset.path),
        "format": dataset.format,
        "rows": len(dataset.frame),
        "columns": column_summary(dataset.frame),
        "splits": dataset.split_sizes,
        "fingerprint": dataset.fingerprint,
        "sidecar": sidecar,
    }


# --------------------------------------------------------------------------- atomic writes


def frame_writer(frame: pd.DataFrame, fmt: str) -> Callable[[Path], None]:
    """Writes ``frame`` (no index) as ``fmt`` (``"csv"`` or ``"parquet"``) to a path given later:
    a file writer for :func:`write_atomic`. The files that derive from a dataset (predictions,
    estimates) are written with it; ``dataset make`` writes through Arrow (faster CSV)."""

    def write(path: Path) -> None:
        if fmt == "parquet":
            frame.to_parquet(path, index=False)
        else:
            frame.to_csv(path, index=False)

    return write


def write_atomic(files: Mapping[Path, Callable[[Path], None]]) -> None:
    """Write several files all-or-nothing (see :func:`ga_nas.atomic.write_all`)."""
    write_all(files)


def json_text(data: Any) -> str:
    """Strict JSON (no NaN/inf), indented, with a final newline."""
    return json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False) + "\n"


__all__ = [
    "SIDECAR_SCHEMA",
    "Dataset",
    "column_kind",
    "column_summary",
    "describe_dataset",
    "fingerprint",
    "format_of",
    "json_text",
    "read_dataset",
    "sidecar_path",
    "write_atomic",
]
