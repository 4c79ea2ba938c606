"""Saving and loading a :class:`Network`: ``model.safetensors`` (weights) + ``model.json``.

``model.json`` (schema version 1; keys may be added, never renamed)::

    {"schema_version": 1,
     "inputs":  [{"name": "Fy", "unit": "N"}, ...],
     "outputs": [{"name": "alpha", "unit": "rad"}, ...],
     "scaling": {"kind": "minmax",
                 "inputs":  {"min": [...], "max": [...], "range": [-1, 1]},
                 "outputs": {"min": [...], "max": [...], "range": [0.1, 0.9]},  # "standard": "mean"/"std"
                 "outputs_kind": "minmax"},
     "layers":  [{"weight": "layers.0.weight", "bias": "layers.0.bias", "activation": "tanh"}, ...],
     "genome": ..., "fitness": ..., "errors": ..., "seed": ..., "data_fingerprint": ...,  # optional
     "versions": {"ga_nas": "...", "torch": "...", "safetensors": "..."}}

``layers`` run from input to output; ``weight`` has shape ``(out, in)`` and maps the scaled
inputs (``minmax``: ``2 (x - min) / (max - min) - 1``; ``standard``: ``(x - mean) / std``)
forward, ``a = activation(weight @ a + bias)``; the last layer's output is unscaled with
``scaling.outputs`` (``minmax``: ``min + (s - lo) (max - min) / (hi - lo)`` with ``range`` =
``[lo, hi]``, the range of the output activation, see :mod:`ga_nas.models.scaling`; files
without ``range`` or ``outputs_kind`` have ``[-1, 1]`` and the inputs' kind). A column with ``max == min`` (``std == 0``) is constant: as input it
scales to 0, as output it unscales to its constant (see :mod:`ga_nas.models.scaling`).

``files`` and ``model_json_sha256`` hold the SHA-256 of the other files and of ``model.json``'s
own canonical form; :func:`save_network` writes them and every load checks them
(:mod:`ga_nas.models.integrity`, which also says what a folder written before is not covered by).

Loading never unpickles; every problem raises :class:`~ga_nas.errors.ModelFileError` naming
the file and what is wrong.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.atomic import atomic_write_bytes, refuse_existing
from ga_nas.columns import unit_of
from ga_nas.encoding import ACTIVATIONS, Architecture
from ga_nas.errors import GaNasError, ModelFileError, OutputExistsError, option
from ga_nas.models.integrity import FILES_KEY, INTEGRITY_KEY, check_model_folder, sealed
from ga_nas.models.network import Layer, Network
from ga_nas.models.scaling import SCALING_KINDS, Scaler

SCHEMA_VERSION = 1
MODEL_JSON = "model.json"
MODEL_WEIGHTS = "model.safetensors"

_CORE_KEYS = frozenset(
    {"schema_version", "inputs", "outputs", "scaling", "layers", "versions", "architecture", "weights_file", "n_params",
     FILES_KEY, INTEGRITY_KEY}
)
#: Keys that later stages fill (the GA export); free-form JSON values.
EXTRA_KEYS: tuple[str, ...] = ("genome", "fitness", "errors", "seed", "data_fingerprint")

CONSTANT_COLUMN_RULE = (
    "a column with max == min (std == 0) is constant: as an input it scales to 0, "
    "as an output it unscales to its constant"
)


# ---------------------------------------------------------------------------------------------
# save
# ---------------------------------------------------------------------------------------------
def network_to_json(network: Network, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The ``model.json`` document of ``network`` (tensor names ``layers.<i>.weight/bias``)."""
    arch = network.architecture
    doc: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "inputs": [{"name": n, "unit": unit_of(n)} for n in arch.inputs],
        "outputs": [{"name": n, "unit": unit_of(n)} for n in arch.outputs],
        "scaling": {
            "kind": network.scaling,
            "inputs": network.input_scaler.stats_to_json(),
            "outputs": network.output_scaler.stats_to_json(),
            "outputs_kind": network.output_scaler.kind,
            "constant_columns": CONSTANT_COLUMN_RULE,
        },
        "layers": [
            {"weight": f"layers.{i}.weight", "bias": f"layers.{i}.bias", "activation": layer.activation}
            for i, layer in enumerate(network.layers)
        ],
        "architecture": arch.to_dict(),
        "n_params": network.n_params,
        "weights_file": MODEL_WEIGHTS,
        "versions": _versions(),
    }
    for key, value in (extra or {}).items():
        if key in _CORE_KEYS:
            raise ValueError(f"save_network: extra key {key!r} would overwrite a core key of model.json")
        doc[key] = _jsonable(value)
    return doc


