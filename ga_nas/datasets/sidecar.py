"""The dataset sidecar: what ``ga-nas dataset make`` records about a dataset, typed.

A data file ``<stem>.parquet`` (or ``.csv``) made by ga-nas has a JSON sidecar ``<stem>.json``
beside it: ``{"schema": "ga-nas.dataset/1", "kind": ..., ...}``. Two kinds, told apart by
``kind``, share the provenance fields of :class:`DatasetSidecar` (name, seed, spec, tyre, rows,
splits, columns, fingerprint, ...):

- ``tyre_designs`` (:class:`TyreDatasetSidecar`, a spec without ``kind``): the design
  ``parts`` and their rows;
- ``manoeuvres`` (:class:`ManoeuvreDatasetSidecar`): the ``vehicle``, the ``simulation``
  settings and residuals, the ``wheels`` kept, per-manoeuvre records and the ``sensor_bias``.

Sidecars written before the field existed have no ``kind`` for tyre designs; they load as
``tyre_designs``. Keys this version does not know are kept (``extra``) and written back.

A sidecar is a read-only mapping of its JSON document as well (``sidecar["splits"]``), for
code that reads the file's keys; new code uses the attributes.
"""

from __future__ import annotations

import copy
import datetime as _dt
import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, ClassVar

from ga_nas.errors import DataError

#: The ``schema`` value of every dataset sidecar.
SIDECAR_SCHEMA = "ga-nas.dataset/1"

_JSON_OBJECT = (dict,)


def sidecar_path(path: str | Path) -> Path:
    """The sidecar of a dataset file: ``<stem>.json`` in the same folder."""
    path = Path(path)
    return path.with_name(path.stem + ".json")


