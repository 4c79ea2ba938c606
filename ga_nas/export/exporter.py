"""``export_member``: the chosen network of a run, ready for the estimator, with the story of its search.

Into the output folder go:

- ``model.safetensors`` + ``model.json``: the network as data (the schema of
  :mod:`ga_nas.models.io`, plus what the run knows of the member: genome, fitness, errors, seed,
  key, rank, the generation it was found in, the run's name, config hash and data fingerprint,
  the trainer settings, the checks below, the SHA-256 of every exported file and of its own
  content, :mod:`ga_nas.models.integrity`, checked by every load);
- ``fitness_history.csv``: the run's ``history.csv`` (one row per finished generation);
- ``split.csv`` where the run made its split (a random or by-value ``data.split``): the split
  of every row of the run's data, named by ``model.json``'s ``data_split``, so that ``predict``
  and ``evaluate`` find the run's test rows in the same data (:mod:`ga_nas.models.data_split`);
- ``fitness.png``, ``parameters.png``, ``accuracy_vs_size.png``: the report's plots;
- with ``formats``: ``model.pt`` (TorchScript) and ``model.onnx``, both taking raw inputs and
  giving outputs in original units, in float64. A derived input (``Fy_Fz = Fy / Fz`` and the
  other load-normalised signals) is one input column of these graphs: whoever calls them computes
  it first (``ga-nas predict`` and the estimator do); ``model.json`` lists them under
  ``exports.<format>.derived_inputs``.

Every exported form is checked before anything is written: a network the run kept must agree
with the member's journal record and reproduce its errors on the run's data (read or generated
again; :mod:`ga_nas.export.verify`); the saved pair is loaded back and
must equal the network bit for bit; TorchScript and ONNX are run on probe inputs spanning the
training range and must agree with the numpy forward pass (the largest difference is recorded
in ``model.json``). All files are then written into the folder together (temporary files
first, then renamed into place). A bad input (unknown member, a run without the member's
weights, a damaged model file, a retraining that does not reproduce the record) writes
nothing; an existing export in the folder is replaced only with ``force``.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ga_nas.atomic import refuse_existing
from ga_nas.columns import unit_of
from ga_nas.encoding import Architecture
from ga_nas.errors import ConfigError, ModelFileError, option
from ga_nas.export.member import ChosenMember, resolve_member
from ga_nas.export.retrain import RetrainMismatchError, RetrainReport, retrain_member
from ga_nas.export.verify import check_reproduces_record
from ga_nas.models import MODEL_JSON, MODEL_WEIGHTS, Network, load_network_with_metadata, save_network
from ga_nas.models.data_split import SPLIT_CSV, data_split_entry
from ga_nas.report.files import check_folder, write_files
from ga_nas.report.plots import PLOT_FILES, run_plots
from ga_nas.runner.setup import setup_of
from ga_nas.storage.opened import open_run
from ga_nas.storage.reader import RunSnapshot
from ga_nas.storage.records import EvaluationRecord

FORMATS: tuple[str, ...] = ("safetensors", "torchscript", "onnx")
HISTORY_CSV = "fitness_history.csv"
TORCHSCRIPT_FILE = "model.pt"
ONNX_FILE = "model.onnx"
#: Every file an export may write; an existing one is replaced only with ``force``.
EXPORT_FILES: tuple[str, ...] = (
    MODEL_JSON, MODEL_WEIGHTS, HISTORY_CSV, *PLOT_FILES, TORCHSCRIPT_FILE, ONNX_FILE, SPLIT_CSV,
)
#: The largest difference allowed between an exported form and the numpy forward pass, relative
#: to the output's range (both run in float64; the differences come from summation order).
FORMAT_TOLERANCE = 1e-9
#: Rows of the probe inputs on which the exported forms are compared.
N_PROBE = 512


class ExtraFiles(Protocol):
    """More files made from the staged model folder (``model.json`` + weights as they will be
    written), written into the export folder together with the others (the C export)."""

    names: tuple[str, ...]

    def __call__(self, stage: Path) -> Mapping[str, bytes]: ...


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_member` wrote.

    Attributes:
        folder: the output folder.
        files: the files written.
        key: the member's canonical key.
        rank: its rank in the run (1 = best).
        architecture: its architecture.
        record: its journal record.
        source: where the weights came from: ``weights/<slug>`` of the run, or ``retrained``.
        checks: format -> the largest absolute difference from the numpy forward pass on the
            probe inputs (0.0 for the reloaded safetensors pair, which must be identical).
        retrain: the retraining's comparison, when asked for.
        model: the ``model.json`` document.
        warnings: what the export left out, one sentence each (lines of the run's ``history.csv``
            that do not read are not copied into ``fitness_history.csv``).
    """

    folder: Path
    files: tuple[Path, ...]
    key: str
    rank: int
    architecture: Architecture
    record: EvaluationRecord = field(repr=False)
    source: str = ""
    checks: dict[str, float] = field(default_factory=dict)
    retrain: RetrainReport | None = None
    model: dict[str, Any] = field(default_factory=dict, repr=False)
    warnings: tuple[str, ...] = ()