def save_network(
    network: Network, directory: str | os.PathLike[str], *, extra: Mapping[str, Any] | None = None,
    overwrite: bool = False, companions: Mapping[str, bytes] | None = None,
) -> Path:
    """Write ``model.safetensors`` and ``model.json`` into ``directory`` (created if needed).

    Args:
        network: the network to save.
        directory: the target folder.
        extra: more top-level keys for ``model.json`` (``genome``, ``fitness``, ``errors``,
            ``seed``, ``data_fingerprint``, ...); JSON values, never core keys.
        overwrite: replace an existing model in ``directory``; otherwise that is an
            :class:`~ga_nas.errors.OutputExistsError` and nothing is written.
        companions: other files of the folder (name -> bytes) whose SHA-256 ``model.json``
            records beside the weights' (an export's plots and history); the caller writes them.

    Each file is written to a temporary file in the same folder and renamed into place, the
    weights first, so a reader never sees a ``model.json`` without its weights.
    """
    directory = Path(directory)
    doc = network_to_json(network, extra)
    if directory.exists() and not directory.is_dir():
        raise OutputExistsError(f"{directory}: exists and is not a folder")
    refuse_existing([directory / MODEL_JSON, directory / MODEL_WEIGHTS], force=overwrite, folder=directory,
                    option_name="overwrite")
    tensors = {}
    for i, layer in enumerate(network.layers):
        tensors[f"layers.{i}.weight"] = np.ascontiguousarray(layer.weight, dtype=np.float64)
        tensors[f"layers.{i}.bias"] = np.ascontiguousarray(layer.bias, dtype=np.float64)
    blob = safetensors_bytes(tensors, metadata={"format": "ga_nas", "schema_version": str(SCHEMA_VERSION)})
    text = model_json_text(sealed(doc, {**(companions or {}), MODEL_WEIGHTS: blob}))
    directory.mkdir(parents=True, exist_ok=True)
    # the weights first: a model.json never names weights that are not there
    atomic_write_bytes(directory / MODEL_WEIGHTS, blob)
    atomic_write_bytes(directory / MODEL_JSON, text)
    return directory


def model_json_text(doc: Mapping[str, Any]) -> bytes:
    """The bytes of ``model.json`` for ``doc`` (indented JSON, UTF-8, a final newline)."""
    return (json.dumps(doc, indent=2, allow_nan=False) + "\n").encode("utf-8")


def safetensors_bytes(tensors: Mapping[str, np.ndarray], metadata: Mapping[str, str]) -> bytes:
    """A safetensors file whose bytes depend on its content only.

    ``safetensors.numpy.save`` writes the metadata in the order of a Rust hash map, which is
    seeded per process: identical networks saved by two processes differ in bytes (and in the
    SHA-256 that an export records). Here the header is canonical JSON (sorted keys), the
    tensors are laid out in name order, and the header is padded with spaces to a multiple of 8
    bytes, as the format allows; the safetensors library reads the result like its own.
    """
    header: dict[str, Any] = {"__metadata__": {str(k): str(v) for k, v in sorted(metadata.items())}}
    chunks: list[bytes] = []
    offset = 0
    for name in sorted(tensors):
        array = np.ascontiguousarray(tensors[name])
        if array.dtype != np.float64:
            raise ValueError(f"safetensors_bytes: {name} is {array.dtype}; only float64 is written")
        data = array.astype("<f8", copy=False).tobytes()
        header[name] = {"dtype": "F64", "shape": list(array.shape), "data_offsets": [offset, offset + len(data)]}
        chunks.append(data)
        offset += len(data)
    text = json.dumps(header, sort_keys=True, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 8)
    return len(text).to_bytes(8, "little") + text + b"".join(chunks)


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    import ga_nas

    out = {"ga_nas": ga_nas.__version__}
    for dist in ("torch", "safetensors", "numpy"):
        try:
            out[dist] = version(dist)
        except PackageNotFoundError:  # pragma: no cover
            out[dist] = "unknown"
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"save_network: {value!r} cannot be written to JSON (not finite)")
    return value


# ---------------------------------------------------------------------------------------------
# load
# ---------------------------------------------------------------------------------------------
def load_network(directory: str | os.PathLike[str]) -> Network:
    """Read a network written by :func:`save_network` (or by hand, following the schema)."""
    return load_network_with_metadata(directory)[0]