@dataclass(frozen=True, eq=False, repr=False, kw_only=True)
class DatasetSidecar(Mapping[str, Any]):
    """What both kinds of sidecar record (every field may be missing, ``None``, in a hand-written one).

    ``spec``: the resolved spec the data was made from (relative paths made absolute);
    ``tyre``: the tyre model's description (kind, parameters, ``utilisation``, for a Magic
    Formula its ``tir`` and ``sha256``); ``tir_sha256``: the SHA-256 of the .tir file (``None``
    for the brush model); ``splits``: rows per label; ``measurement_errors``: the noise and bias
    applied per column; ``columns``: unit, kind, dtype, min and max per column;
    ``fingerprint``: :func:`ga_nas.datasets.io.fingerprint` of the data when made; ``file`` and
    ``format``: the data file's name and format (once written).
    """

    kind: ClassVar[str] = ""
    #: The fields in the order the document has them (after ``schema`` and ``kind``).
    field_order: ClassVar[tuple[str, ...]] = (
        "name", "description", "ga_nas_version", "created", "spec_file", "seed", "spec", "tyre", "tir_sha256",
        "rows", "splits", "measurement_errors", "columns", "fingerprint", "file", "format",
    )

    name: str | None = None
    description: str | None = None
    ga_nas_version: str | None = None
    created: str | None = None
    spec_file: str | None = None
    seed: int | None = None
    spec: dict[str, Any] | None = None
    tyre: dict[str, Any] | None = None
    tir_sha256: str | None = None
    rows: int | None = None
    splits: dict[str, int] | None = None
    measurement_errors: dict[str, Any] | None = None
    columns: dict[str, Any] | None = None
    fingerprint: str | None = None
    file: str | None = None
    format: str | None = None
    #: keys of the document this version does not know, kept as they were
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.kind:
            raise TypeError("DatasetSidecar is the base of the sidecar kinds; make one of SIDECAR_KINDS")

    # ------------------------------------------------------------------ typed views

    @property
    def utilisation(self) -> str | None:
        """The ``mu_u`` definition the tyre records (``lateral``, ``resultant``); ``None`` if none."""
        value = self.tyre.get("utilisation") if isinstance(self.tyre, Mapping) else None
        return value if isinstance(value, str) else None

    @property
    def tyre_spec(self) -> dict[str, Any] | None:
        """The spec's ``tyre`` section, a tyre model spec (tyre design datasets); ``None`` if
        the spec has none."""
        value = self.spec.get("tyre") if isinstance(self.spec, Mapping) else None
        return value if isinstance(value, Mapping) and value else None

    def written_as(self, file: str, format: str, fingerprint: str | None = None) -> DatasetSidecar:
        """This sidecar as written beside the data file ``file`` in ``format`` (with the data's
        ``fingerprint``, if given)."""
        return replace(self, file=file, format=format, fingerprint=fingerprint or self.fingerprint)

    # ------------------------------------------------------------------ JSON

    def to_json(self) -> dict[str, Any]:
        """The JSON document (a new dict each call): ``schema``, ``kind``, then the fields."""
        return copy.deepcopy(self._document)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any], *, source: str = "sidecar") -> DatasetSidecar:
        """The sidecar of a JSON document, of the class its ``kind`` names (none: tyre designs).

        Raises :class:`DataError` naming ``source``, the key, the value and what is allowed for
        an unknown kind or a value of the wrong type. The ``schema`` is not checked here
        (:func:`read_sidecar` does).
        """
        if not isinstance(doc, Mapping):
            raise DataError(f"{source}: a sidecar is a JSON object; got {type(doc).__name__}")
        kind = doc.get("kind", TyreDatasetSidecar.kind)
        if kind not in SIDECAR_KINDS:
            raise DataError(f"{source}: kind: unknown dataset kind {kind!r}; allowed: {', '.join(SIDECAR_KINDS)}")
        klass = SIDECAR_KINDS[kind]
        if cls is not DatasetSidecar and klass is not cls:
            raise DataError(f"{source}: kind: {kind!r}; expected {cls.kind!r}")
        known = {f.name for f in fields(klass)} - {"extra"}
        values: dict[str, Any] = {}
        extra: dict[str, Any] = {}
        for key, value in doc.items():
            if key in ("schema", "kind"):
                continue
            if key not in known:
                extra[key] = copy.deepcopy(value)
                continue
            values[key] = _checked(key, value, _FIELD_TYPES[key], source)
        return klass(**values, extra=extra)

    @classmethod
    def of(cls, meta: Any, *, source: str = "sidecar") -> DatasetSidecar | None:
        """``meta`` as a sidecar: a sidecar itself, a non-empty JSON document read with
        :meth:`from_json`, ``None`` for anything else (``{}``: no sidecar)."""
        if isinstance(meta, DatasetSidecar):
            return meta
        if isinstance(meta, Mapping) and meta:
            return DatasetSidecar.from_json(meta, source=source)
        return None

    @property
    def _document(self) -> dict[str, Any]:
        doc = self.__dict__.get("_doc")
        if doc is None:
            doc = {"schema": SIDECAR_SCHEMA, "kind": self.kind}
            doc.update((name, getattr(self, name)) for name in self.field_order)
            doc.update((k, v) for k, v in self.extra.items() if k not in doc)
            object.__setattr__(self, "_doc", doc)  # the fields are frozen: computed once
        return doc

    # ------------------------------------------------------------------ mapping view

    def __getitem__(self, key: str) -> Any:
        return self._document[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._document)

    def __len__(self) -> int:
        return len(self._document)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, rows={self.rows}, fingerprint={self.fingerprint!r})"


@dataclass(frozen=True, eq=False, repr=False, kw_only=True)
class TyreDatasetSidecar(DatasetSidecar):
    """The sidecar of a tyre design dataset: ``parts``, per part its ``name``, ``kind``,
    ``first_row``, ``rows`` and ``splits``."""

    kind: ClassVar[str] = "tyre_designs"
    field_order: ClassVar[tuple[str, ...]] = (
        "name", "description", "ga_nas_version", "created", "spec_file", "seed", "spec", "tyre", "tir_sha256",
        "rows", "splits", "parts", "measurement_errors", "columns", "fingerprint", "file", "format",
    )

    parts: list[dict[str, Any]] | None = None