def parse_formats(formats: str | Iterable[str] | None) -> tuple[str, ...]:
    """``"safetensors,torchscript"`` or a list -> the formats, safetensors always first."""
    if formats is None:
        items: list[str] = []
    elif isinstance(formats, str):
        items = [f for f in formats.split(",")]
    else:
        items = [part for f in formats for part in str(f).split(",")]
    names = [f.strip().lower() for f in items if f.strip()]
    unknown = [f for f in names if f not in FORMATS]
    if unknown:
        raise ConfigError(f"{option('formats')}: unknown format(s) {', '.join(unknown)}; allowed: {', '.join(FORMATS)}")
    return tuple(f for f in FORMATS if f == "safetensors" or f in names)


def export_member(
    run_dir: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    *,
    member: str | int = "best",
    formats: str | Sequence[str] | None = ("safetensors",),
    retrain: bool = False,
    force: bool = False,
    extra: ExtraFiles | None = None,
) -> ExportResult:
    """Export one member of the run in ``run_dir`` into ``out_dir`` (see the module docstring).

    Args:
        run_dir: the run directory (finished or not).
        out_dir: the output folder (created if needed).
        member: ``"best"``, a rank (1 = best; ranks whose weights the run kept) or a canonical key.
        formats: ``safetensors`` (always written), ``torchscript``, ``onnx``.
        retrain: train the member again from its recorded seed and check that it reproduces the
            record (and the kept weights); allows members whose weights were not kept.
        force: replace an export already in ``out_dir``.
        extra: more files to make from the staged model folder and write with the others
            (an existing one is replaced only with ``force``, as the others).

    Raises:
        ConfigError: an unknown member or format, onnx not installed, data changed since the run.
        CheckpointError: not a run directory, no network kept (without ``retrain``).
        ModelFileError: the member's kept network is damaged (its SHA-256s do not match, or it
            does not reproduce the journal's errors on the run's data) or belongs to another member.
        RetrainMismatchError: the retrained member differs from its record.
        OutputExistsError: ``out_dir`` holds an export and ``force`` is not set.
    """
    chosen_formats = parse_formats(formats)
    folder = Path(out_dir)
    check_folder(folder)
    if "onnx" in chosen_formats:
        from ga_nas.export.onnx_graph import require_onnx

        require_onnx()
    run = open_run(run_dir)  # the run's files, its configuration and its reader, read once
    snapshot = run.snapshot
    _refuse_inside_run(snapshot, folder)
    chosen = resolve_member(snapshot, member, retrain=retrain)
    extra_names = extra.names if extra is not None else ()
    _refuse_existing(folder, force, extra_names)

    kept = None
    source = "retrained"
    if chosen.weights_dir is not None:
        # the journal check below covers what a kept network of an older run has no digest for
        kept, meta = load_network_with_metadata(chosen.weights_dir, warn_unprotected=False)
        check_kept(meta, kept, chosen, snapshot)
    setup = setup_of(run, purpose="the export checks the network on the run's data")
    if kept is not None:
        check_reproduces_record(kept, chosen.record, setup.context.data, chosen.weights_dir)  # type: ignore[arg-type]
        source = f"weights/{chosen.weights_dir.name}"  # type: ignore[union-attr]
    report = None
    if retrain:
        report = retrain_member(run, chosen.record, kept=kept, setup=setup)
        if not report.matches:
            lines = "; ".join(c.describe() for c in report.differences)
            raise RetrainMismatchError(
                f"{chosen.key}: the retrained member does not reproduce the run "
                f"({len(report.differences)} of {len(report.comparisons)} compared values differ): {lines}"
                + _mismatch_hint(snapshot),
                report,
            )
    network = kept if kept is not None else report.network  # type: ignore[union-attr]

    warnings: list[str] = []
    files, checks, doc = _build(snapshot, chosen, network, chosen_formats, source=source, report=report,
                                warnings=warnings, row_split=setup.data.row_split, extra_files=extra)
    _refuse_existing(folder, force, extra_names)  # again: the folder may have changed while we trained
    written = write_files(folder, files, remove=EXPORT_FILES if force else ())
    return ExportResult(
        folder=folder, files=tuple(written), key=chosen.key, rank=chosen.rank, architecture=network.architecture,
        record=chosen.record, source=source, checks=checks, retrain=report, model=doc, warnings=tuple(warnings),
    )


