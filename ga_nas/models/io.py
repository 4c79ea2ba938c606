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

The schema is one pydantic model, :class:`ga_nas.models.document.ModelDocument`: the document is
written through it and every load validates it (then checks it against the tensors).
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
from ga_nas.encoding import Architecture
from ga_nas.errors import GaNasError, ModelFileError, OutputExistsError, option
from ga_nas.models.document import MODEL_WEIGHTS, SCHEMA_VERSION, ModelDocument, read_model_document
from ga_nas.models.integrity import FILES_KEY, INTEGRITY_KEY, check_model_folder, sealed
from ga_nas.models.network import Layer, Network
from ga_nas.models.scaling import Scaler

MODEL_JSON = "model.json"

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
    # through the one schema: what is written is what every loader reads (ga_nas.models.document)
    return ModelDocument.model_validate(doc).to_json()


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
    if not isinstance(doc, dict):
        raise ModelFileError(f"{json_path}: the top level must be a JSON object")
    weights_name = doc.get("weights_file", MODEL_WEIGHTS)
    if not isinstance(weights_name, str) or "/" in weights_name or "\\" in weights_name or weights_name in ("", ".", ".."):
        raise ModelFileError(f"{json_path}: weights_file {weights_name!r} must be a file name in the same folder")
    blob = _read_bytes(directory / weights_name)
    tensors = _read_tensors(directory / weights_name, blob)

    def read(name: str) -> bytes | None:
        return blob if name == weights_name else _read_bytes(directory / name)

    # the SHA-256s first, on the very bytes parsed: an edited file is named as edited
    check_model_folder(directory, doc, read, required=(weights_name,), warn=warn_unprotected)
    document = read_model_document(doc, json_path)
    return _network(document, tensors, json_path), doc


def _network(document: ModelDocument, tensors: Mapping[str, np.ndarray], json_path: Path) -> Network:
    """The network ``document`` describes, its layers from ``tensors`` (checked against them)."""
    scaling = document.scaling
    in_scaler = _scaler(scaling.kind, scaling.inputs, "inputs", json_path)
    out_scaler = _scaler(scaling.output_kind, scaling.outputs, "outputs", json_path)
    layers = _layers(document, tensors, json_path)
    n_out = layers[-1].weight.shape[0]
    _that(n_out == len(document.outputs), json_path,
          f"the last layer gives {n_out} outputs, but the outputs list has {len(document.outputs)}")
    try:
        arch = Architecture(
            document.input_names, document.output_names,
            tuple(layer.weight.shape[0] for layer in layers[:-1]),
            tuple(layer.activation for layer in layers[:-1]),
            layers[-1].activation,
        )
    except GaNasError as exc:
        raise ModelFileError(f"{json_path}: {exc.raw_message}") from None
    if document.architecture is not None:
        try:
            stated = Architecture.from_dict(document.architecture)
        except (GaNasError, TypeError, ValueError, AttributeError) as exc:
            raise ModelFileError(f"{json_path}: architecture: {exc}") from None
        _that(stated == arch, json_path, f"architecture {stated.describe()} does not match the layers ({arch.describe()})")
    return Network(arch, in_scaler, out_scaler, tuple(layers))


def _that(ok: bool, path: Path, message: str) -> None:
    if not ok:
        raise ModelFileError(f"{path}: {message}")


def _scaler(kind: str, stats: Mapping[str, Any], group: str, path: Path) -> Scaler:
    try:
        return Scaler.stats_from_json(kind, stats)  # type: ignore[arg-type]
    except ValueError as exc:
        raise ModelFileError(f"{path}: scaling.{group}: {exc}") from None


def _layers(document: ModelDocument, tensors: Mapping[str, np.ndarray], path: Path) -> list[Layer]:
    """The weight layers of ``document``, each checked against the previous one's width."""
    n_in = len(document.inputs)
    layers = []
    for i, entry in enumerate(document.layers):
        where = f"layers[{i}]"
        w = _tensor(tensors, entry.weight, f"{where}.weight", document.weights_file, path)
        b = _tensor(tensors, entry.bias, f"{where}.bias", document.weights_file, path)
        _that(w.ndim == 2, path, f"{where}: tensor {entry.weight!r} has shape {w.shape}, expected (out, in)")
        _that(w.shape[1] == n_in, path,
              f"{where}: weight shape {w.shape} takes {w.shape[1]} inputs, but the previous "
              f"{'layer gives' if i else 'inputs list has'} {n_in}")
        _that(w.shape[0] >= 1, path, f"{where}: weight shape {w.shape} has no output")
        _that(b.shape == (w.shape[0],), path, f"{where}: bias shape {b.shape} does not match weight shape {w.shape}")
        _that(bool(np.all(np.isfinite(w)) and np.all(np.isfinite(b))), path, f"{where}: weights are not all finite")
        layers.append(Layer(w, b, entry.activation))
        n_in = w.shape[0]
    return layers


def _tensor(tensors: Mapping[str, np.ndarray], name: str, where: str, weights_name: str, path: Path) -> np.ndarray:
    _that(name in tensors, path, f"{where}: tensor {name!r} is not in {weights_name}")
    value = tensors[name]
    _that(value.dtype.kind == "f", path, f"{where}: tensor {name!r} has dtype {value.dtype}, expected float")
    return value.astype(np.float64)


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
