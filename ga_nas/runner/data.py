"""The data of a run: read (or generate) once, filter, split, and hand to the trainers."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.config.run import ColumnSplit, DataConfig
from ga_nas.config.splits import ByValueSplit
from ga_nas.errors import ConfigError, DataError


@dataclass(frozen=True)
class RunData:
    """The training data of a run and where it came from.

    ``training`` is a :class:`ga_nas.training.TrainingData` with all candidate inputs;
    ``fingerprint`` identifies the source data (file or generated frame) for resume checks;
    ``utilisation`` is the ``mu_u`` definition its sidecar records (``None``: not recorded);
    ``digest`` the source data's :func:`~ga_nas.datasets.digest.data_digest` (for a resume on
    another machine); ``tolerated``, after a resume's data check, what it tolerated
    (a :class:`~ga_nas.datasets.digest.DigestComparison`; ``None``: the data are the run's to the bit);
    ``row_split``: the split of every row of the source data
    (:class:`ga_nas.datasets.splits.RowSplit`) where the run made it (a random or by-value
    ``data.split``), ``None`` where the data's own column gave it.
    """

    training: Any
    fingerprint: str
    source: str
    n_rows: dict[str, int]
    utilisation: str | None = None
    digest: Any = None
    tolerated: Any = None
    row_split: Any = None

    def adopting(self, fingerprint: str, tolerated: Any) -> RunData:
        """This data under the run's own ``fingerprint`` (a resume that found it the run's data
        within a tolerance: checkpoints, kept networks and records keep naming the run's data)."""
        from dataclasses import replace

        training = replace(self.training, fingerprint=fingerprint)
        return replace(self, training=training, fingerprint=fingerprint, tolerated=tolerated)


def load_run_data(config: DataConfig, *, seed: int, config_dir: Path | None = None,
                  data_cache: Path | None = None) -> RunData:
    """Read or generate the data of ``config``, keep the rows ``where`` selects, label the splits.

    ``data_cache``: a folder of generated datasets (:class:`ga_nas.datasets.cache.DatasetCache`):
    data generated once for a spec is read back from it (the same frame, checked by its
    fingerprint), as the runs of a study do."""
    from ga_nas.columns import base_columns, with_derived
    from ga_nas.datasets.digest import data_digest
    from ga_nas.datasets.io import fingerprint as frame_fingerprint
    from ga_nas.datasets.io import read_dataset
    from ga_nas.datasets.splits import RowSplit, check_split_column, split_labels
    from ga_nas.training import TrainingData

    needed = base_columns([*config.inputs, *config.outputs, *config.where])
    split = config.split
    if isinstance(split, ColumnSplit):
        needed.append(split.column)
    elif isinstance(split, ByValueSplit):
        needed.append(split.column)
    needed = list(dict.fromkeys(needed))

    if config.path is not None:
        if not Path(config.path).is_file():
            raise DataError(f"data.path: {config.path}: no such file")
        dataset = read_dataset(config.path, columns=needed)
        frame, fingerprint, source = dataset.frame, dataset.fingerprint, str(config.path)
        utilisation = dataset.utilisation
    else:
        frame, utilisation = _generated(config, needed, data_cache)
        fingerprint, source = frame_fingerprint(frame), f"data.generate ({config.generate.name})"

    digest = data_digest(frame)
    n_source = len(frame)
    source_rows = np.arange(n_source)  # the row of the source data of each row kept
    frame, kept = _where(frame, config.where, source)
    frame = with_derived(frame, config.inputs)
    source_rows = source_rows[kept]
    if config.every > 1:
        frame = frame.iloc[:: config.every].reset_index(drop=True)
        source_rows = source_rows[:: config.every]
    row_split = None
    if isinstance(split, ColumnSplit):
        labels = check_split_column(frame[split.column])
    else:  # fractions (seeded by the run's seed) or by value: recorded, row by row of the source
        labels = split_labels(frame, split, seed=seed)
        every_row = np.full(n_source, "", dtype=object)
        every_row[source_rows] = labels
        row_split = RowSplit(every_row)
    labelled = frame[[*config.inputs, *config.outputs]].copy()
    labelled["split"] = np.asarray(labels, dtype=object)
    training = TrainingData.from_frame(labelled, config.inputs, config.outputs, fingerprint=fingerprint)
    if training.val.n == 0:
        raise DataError(
            f"{source}: the validation split is empty; the GA scores members on it "
            "(label some rows 'val', or use data.split: {fractions: [0.7, 0.15, 0.15]})"
        )
    counts = {"train": training.train.n, "val": training.val.n, "test": training.test.n}
    return RunData(training=training, fingerprint=fingerprint, source=source, n_rows=counts, utilisation=utilisation,
                   digest=digest, row_split=row_split)


def _generated(config: DataConfig, needed: list[str], data_cache: Path | None) -> tuple[pd.DataFrame, str | None]:
    """The frame ``data.generate`` describes (from ``data_cache`` when it holds it), checked
    for the columns the run needs and for NaN, and its ``mu_u`` definition."""
    from ga_nas.datasets.make import make_dataset
    from ga_nas.errors import GaNasError

    try:
        # paths inside the spec were made absolute when the run started
        if data_cache is not None:
            from ga_nas.datasets.cache import DatasetCache

            frame, utilisation = DatasetCache(data_cache).get(config.generate, make_dataset)
        else:
            frame, sidecar = make_dataset(config.generate)
            utilisation = sidecar.utilisation
    except GaNasError as exc:
        raise type(exc)(f"data.generate ({config.generate.name}): {exc}") from None
    missing = [c for c in needed if c not in frame.columns]
    if missing:
        raise DataError(f"data.generate: the generated data has no column(s) {missing}; it has {list(frame.columns)}")
    numeric = [c for c in (*config.inputs, *config.outputs) if c in frame.columns]
    bad = [c for c in numeric if not np.isfinite(frame[c].to_numpy(dtype=np.float64)).all()]
    if bad:
        raise DataError(f"data.generate: column(s) {bad} of the generated data hold NaN or inf")
    return frame, utilisation


def record_split(rd: Any, data: RunData) -> None:
    """Write the split the run made (``data.row_split``) to the run directory's split table, if
    it is not there yet (a run started before the table existed gets it at its next resume)."""
    from ga_nas.atomic import atomic_write_text

    if data.row_split is not None and not rd.split_path.exists():
        atomic_write_text(rd.split_path, data.row_split.to_csv())


def _where(frame: pd.DataFrame, where: dict[str, Any], source: str) -> tuple[pd.DataFrame, np.ndarray]:
    """The rows ``where`` selects, and the mask of them."""
    mask = np.ones(len(frame), dtype=bool)
    if not where:
        return frame, mask
    for column, wanted in where.items():
        if column not in frame.columns:
            raise ConfigError(f"data.where.{column}: the data ({source}) has no such column")
        values = wanted if isinstance(wanted, list) else [wanted]
        mask &= frame[column].isin(values).to_numpy()
    if not mask.any():
        raise DataError(f"{source}: no row matches data.where {where}")
    return frame.loc[mask].reset_index(drop=True), mask