def _mismatch_hint(snapshot: RunSnapshot) -> str:
    """Settings under which a bitwise reproduction is not to be expected."""
    typed = snapshot.run_config
    training = typed.training.model_dump(mode="json") if typed is not None else snapshot.config.get("training") or {}
    hints = []
    if training.get("max_time_s") is not None:
        hints.append(f"training.max_time_s = {training['max_time_s']} stops training by the clock, which differs "
                     "from machine to machine")
    if str(training.get("device", "cpu")) != "cpu":
        hints.append(f"training.device = {training['device']} need not give the same bits twice")
    return f" (note: {'; '.join(hints)})" if hints else ""


# ---------------------------------------------------------------------------------------------
# checks of the inputs
# ---------------------------------------------------------------------------------------------
def _refuse_inside_run(snapshot: RunSnapshot, folder: Path) -> None:
    target = folder.resolve()
    for protected in ("weights", "checkpoints"):
        root = (snapshot.path / protected).resolve()
        if target == root or root in target.parents:
            raise ConfigError(f"{option('out')} {folder}: inside the run's {protected}/ folder, which the run owns; choose another folder")


def _refuse_existing(folder: Path, force: bool, extra_names: Sequence[str] = ()) -> None:
    refuse_existing([folder / name for name in (*EXPORT_FILES, *extra_names)], force=force, folder=folder)


def check_kept(meta: Mapping[str, Any], network: Network, chosen: ChosenMember, snapshot: RunSnapshot) -> None:
    """The kept network belongs to the member: its ``model.json`` agrees with the journal record."""
    record = chosen.record
    path = chosen.weights_dir / MODEL_JSON  # type: ignore[operator]
    problems = []
    recorded = record.to_json()
    for name in ("key", "genome", "seed", "fitness", "errors"):
        if meta.get(name) != recorded[name]:
            problems.append(f"{name} {meta.get(name)!r} (the journal has {recorded[name]!r})")
    if network.architecture.to_dict() != recorded["architecture"]:
        problems.append(f"architecture {network.architecture.describe()} (the journal has {recorded['architecture']!r})")
    fingerprint = snapshot.info.data_fingerprint
    if meta.get("data_fingerprint") != fingerprint:
        problems.append(f"data_fingerprint {meta.get('data_fingerprint')!r} (the run has {fingerprint!r})")
    if problems:
        raise ModelFileError(f"{path}: does not match the member's record in evaluations.jsonl: " + "; ".join(problems))


# ---------------------------------------------------------------------------------------------
# the files
# ---------------------------------------------------------------------------------------------
def probe_inputs(network: Network, n: int = N_PROBE, seed: int = 0) -> np.ndarray:
    """``(n, n_inputs)`` inputs spanning the training range and 10 % beyond it on each side
    (minmax; ``mean +- 3.3 std`` for standard scaling), plus the corners of the range."""
    scaler = network.input_scaler
    if scaler.kind == "minmax":
        low, high = scaler.first, scaler.second
    else:
        low, high = scaler.first - 3 * scaler.second, scaler.first + 3 * scaler.second
    pad = 0.1 * (high - low)
    rng = np.random.default_rng(seed)
    inside = rng.uniform(low - pad, high + pad, size=(n, scaler.n_columns))
    corners = np.array([low, high, (low + high) / 2])
    return np.vstack([corners, inside])