def load_network_with_metadata(
    directory: str | os.PathLike[str], *, warn_unprotected: bool = True
) -> tuple[Network, dict[str, Any]]:
    """The network and the whole ``model.json`` document (extras such as ``genome`` included).

    The one loader of model folders: every command and class that reads a saved network calls
    it (an exporter to another format should too). It verifies the folder's SHA-256s
    (:func:`ga_nas.models.integrity.check_model_folder`) on the very bytes it parses, then the
    schema. ``warn_unprotected``: warn (:class:`~ga_nas.models.integrity.ModelIntegrityWarning`)
    for a folder written before ``model.json`` was covered; a caller that checks the network
    by other means (the export of a run, against its journal) may turn that off.
    """
    directory = Path(directory)
    json_path = directory / MODEL_JSON
    doc = _read_model_json(directory, json_path)
    check = _Checker(json_path)
    check.that(isinstance(doc, dict), "the top level must be a JSON object")
    weights_name = doc.get("weights_file", MODEL_WEIGHTS)
    check.that(isinstance(weights_name, str) and "/" not in weights_name and "\\" not in weights_name
               and weights_name not in ("", ".", ".."),
               f"weights_file {weights_name!r} must be a file name in the same folder")
    blob = _read_bytes(directory / weights_name)
    tensors = _read_tensors(directory / weights_name, blob)

    def read(name: str) -> bytes | None:
        return blob if name == weights_name else _read_bytes(directory / name)

    check_model_folder(directory, doc, read, required=(weights_name,), warn=warn_unprotected)
    version = doc.get("schema_version")
    check.that("schema_version" in doc, "missing key 'schema_version'")
    check.that(
        version == SCHEMA_VERSION and not isinstance(version, bool),
        f"schema_version {version!r} is not supported (this ga-nas reads {SCHEMA_VERSION})",
    )
    inputs = check.signal_list(doc, "inputs")
    outputs = check.signal_list(doc, "outputs")
    scaling = check.key(doc, "scaling", dict)
    kind = check.key(scaling, "kind", str, where="scaling")
    check.that(kind in SCALING_KINDS, f"scaling.kind {kind!r} is not one of {', '.join(SCALING_KINDS)}")
    in_scaler = check.scaler(scaling, kind, "inputs", len(inputs))
    out_kind = scaling.get("outputs_kind", kind)  # older files: the kind of the inputs
    check.that(out_kind in SCALING_KINDS, f"scaling.outputs_kind {out_kind!r} is not one of {', '.join(SCALING_KINDS)}")
    out_scaler = check.scaler(scaling, out_kind, "outputs", len(outputs))
    layers = _layers(check, check.key(doc, "layers", list), tensors, len(inputs), weights_name)
    n_in = layers[-1].weight.shape[0]
    check.that(
        n_in == len(outputs),
        f"the last layer gives {n_in} outputs, but the outputs list has {len(outputs)}",
    )
    try:
        arch = Architecture(
            tuple(inputs),
            tuple(outputs),
            tuple(layer.weight.shape[0] for layer in layers[:-1]),
            tuple(layer.activation for layer in layers[:-1]),
            layers[-1].activation,
        )
    except GaNasError as exc:
        raise ModelFileError(f"{json_path}: {exc.raw_message}") from None
    if "architecture" in doc:
        try:
            stated = Architecture.from_dict(doc["architecture"])
        except (GaNasError, TypeError, ValueError, AttributeError) as exc:
            raise ModelFileError(f"{json_path}: architecture: {exc}") from None
        check.that(stated == arch, f"architecture {stated.describe()} does not match the layers ({arch.describe()})")
    return Network(arch, in_scaler, out_scaler, tuple(layers)), doc


def _layers(check: _Checker, layer_docs: list[Any], tensors: Mapping[str, np.ndarray], n_in: int,
            weights_name: str) -> list[Layer]:
    """The weight layers ``layers`` of model.json describes, ``n_in`` inputs to the first."""
    check.that(len(layer_docs) >= 1, "layers: at least one layer is required")
    layers = []
    for i, layer_doc in enumerate(layer_docs):
        where = f"layers[{i}]"
        check.that(isinstance(layer_doc, dict), f"{where} must be an object")
        act = check.key(layer_doc, "activation", str, where=where)
        check.that(act in ACTIVATIONS, f"{where}.activation {act!r} is not one of {', '.join(ACTIVATIONS)}")
        w = check.tensor(tensors, layer_doc, "weight", where, weights_name)
        b = check.tensor(tensors, layer_doc, "bias", where, weights_name)
        check.that(w.ndim == 2, f"{where}: tensor {layer_doc['weight']!r} has shape {w.shape}, expected (out, in)")
        check.that(
            w.shape[1] == n_in,
            f"{where}: weight shape {w.shape} takes {w.shape[1]} inputs, but the previous "
            f"{'layer gives' if i else 'inputs list has'} {n_in}",
        )
        check.that(w.shape[0] >= 1, f"{where}: weight shape {w.shape} has no output")
        check.that(b.shape == (w.shape[0],), f"{where}: bias shape {b.shape} does not match weight shape {w.shape}")
        check.that(bool(np.all(np.isfinite(w)) and np.all(np.isfinite(b))), f"{where}: weights are not all finite")
        layers.append(Layer(w, b, act))
        n_in = w.shape[0]
    return layers


