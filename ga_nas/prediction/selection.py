"""Which rows and which output file: the choices every evaluation and prediction makes first.

:func:`select_split` picks the rows of a split (a split the data lacks is refused, naming the
splits it has); :func:`check_output_file` refuses an output file that cannot be written as asked
before anything is computed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from ga_nas.atomic import refuse_existing
from ga_nas.columns import SPLITS
from ga_nas.errors import ConfigError, DataError, option

#: The ``split`` that selects every row.
SPLIT_ALL = "all"


def select_split(frame: pd.DataFrame, split: str | None, data_name: str = "data", *, note: str = "") -> pd.DataFrame:
    """The rows of ``split`` (train, val, test); ``None`` or ``"all"``: every row.

    A split the data lacks is a :class:`DataError` naming the splits it has; ``note`` says why
    a frame without a ``split`` column has none (:attr:`ga_nas.models.data_split.DataSplit.note`).
    """
    if split is None or split == SPLIT_ALL:
        return frame
    if split not in SPLITS:
        raise ConfigError(f"{option('split')} {split!r}: allowed are {', '.join(SPLITS)} and {SPLIT_ALL}")
    if "split" not in frame.columns:
        raise DataError(
            f"{data_name}: has no rows of split {split!r} to evaluate ({note or 'it has no split column'}); "
            f"to evaluate every row, choose {SPLIT_ALL!r} for {option('split')}"
        )
    labels = frame["split"]
    rows = frame[labels == split]
    if rows.empty:
        has = {name: int((labels == name).sum()) for name in SPLITS}
        listed = ", ".join(f"{name} {n}" for name, n in has.items() if n) or "none"
        choices = [repr(n) for n in (*(n for n in SPLITS if has[n]), SPLIT_ALL)]
        raise DataError(
            f"{data_name}: no rows labelled {split!r} in its 'split' column (rows per split: {listed}); "
            f"choose {', '.join(choices[:-1])} or {choices[-1]} for {option('split')}"
        )
    return rows


def check_output_file(out: Path, force: bool, format_of: Any) -> str:
    """The format of a new data file ``out``; refused if it is a folder, exists without ``force``, or has no folder."""
    fmt = format_of(out)  # DataError for an unknown suffix
    if out.is_dir():
        raise ConfigError(f"{option('out')} {out}: is a folder; give a .csv or .parquet file")
    refuse_existing([out], force=force)
    if not out.parent.is_dir():
        raise ConfigError(f"{option('out')} {out}: the folder {out.parent} does not exist")
    return fmt


__all__ = ["SPLIT_ALL", "check_output_file", "select_split"]