def _build(
    snapshot: RunSnapshot, chosen: ChosenMember, network: Network, formats: tuple[str, ...], *,
    source: str, report: RetrainReport | None, warnings: list[str], row_split: Any = None,
    extra_files: ExtraFiles | None = None,
) -> tuple[dict[str, bytes], dict[str, float], dict[str, Any]]:
    arch = network.architecture
    x = probe_inputs(network)
    reference = network.predict(x)
    scale = np.maximum(np.abs(reference).max(axis=0), np.ptp(reference, axis=0))
    scale = np.where(scale > 0, scale, 1.0)
    files: dict[str, bytes] = {}
    checks: dict[str, float] = {"safetensors": 0.0}
    exports: dict[str, Any] = {
        "safetensors": {"file": MODEL_WEIGHTS, "dtype": "float64", "reads": "this model.json"},
    }
    header = {"key": chosen.key, "run": snapshot.name, "inputs": list(arch.inputs), "outputs": list(arch.outputs)}
    units = {"input_units": [unit_of(n) for n in arch.inputs], "output_units": [unit_of(n) for n in arch.outputs]}

    from ga_nas.columns import DERIVED

    derived = {name: " / ".join(DERIVED[name]) for name in arch.inputs if name in DERIVED}
    caller_computes = (
        {"derived_inputs": derived, "note": "the caller computes each derived input from its measured signals"}
        if derived else {}
    )
    if "torchscript" in formats:
        import torch

        from ga_nas.export.torchscript import EXTRA_FILE, run_torchscript, torchscript_bytes

        data = torchscript_bytes(network, {**header, **units, "architecture": arch.to_dict()})
        checks["torchscript"] = _check_form("TorchScript", run_torchscript(data, x), reference, scale)
        files[TORCHSCRIPT_FILE] = data
        exports["torchscript"] = {
            "file": TORCHSCRIPT_FILE, "dtype": "float64", "torch": torch.__version__,
            "takes": "raw inputs (n, n_inputs), any float dtype", "gives": "outputs in original units (n, n_outputs)",
            "metadata": f"extra file {EXTRA_FILE}", "max_abs_diff": checks["torchscript"], **caller_computes,
        }
    if "onnx" in formats:
        import onnx
        import onnxruntime

        from ga_nas.export.onnx_graph import INPUT_NAME, OPSET, OUTPUT_NAME, onnx_bytes, run_onnx

        props = {**header, "inputs": ",".join(arch.inputs), "outputs": ",".join(arch.outputs),
                 **{k: ",".join(v) for k, v in units.items()}}
        data = onnx_bytes(network, props, doc_string=f"ga-nas network {arch.describe()} of run {snapshot.name}")
        checks["onnx"] = _check_form("ONNX", run_onnx(data, x), reference, scale)
        files[ONNX_FILE] = data
        exports["onnx"] = {
            "file": ONNX_FILE, "dtype": "float64", "opset": OPSET, "input": INPUT_NAME, "output": OUTPUT_NAME,
            "onnx": onnx.__version__, "onnxruntime": onnxruntime.__version__,
            "takes": "raw inputs (n, n_inputs) float64", "gives": "outputs in original units (n, n_outputs)",
            "max_abs_diff": checks["onnx"], **caller_computes,
        }
    exports["checked_on"] = f"{len(x)} probe inputs over the training range and 10 % beyond"

    files[HISTORY_CSV] = _history_csv(snapshot, warnings)
    files.update(run_plots(snapshot))
    extra = _model_extra(snapshot, chosen, source=source, report=report, exports=exports)
    if row_split is not None:
        files[SPLIT_CSV] = row_split.to_csv().encode("utf-8")
        extra["data_split"] = data_split_entry(row_split, snapshot.info.data_fingerprint)

    with tempfile.TemporaryDirectory(prefix="ga-nas-export-") as tmp:
        stage = Path(tmp)
        # model.json records the SHA-256 of every exported file and of its own content
        save_network(network, stage, extra=extra, companions=files)
        weights = (stage / MODEL_WEIGHTS).read_bytes()
        text = (stage / MODEL_JSON).read_bytes()
        doc = json.loads(text.decode("utf-8"))
        reloaded, _ = load_network_with_metadata(stage)
        more = dict(extra_files(stage)) if extra_files is not None else {}
    if not reloaded.same_as(network):  # pragma: no cover - a bug in save/load, never the user's input
        raise RuntimeError("export: the saved network does not load back identically")
    files = {MODEL_JSON: text, MODEL_WEIGHTS: weights, **files, **more}
    return files, checks, doc


