"""Generated datasets kept on disk by their spec: the runs of a study generate their data once.

:class:`DatasetCache` keeps, in a folder, the frame :func:`~ga_nas.datasets.make.make_dataset`
generated for a spec (``<key>.parquet``) and what a run needs of its sidecar (``<key>.json``: the
frame's :func:`~ga_nas.datasets.io.fingerprint`, the ``mu_u`` definition). The key is the SHA-256
of the spec (its resolved document), the ga-nas version and the cache's layout version. A frame
read back is used only when its fingerprint is the one recorded when it was generated; anything
else (a missing, damaged or foreign file) is generated again and written anew (atomically). The
spec's files (a ``.tir`` file, a vehicle file) are named, not hashed: the cache of a study holds
its own config's data; remove the folder to generate it again after changing such a file.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from ga_nas.atomic import write_all
from ga_nas.datasets.io import fingerprint, frame_writer

CACHE_VERSION = 1


class DatasetCache:
    """The generated datasets in ``folder`` (created when the first is written)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def key(self, spec: Any) -> str:
        from ga_nas import __version__

        doc = {"cache": CACHE_VERSION, "ga_nas": __version__, "spec": spec.model_dump(mode="json")}
        return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:32]

    def paths(self, spec: Any) -> tuple[Path, Path]:
        key = self.key(spec)
        return self.folder / f"{key}.parquet", self.folder / f"{key}.json"

    def read(self, spec: Any) -> tuple[pd.DataFrame, str | None] | None:
        """The cached frame of ``spec`` and its ``mu_u`` definition (``None``: not cached, or not as recorded)."""
        data, meta = self.paths(spec)
        try:
            recorded = json.loads(meta.read_text(encoding="utf-8"))
            frame = pd.read_parquet(data)
        except Exception:  # missing, damaged, or not Parquet (pyarrow raises its own types): generate again
            return None
        if not isinstance(recorded, dict) or fingerprint(frame) != recorded.get("fingerprint"):
            return None
        return frame, recorded.get("utilisation")

    def get(self, spec: Any, make: Callable[[Any], tuple[pd.DataFrame, Any]]) -> tuple[pd.DataFrame, str | None]:
        """The frame of ``spec``: read from the cache, or ``make(spec)`` (``(frame, sidecar)``) and kept."""
        cached = self.read(spec)
        if cached is not None:
            return cached
        frame, sidecar = make(spec)
        utilisation = sidecar.utilisation
        data, meta = self.paths(spec)
        self.folder.mkdir(parents=True, exist_ok=True)
        record = {"fingerprint": fingerprint(frame), "utilisation": utilisation, "name": getattr(spec, "name", None)}
        write_all({data: frame_writer(frame, "parquet"), meta: (json.dumps(record, indent=2) + "\n").encode()})
        return frame, utilisation