def _read_model_json(directory: Path, json_path: Path) -> Any:
    if not directory.is_dir():
        raise ModelFileError(f"{directory}: no such model folder")
    if not json_path.is_file():
        from ga_nas.storage.run_dir import RunDirectory

        if RunDirectory(directory).exists():
            raise ModelFileError(
                f"{directory}: is a run folder, not a model folder; export one of its networks first: "
                f"ga-nas export {directory} {option('out')} DIR (then give DIR)"
            )
        raise ModelFileError(f"{json_path}: missing (a saved network is model.json + {MODEL_WEIGHTS})")
    try:
        return json.loads(json_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"{json_path}: cannot be read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise ModelFileError(f"{json_path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None


def _read_bytes(path: Path) -> bytes | None:
    """The bytes of ``path``, ``None`` if it is not a file."""
    try:
        return path.read_bytes()
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        return None
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot be read ({exc.strerror or exc})") from None


def _read_tensors(path: Path, blob: bytes | None) -> dict[str, np.ndarray]:
    from safetensors.numpy import load as safetensors_load

    if blob is None:
        raise ModelFileError(f"{path}: missing (the weights of model.json)")
    try:
        return safetensors_load(blob)
    except Exception as exc:  # safetensors raises its own error types for corrupt headers
        raise ModelFileError(f"{path}: not a valid safetensors file ({exc})") from None


class _Checker:
    """Raises :class:`ModelFileError` naming the file; small helpers for each part of the schema."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def that(self, ok: bool, message: str) -> None:
        if not ok:
            raise ModelFileError(f"{self.path}: {message}")

    def key(self, doc: Mapping[str, Any], key: str, kind: type, where: str = "") -> Any:
        name = f"{where}.{key}" if where else key
        self.that(key in doc, f"missing key {name!r}")
        value = doc[key]
        self.that(isinstance(value, kind) and not isinstance(value, bool),
                  f"{name} must be a {kind.__name__}, got {type(value).__name__}")
        return value

    def signal_list(self, doc: Mapping[str, Any], key: str) -> list[str]:
        items = self.key(doc, key, list)
        self.that(len(items) >= 1, f"{key}: at least one entry is required")
        names = []
        for i, item in enumerate(items):
            self.that(isinstance(item, dict), f"{key}[{i}] must be an object with 'name' and 'unit'")
            name = item.get("name")
            self.that(isinstance(name, str) and name != "", f"{key}[{i}].name must be a non-empty string")
            unit = item.get("unit", "")
            self.that(isinstance(unit, str), f"{key}[{i}].unit must be a string")
            names.append(name)
        self.that(len(set(names)) == len(names), f"{key}: repeated name in {names}")
        return names

    def scaler(self, scaling: Mapping[str, Any], kind: str, group: str, n: int) -> Scaler:
        stats = self.key(scaling, group, dict, where="scaling")
        a, b = ("min", "max") if kind == "minmax" else ("mean", "std")
        for stat in (a, b):
            values = stats.get(stat)
            self.that(isinstance(values, list), f"scaling.{group}.{stat} missing or not a list")
            self.that(len(values) == n, f"scaling.{group}.{stat} has {len(values)} entries, the {group} list has {n}")
            self.that(
                all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values),
                f"scaling.{group}.{stat} must hold finite numbers",
            )
        try:
            return Scaler.stats_from_json(kind, stats)  # type: ignore[arg-type]
        except ValueError as exc:
            raise ModelFileError(f"{self.path}: scaling.{group}: {exc}") from None

    def tensor(self, tensors: Mapping[str, np.ndarray], layer_doc: Mapping[str, Any], key: str, where: str,
               weights_name: str) -> np.ndarray:
        name = self.key(layer_doc, key, str, where=where)
        self.that(name in tensors, f"{where}.{key}: tensor {name!r} is not in {weights_name}")
        value = tensors[name]
        self.that(value.dtype.kind == "f", f"{where}.{key}: tensor {name!r} has dtype {value.dtype}, expected float")
        return value.astype(np.float64)