def _check_form(name: str, got: np.ndarray, reference: np.ndarray, scale: np.ndarray) -> float:
    if got.shape != reference.shape:  # pragma: no cover - a bug in the exporter
        raise RuntimeError(f"export: the {name} model gives shape {got.shape}, expected {reference.shape}")
    diff = float(np.max(np.abs(got - reference)))
    worst = float(np.max(np.abs(got - reference) / scale))
    if not np.isfinite(worst) or worst > FORMAT_TOLERANCE:  # pragma: no cover - a bug in the exporter
        raise RuntimeError(f"export: the {name} model differs from the network by {diff:.3g} (relative {worst:.3g})")
    return diff


def _history_csv(snapshot: RunSnapshot, warnings: list[str]) -> bytes:
    """The run's ``history.csv`` as it is; if lines of it do not read, the rows that do (the
    lines left out are named in ``warnings``)."""
    from ga_nas.atomic import csv_text
    from ga_nas.storage.history import HISTORY_COLUMNS, read_history

    path = snapshot.directory.history_path
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return (",".join(HISTORY_COLUMNS) + "\n").encode("utf-8")
    problems: list[str] = []
    rows = read_history(path, problems)
    if not problems:
        return data
    warnings += [f"{problem}; left out of {HISTORY_CSV}" for problem in problems]
    return csv_text(HISTORY_COLUMNS, (row.to_csv_row() for row in rows)).encode("utf-8")


def _model_extra(
    snapshot: RunSnapshot, chosen: ChosenMember, *, source: str, report: RetrainReport | None, exports: dict[str, Any],
) -> dict[str, Any]:
    record = chosen.record
    info = snapshot.info
    training = dict(snapshot.config.get("training") or {})
    if "scaling" in training:
        training["scaling"] = (snapshot.config.get("data") or {}).get("scaling", training["scaling"])
    recorded = record.to_json()
    errors = recorded["errors"] or {}
    return {
        "genome": record.genome,
        "fitness": record.fitness,
        "errors": {split: errors.get(split) or {} for split in ("train", "val", "test")},
        "errors_meaning": "RMSE of each output in its original units, per split; the fitness uses val only",
        "seed": record.seed,
        "data_fingerprint": info.data_fingerprint,
        # the mu_u definition of the training data (Eq. 3.22 lateral, or resultant); the estimator
        # derives mu with it. Data without a record: lateral; runs from before it was recorded: resultant.
        "utilisation": (info.data_utilisation or "lateral") if "data_utilisation" in info.present else "resultant",
        "key": chosen.key,
        "rank": chosen.rank,
        "generation": record.generation,
        "accuracy": record.accuracy,
        "nrmse": recorded["nrmse"],
        "epochs": record.epochs,
        "stop_reason": record.stop_reason,
        "run_name": snapshot.name,
        "config_hash": info.config_hash,
        "run": {
            "dir": str(snapshot.path.resolve()),
            "status": snapshot.status.value,
            "stop_reason": info.stop_reason,
            "generations_done": snapshot.generations_done,
            "generations": snapshot.n_generations,
            "evaluations": len(snapshot.records),
            "created": info.created,
            "finished": info.finished,
            "data_source": info.data_source,
            "data_rows": info.data_rows,
            "versions": info.versions,
        },
        "trainer": training,
        "weights_source": source,
        "retrain": None if report is None else report.to_dict(),
        "exports": exports,
        "exported": datetime.now(UTC).isoformat(timespec="seconds"),
    }

