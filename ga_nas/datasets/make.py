"""Generating a dataset from a spec, and writing it with its sidecar.

``make_dataset(spec)`` builds the tyre model, generates each design part, labels the rows
train/val/test, adds measurement noise and bias, and returns the frame plus the sidecar (what
was made, from what, how). ``write_dataset`` writes both files atomically and refuses to
overwrite without ``force``. ``make_dataset_file`` is the whole ``ga-nas dataset make``.

Order of work (each step draws from its own named stream below the spec's ``seed``, see
:mod:`ga_nas.streams`):

1. part ``p``: operating points from ``derive(seed, SAMPLING, p)``, then the tyre model;
2. splits on the *clean* data (a by-value split on ``Fz`` must see the design loads, not noisy
   measurements): a part's own ``split`` from ``derive(seed, SPLIT, p)``, the top-level
   ``split`` over all remaining rows together from ``derive(seed, SPLIT)``;
3. noise and bias on the named columns from ``derive(seed, NOISE, column)``;
4. inexact friction labels (``labels``, :mod:`ga_nas.datasets.labels`): the exact values kept as
   ``<label>_exact`` before ``split``, what was drawn in the sidecar's ``label_errors``.

Columns: ``alpha kappa gamma Fz Fx Fy Mz mu mu_u trail friction`` (float64, units in
:mod:`ga_nas.columns`), then ``split``. Rows: the parts in spec order.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.atomic import refuse_existing
from ga_nas.columns import TYRE_COLUMNS
from ga_nas.config.dataset import DatasetSpec, PartBase, format_of_suffix
from ga_nas.config.loading import apply_overrides, read_yaml, validate
from ga_nas.config.tyres import BrushTyreSpec, MagicFormulaTyreSpec, TyreSpec
from ga_nas.config.vehicle import ManoeuvreDatasetSpec
from ga_nas.datasets.io import column_summary, fingerprint, json_text, write_atomic
from ga_nas.datasets.labels import apply_label_errors
from ga_nas.datasets.noise import apply_measurement_errors, resolve_measurement_errors
from ga_nas.datasets.sampling import operating_points
from ga_nas.datasets.sidecar import DatasetSidecar, TyreDatasetSidecar, provenance, sidecar_path
from ga_nas.datasets.splits import split_labels, split_sizes
from ga_nas.errors import ConfigError, DataError, GaNasError, option
from ga_nas.streams import NOISE, SAMPLING, SPLIT, derive

BUILTIN_PREFIX = "builtin:"


# --------------------------------------------------------------------------- tyres


@dataclass(frozen=True, eq=False)
class Tyre:
    """A tyre model ready to evaluate, with the record of how it was built.

    ``evaluate(alpha, Fz, *, gamma, kappa, friction)`` returns the ``TYRE_COLUMNS`` dict
    (the model's ``evaluate`` with the spec's fixed settings, e.g. the inflation pressure,
    bound); ``description`` is JSON-ready and goes into the sidecar; ``limits`` are the input
    ranges the model is valid for (``{variable: (low, high)}``, from the .tir file).
    """

    model: Any
    evaluate: Callable[..., dict[str, np.ndarray]]
    description: dict[str, Any]
    limits: dict[str, tuple[float, float]] = field(default_factory=dict)

    def check_inputs(self, values: dict[str, np.ndarray]) -> None:
        """:class:`ConfigError` if an input leaves the model's valid range: a Magic Formula
        with limit checks clips such inputs, which would label forces with inputs that did
        not produce them."""
        source = self.description.get("tir", "the tyre file")
        for name, (low, high) in self.limits.items():
            if name not in values or not len(values[name]):
                continue
            arr = np.asarray(values[name], dtype=np.float64)
            below, above = arr < low, arr > high
            if below.any() or above.any():
                bad = float(arr[below][0] if below.any() else arr[above][0])
                count = int(below.sum() + above.sum())
                raise ConfigError(
                    f"{name} = {bad:g} ({count} points) lies outside the range of {source}, "
                    f"[{low:g}, {high:g}]; the Magic Formula is fitted for that range only "
                    "(tyre.limit_checks: false evaluates it anyway)"
                )


def resolve_tir(tir: str, base_dir: Path | None) -> str:
    """``builtin:<name>`` unchanged; a path made absolute against ``base_dir`` (the spec
    file's folder; the current directory if ``None``)."""
    if tir.startswith(BUILTIN_PREFIX):
        return tir
    path = Path(tir).expanduser()
    if not path.is_absolute():
        path = (base_dir or Path.cwd()) / path
    return str(path.resolve())


def build_tyre(spec: TyreSpec, *, base_dir: Path | None = None) -> Tyre:
    """The tyre model of a spec's ``tyre`` section (a relative .tir path resolves against
    ``base_dir``). Raises the model's :class:`~ga_nas.errors.TyreFileError` for a bad file."""
    if isinstance(spec, MagicFormulaTyreSpec):
        from ga_nas.tyres import MagicFormula

        tir = resolve_tir(spec.tir, base_dir)
        model = MagicFormula.from_tir(
            tir,
            limit_checks=spec.limit_checks,
            scale_lmux=spec.scale_lmux,
            residuals=spec.residuals,
            utilisation=spec.utilisation,
        )
        evaluate = model.evaluate
        if spec.pressure is not None:
            evaluate = functools.partial(model.evaluate, pressure=spec.pressure)
        description = {
            **_describe(model),
            "kind": "magic_formula",
            "tir": tir,
            "sha256": model.sha256,
            "fittyp": model.fittyp,
            "pressure": spec.pressure if spec.pressure is not None else model.default_pressure,
        }
        tyre = Tyre(model, evaluate, description, dict(model.limits) if spec.limit_checks else {})
        if spec.pressure is not None:
            tyre.check_inputs({"pressure": np.array([spec.pressure])})
        return tyre
    if isinstance(spec, BrushTyreSpec):
        from ga_nas.tyres import BrushTyre

        if spec.c_p is not None:
            model = BrushTyre(c_p=spec.c_p, Q=spec.Q, **spec.model_parameters())
        else:
            model = BrushTyre.from_stiffness(
                cornering_stiffness=spec.cornering_stiffness,
                half_length=spec.half_length,
                Fz_nominal=spec.Fz_nominal,
                **spec.model_parameters(),
            )
        return Tyre(model, model.evaluate, {**_describe(model), "kind": "brush"})
    raise TypeError(f"not a tyre spec: {spec!r}")


def _describe(model: Any) -> dict[str, Any]:
    describe = getattr(model, "describe", None)
    return dict(describe()) if callable(describe) else {}


# --------------------------------------------------------------------------- parts


def tyre_design_frame(part: PartBase, tyre: Tyre, seed: np.random.SeedSequence) -> pd.DataFrame:
    """Rows of a tyre design part (random, grid, sweep): its operating points and the tyre
    model's outputs, columns ``TYRE_COLUMNS``."""
    points = operating_points(part, seed)
    tyre.check_inputs(points.as_dict())
    out = tyre.evaluate(points.alpha, points.Fz, gamma=points.gamma, kappa=points.kappa, friction=points.friction)
    return pd.DataFrame({name: np.asarray(out[name], dtype=np.float64) for name in TYRE_COLUMNS})


#: Part kind -> ``generator(part, tyre, seed) -> DataFrame``; new kinds register here.
PART_GENERATORS: dict[str, Callable[[PartBase, Tyre, np.random.SeedSequence], pd.DataFrame]] = {
    "random": tyre_design_frame,
    "grid": tyre_design_frame,
    "sweep": tyre_design_frame,
}


def _check_finite(frame: pd.DataFrame, where: str) -> None:
    for name in frame.columns:
        if not pd.api.types.is_float_dtype(frame[name]):
            continue
        bad = ~np.isfinite(frame[name].to_numpy())
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            point = ", ".join(
                f"{v}={frame[v].iloc[row]:g}" for v in ("alpha", "kappa", "gamma", "Fz", "friction") if v in frame
            )
            raise DataError(
                f"{where}: the model gave {int(bad.sum())} non-finite {name!r} values, first at row {row} ({point})"
            )


# --------------------------------------------------------------------------- make


def _prefixed(exc: GaNasError, prefix: str) -> GaNasError:
    new = type(exc)(f"{prefix}: {exc}")
    new.__cause__ = exc.__cause__
    return new


def _resolved_spec(spec: DatasetSpec, tyre: Tyre) -> dict[str, Any]:
    data = spec.model_dump(mode="json")
    if isinstance(spec.tyre, MagicFormulaTyreSpec):
        data["tyre"]["tir"] = tyre.description["tir"]
    for part, name in zip(data["parts"], spec.part_names, strict=True):
        part["name"] = name
    return data


def make_dataset(
    spec: DatasetSpec | ManoeuvreDatasetSpec, *, spec_path: str | Path | None = None
) -> tuple[pd.DataFrame, DatasetSidecar]:
    """Generate the dataset of ``spec`` (a manoeuvre spec goes to
    :func:`ga_nas.vehicle.make_manoeuvre_dataset`).

    ``spec_path``: the spec file, if any; relative .tir paths resolve against its folder and
    messages name it. Returns ``(frame, sidecar)``: the rows (see the module docstring) and a
    :class:`~ga_nas.datasets.sidecar.TyreDatasetSidecar` (name, ga-nas version, the resolved
    spec, seed, the tyre model's description, ``tir_sha256`` (the SHA-256 of the .tir file;
    ``None`` for the brush model), rows per split and per part, the noise and bias applied,
    columns with units and ranges, and the data's :func:`~ga_nas.datasets.io.fingerprint`).
    Nothing is written.
    """
    if isinstance(spec, ManoeuvreDatasetSpec):
        from ga_nas.datasets.vehicle_data import make_manoeuvre_dataset

        return make_manoeuvre_dataset(spec, spec_path=spec_path)
    source = str(spec_path) if spec_path is not None else f"dataset {spec.name!r}"
    base_dir = Path(spec_path).resolve().parent if spec_path is not None else None
    try:
        tyre = build_tyre(spec.tyre, base_dir=base_dir)
    except GaNasError as exc:
        raise _prefixed(exc, f"{source}: tyre") from exc
    frames, part_labels = _generate_parts(spec, tyre, source)
    clean = pd.concat(frames, ignore_index=True)
    starts = np.cumsum([0] + [len(f) for f in frames])
    labels = _labels(spec, clean, starts, part_labels, source)
    errors = resolve_measurement_errors(clean, spec.noise, spec.bias, source=source)
    frame = apply_measurement_errors(clean, errors, derive(spec.seed, NOISE))
    frame["split"] = pd.Series(labels, dtype=object)
    frame, label_errors = apply_label_errors(frame, spec.labels, spec.seed, source=source)
    parts_record = [
        {
            "name": name,
            "kind": part.kind,
            "first_row": int(start),
            "rows": int(stop - start),
            "splits": split_sizes(labels[start:stop]),
        }
        for part, name, start, stop in zip(spec.parts, spec.part_names, starts[:-1], starts[1:], strict=True)
    ]
    sidecar = TyreDatasetSidecar(
        **provenance(spec, spec_path),
        spec=_resolved_spec(spec, tyre),
        tyre=tyre.description,
        tir_sha256=tyre.description.get("sha256") if isinstance(spec.tyre, MagicFormulaTyreSpec) else None,
        rows=len(frame),
        splits=split_sizes(labels),
        parts=parts_record,
        measurement_errors={name: e.as_dict() for name, e in errors.items()},
        columns=column_summary(frame),
        fingerprint=fingerprint(frame),
        extra={"label_errors": label_errors} if label_errors else {},
    )
    return frame, sidecar


def _generate_parts(
    spec: DatasetSpec, tyre: Tyre, source: str
) -> tuple[list[pd.DataFrame], list[np.ndarray | None]]:
    """Each part's clean rows, and its own split labels (``None``: the spec's ``split`` labels it)."""
    frames: list[pd.DataFrame] = []
    part_labels: list[np.ndarray | None] = []
    for part, name in zip(spec.parts, spec.part_names, strict=True):
        where = f"{source}: parts.{name}"
        generate = PART_GENERATORS.get(part.kind)
        if generate is None:
            raise ConfigError(f"{where}: no generator for parts of kind {part.kind!r}")
        try:
            frame = generate(part, tyre, derive(spec.seed, SAMPLING, name))
        except GaNasError as exc:
            raise _prefixed(exc, where) from exc
        if len(frame) != part.n_rows:
            raise RuntimeError(f"{where}: generated {len(frame)} rows, expected {part.n_rows}")
        _check_finite(frame, where)
        labels = None
        if part.split is not None:
            try:
                labels = split_labels(frame, part.split, seed=derive(spec.seed, SPLIT, name))
            except GaNasError as exc:
                raise _prefixed(exc, f"{where}.split") from exc
        frames.append(frame)
        part_labels.append(labels)
    columns = list(frames[0].columns)
    for frame, name in zip(frames, spec.part_names, strict=True):
        if list(frame.columns) != columns:
            raise ConfigError(f"{source}: parts.{name} has columns {list(frame.columns)}, the first part {columns}")
    return frames, part_labels


def _labels(
    spec: DatasetSpec, clean: pd.DataFrame, starts: np.ndarray, part_labels: list[np.ndarray | None], source: str
) -> np.ndarray:
    """The split label of every row: a part's own labels, the spec's ``split`` over the rest."""
    labels = np.empty(len(clean), dtype=object)
    rest = np.ones(len(clean), dtype=bool)
    for start, stop, own in zip(starts[:-1], starts[1:], part_labels, strict=True):
        if own is not None:
            labels[start:stop] = own
            rest[start:stop] = False
    if rest.any():
        try:
            labels[rest] = split_labels(clean[rest].reset_index(drop=True), spec.split, seed=derive(spec.seed, SPLIT))
        except GaNasError as exc:
            raise _prefixed(exc, source) from exc
    return labels


# --------------------------------------------------------------------------- write


def _existing_outputs(path: Path) -> list[Path]:
    return [p for p in (path, sidecar_path(path)) if p.exists()]


def check_output(path: str | Path, *, force: bool) -> None:
    """:class:`OutputExistsError` if the data file or its sidecar exists and not ``force``;
    :class:`ConfigError` if either is a folder."""
    path = Path(path)
    for p in (path, sidecar_path(path)):
        if p.is_dir():
            raise ConfigError(f"{p}: is a folder; give a file path for the dataset")
    refuse_existing(_existing_outputs(path), force=force)


def write_dataset(
    frame: pd.DataFrame,
    sidecar: DatasetSidecar | Mapping[str, Any],
    path: str | Path,
    *,
    format: str | None = None,
    force: bool = False,
) -> tuple[Path, Path]:
    """Write ``frame`` to ``path`` (Parquet or CSV) and ``sidecar`` to ``<stem>.json`` beside it.

    ``format``: ``"parquet"`` or ``"csv"``; default by the suffix of ``path`` (which must agree
    with an explicit ``format``). Both targets are checked before either is written; an
    existing one is refused unless ``force``. Both files are staged as temporary files and
    moved into place only when both are complete. ``sidecar``: a
    :class:`~ga_nas.datasets.sidecar.DatasetSidecar` (or its JSON document), written with the
    file's name, format and fingerprint. Returns ``(data path, sidecar path)``.
    """
    path = Path(path)
    try:
        by_suffix = format_of_suffix(path)
    except ValueError as exc:
        raise ConfigError(f"output: {exc}") from None
    fmt = format or by_suffix
    if fmt not in ("parquet", "csv"):
        raise ConfigError(f"output: format must be parquet or csv; got {fmt!r}")
    if fmt != by_suffix:
        raise ConfigError(f"output: {path} has the suffix of {by_suffix}, but the format is {fmt}")
    check_output(path, force=force)
    meta_path = sidecar_path(path)

    if not isinstance(sidecar, DatasetSidecar):
        sidecar = DatasetSidecar.from_json(sidecar)
    record = sidecar.written_as(path.name, fmt, fingerprint(frame))
    text = json_text(record.to_json())  # serialise before anything is written

    def write_data(tmp: Path) -> None:
        import pyarrow as pa
        import pyarrow.csv as pa_csv

        table = pa.Table.from_pandas(frame, preserve_index=False)
        if fmt == "parquet":
            import pyarrow.parquet as pq

            pq.write_table(table, tmp)
        else:
            # Arrow writes the shortest text that reads back to the same float, ten times
            # faster than pandas.
            pa_csv.write_csv(table, tmp)

    def write_meta(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic({path: write_data, meta_path: write_meta})
    except OSError as exc:
        raise ConfigError(f"{path}: cannot write the dataset there ({exc.strerror or exc})") from exc
    return path, meta_path


# --------------------------------------------------------------------------- the command


@dataclass(frozen=True, eq=False)
class MadeDataset:
    """What ``dataset make`` wrote: the data file, its sidecar file, the rows and the sidecar."""

    path: Path
    sidecar_path: Path
    frame: pd.DataFrame
    sidecar: DatasetSidecar


#: Top-level ``kind`` of a spec -> its model; a spec without ``kind`` is a tyre design spec.
SPEC_KINDS: dict[str, type] = {"manoeuvres": ManoeuvreDatasetSpec}


def load_dataset_spec(path: str | Path, overrides: Iterable[str] = ()) -> DatasetSpec | ManoeuvreDatasetSpec:
    """Read and validate a dataset spec (YAML), with ``key.sub=value`` overrides: a tyre
    design spec, or with ``kind: manoeuvres`` a vehicle manoeuvre spec."""
    data = apply_overrides(read_yaml(path), overrides)
    kind = data.get("kind")
    if kind is None:
        return validate(DatasetSpec, data, str(path))
    if kind not in SPEC_KINDS:
        raise ConfigError(
            f"{path}: kind: unknown dataset kind {kind!r}; allowed: {', '.join(SPEC_KINDS)} "
            "(or no kind for a tyre design spec)"
        )
    return validate(SPEC_KINDS[kind], data, str(path))


def output_target(spec: DatasetSpec, out: str | Path | None = None) -> tuple[Path, str]:
    """``(path, format)`` of the data file: ``out`` if given (format by its suffix), else the
    spec's ``output`` (default ``datasets/<name>.parquet``, relative to the current directory)."""
    if out is not None:
        try:
            return Path(out), format_of_suffix(out)
        except ValueError as exc:
            raise ConfigError(f"{option('out')}: {exc}") from None
    path, fmt = spec.output.resolved(spec.name)
    return Path(path), fmt


def make_dataset_file(
    spec_path: str | Path,
    *,
    out: str | Path | None = None,
    force: bool = False,
    overrides: Iterable[str] = (),
) -> MadeDataset:
    """``ga-nas dataset make``: load the spec, refuse an existing output early (without
    ``force``), generate, write data and sidecar. Nothing is written if anything fails."""
    spec = load_dataset_spec(spec_path, overrides)
    path, fmt = output_target(spec, out)
    check_output(path, force=force)
    frame, sidecar = make_dataset(spec, spec_path=spec_path)
    data_path, meta_path = write_dataset(frame, sidecar, path, format=fmt, force=force)
    return MadeDataset(data_path, meta_path, frame, sidecar.written_as(data_path.name, fmt))


__all__ = [
    "PART_GENERATORS",
    "MadeDataset",
    "Tyre",
    "build_tyre",
    "check_output",
    "load_dataset_spec",
    "make_dataset",
    "make_dataset_file",
    "output_target",
    "resolve_tir",
    "tyre_design_frame",
    "write_dataset",
]