@dataclass(frozen=True, eq=False, repr=False, kw_only=True)
class ManoeuvreDatasetSidecar(DatasetSidecar):
    """The sidecar of a manoeuvre dataset: the ``vehicle`` (parameters, static loads, axle
    stiffnesses, understeer gradient), the ``simulation`` (integrator, rate, step, residuals,
    the tyre-range warning), the ``wheels`` kept, a record per manoeuvre and the per-manoeuvre
    ``sensor_bias`` offsets."""

    kind: ClassVar[str] = "manoeuvres"
    field_order: ClassVar[tuple[str, ...]] = (
        "name", "description", "ga_nas_version", "created", "spec_file", "seed", "spec", "vehicle", "tyre",
        "tir_sha256", "simulation", "rows", "wheels", "splits", "manoeuvres", "measurement_errors", "sensor_bias",
        "columns", "fingerprint", "file", "format",
    )

    vehicle: dict[str, Any] | None = None
    simulation: dict[str, Any] | None = None
    wheels: list[str] | None = None
    manoeuvres: list[dict[str, Any]] | None = None
    sensor_bias: dict[str, Any] | None = None

    @property
    def tyre_spec(self) -> None:
        """``None``: a manoeuvre spec's ``tyre`` section only overrides settings of the
        vehicle's tyre, whose model the ``tyre`` description records."""
        return None


#: ``kind`` -> the sidecar class of that kind of dataset.
SIDECAR_KINDS: dict[str, type[DatasetSidecar]] = {
    TyreDatasetSidecar.kind: TyreDatasetSidecar,
    ManoeuvreDatasetSidecar.kind: ManoeuvreDatasetSidecar,
}

# field -> (allowed JSON types, what the message calls them)
_FIELD_TYPES: dict[str, tuple[tuple[type, ...], str]] = {
    **{name: ((str,), "a string") for name in (
        "name", "description", "ga_nas_version", "created", "spec_file", "tir_sha256", "fingerprint", "file", "format",
    )},
    **{name: ((int,), "an integer") for name in ("seed", "rows")},
    **{name: (_JSON_OBJECT, "an object") for name in (
        "spec", "tyre", "splits", "measurement_errors", "columns", "vehicle", "simulation", "sensor_bias",
    )},
    **{name: ((list,), "a list") for name in ("parts", "wheels", "manoeuvres")},
}


def _checked(key: str, value: Any, allowed: tuple[tuple[type, ...], str], source: str) -> Any:
    types, what = allowed
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, types):
        raise DataError(f"{source}: {key}: expected {what} or null; got {json.dumps(value)[:80]}")
    return copy.deepcopy(value)


def provenance(spec: Any, spec_path: str | Path | None) -> dict[str, Any]:
    """The sidecar fields that say what made a dataset now: the spec's ``name``,
    ``description`` and ``seed``, the ga-nas version, the time (UTC) and the spec file."""
    from ga_nas import __version__

    return {
        "name": spec.name,
        "description": spec.description,
        "ga_nas_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "spec_file": str(spec_path) if spec_path is not None else None,
        "seed": spec.seed,
    }


def read_sidecar(path: str | Path) -> DatasetSidecar | None:
    """The sidecar of the dataset file ``path``; ``None`` if there is none, or the JSON file
    beside it is someone else's (no ``schema`` of ours). :class:`DataError` naming the file for
    a sidecar that is not valid JSON or not a valid sidecar."""
    path = Path(path)
    meta_path = sidecar_path(path)
    if not meta_path.is_file():
        return None
    try:
        doc = json.loads(meta_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataError(f"{meta_path}: the sidecar of {path.name} is not valid JSON ({exc}); fix or remove it") from None
    if not isinstance(doc, dict) or doc.get("schema") != SIDECAR_SCHEMA:
        return None  # someone else's JSON file that happens to share the stem
    try:
        return DatasetSidecar.from_json(doc, source=str(meta_path))
    except DataError as exc:
        raise DataError(f"{exc} (the sidecar of {path.name}; fix or remove it)") from None


__all__ = [
    "SIDECAR_KINDS",
    "SIDECAR_SCHEMA",
    "DatasetSidecar",
    "ManoeuvreDatasetSidecar",
    "TyreDatasetSidecar",
    "provenance",
    "read_sidecar",
    "sidecar_path",
]
