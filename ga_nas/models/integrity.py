"""One integrity rule for every model folder: SHA-256s over ``model.json`` and every file beside it.

Every folder :func:`ga_nas.models.save_network` writes (an export, a network a run keeps in
``weights/<slug>/``, a network ``ga-nas train`` saves) records in its ``model.json``:

- ``files``: ``{file name: SHA-256 (hex)}`` of every file of the folder ga-nas wrote besides
  ``model.json`` (the weights always; an export also its history, plots, TorchScript, ONNX);
- ``model_json_sha256``: the SHA-256 (hex) of the canonical form of ``model.json``: the parsed
  document without the key ``model_json_sha256`` itself, written as
  ``json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)``
  and encoded in UTF-8. The form depends on the content only (not on indentation, key order or
  escapes), so the same network gives the same digest in any process; ``files`` is part of
  the content, so the digest covers the digests of the other files too.

:func:`check_model_folder` verifies them, and every loader goes through it:
:func:`ga_nas.models.load_network_with_metadata` (and so ``ga-nas predict``, ``evaluate``,
``estimate``, ``export`` from a run's ``weights/`` folder, :class:`~ga_nas.estimator.FrictionEstimator`
and any exporter built on the loader). A file that changed is a
:class:`~ga_nas.errors.ModelFileError` naming it and what did not match. A file listed in
``files`` but absent is allowed unless it is the weights (a plot or the history removed: no
loader reads them).

**Folders written before this rule** still load, with one :class:`ModelIntegrityWarning`:

- ``files`` but no ``model_json_sha256`` (exports of earlier versions): the listed files are
  verified; ``model.json`` itself is not covered, so an edit of its scaling statistics, layer
  list, activations or metadata goes undetected;
- neither (networks saved by ``train`` or kept by a run of earlier versions, and hand-written
  model folders): nothing is covered, neither ``model.json`` nor the weights.

These digests find damage and edits made without ga-nas. They are not signatures: whoever may
write the folder can recompute them (:func:`sealed` does). Protect model folders with file
permissions.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ga_nas.errors import GaNasWarning, ModelFileError

#: The key of ``model.json`` holding the SHA-256 of its own canonical form.
INTEGRITY_KEY = "model_json_sha256"
#: The key of ``model.json`` mapping the other files of the folder to their SHA-256.
FILES_KEY = "files"

#: What :func:`check_model_folder` found: both digests checked, the files only, nothing.
SEALED, FILES_ONLY, UNSEALED = "sealed", "files only", "unsealed"


class ModelIntegrityWarning(GaNasWarning):
    """A model folder written before ga-nas recorded the SHA-256 of ``model.json``: it loads, but
    what its digests do not cover could have been changed without notice (see the module docstring)."""


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def canonical_model_json(doc: Mapping[str, Any]) -> bytes:
    """The canonical form of a ``model.json`` document (see the module docstring)."""
    content = {k: v for k, v in doc.items() if k != INTEGRITY_KEY}
    return json.dumps(content, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode(
        "utf-8"
    )


def model_json_digest(doc: Mapping[str, Any]) -> str:
    """The SHA-256 (hex) of :func:`canonical_model_json` of ``doc``."""
    return sha256_hex(canonical_model_json(doc))


def sealed(doc: Mapping[str, Any], files: Mapping[str, bytes]) -> dict[str, Any]:
    """``doc`` with ``files`` (the SHA-256 of each of ``files``' contents, by name) and
    ``model_json_sha256`` over the result."""
    out = {k: v for k, v in doc.items() if k not in (FILES_KEY, INTEGRITY_KEY)}
    out[FILES_KEY] = {name: sha256_hex(data) for name, data in sorted(files.items())}
    out[INTEGRITY_KEY] = model_json_digest(out)
    return out


def check_model_folder(
    directory: Path,
    doc: Mapping[str, Any],
    read: Callable[[str], bytes | None],
    *,
    required: tuple[str, ...] = (),
    warn: bool = True,
) -> str:
    """Verify the digests of the model folder ``directory`` whose ``model.json`` is ``doc``.

    ``read(name)`` gives the bytes of a file of the folder (``None``: absent); the loader passes
    the bytes it goes on to parse, so what is verified is what is used. ``required``: files that
    must be listed in a sealed ``files`` (the weights). Returns :data:`SEALED`,
    :data:`FILES_ONLY` or :data:`UNSEALED`; warns (:class:`ModelIntegrityWarning`) for the last
    two unless ``warn`` is false. Raises :class:`ModelFileError` naming the file that changed.
    """
    json_path = directory / "model.json"
    recorded = doc.get(INTEGRITY_KEY)
    files = doc.get(FILES_KEY)
    if recorded is not None:
        actual = model_json_digest(doc)
        if actual != recorded:
            raise ModelFileError(
                f"{json_path}: its content does not match the SHA-256 it records ({INTEGRITY_KEY} "
                f"{str(recorded)[:16]}..., the content gives {actual[:16]}...); the file was changed after "
                "ga-nas wrote it (export or save the network again)"
            )
        if files is None:
            raise ModelFileError(f"{json_path}: records {INTEGRITY_KEY} but no {FILES_KEY!r}; the file was changed")
    if files is not None:
        _check_files(directory, json_path, files, read, required if recorded is not None else ())
    status = SEALED if recorded is not None else FILES_ONLY if files is not None else UNSEALED
    if warn and status != SEALED:
        uncovered = "model.json is not" if status == FILES_ONLY else "neither model.json nor the weights are"
        warnings.warn(
            f"{json_path}: written before ga-nas recorded the SHA-256 of model.json; {uncovered} protected "
            "against changes (export or save the network again to protect it)",
            ModelIntegrityWarning,
            stacklevel=4,
        )
    return status


def _check_files(
    directory: Path, json_path: Path, files: Any, read: Callable[[str], bytes | None], required: tuple[str, ...]
) -> None:
    if not isinstance(files, dict) or not all(isinstance(v, str) for v in files.values()):
        raise ModelFileError(f"{json_path}: {FILES_KEY} must map file names to SHA-256 digests, not {files!r}")
    for name in required:
        if name not in files:
            raise ModelFileError(f"{json_path}: {FILES_KEY} lacks {name!r}, whose SHA-256 ga-nas always records")
    for name, digest in sorted(files.items()):
        if Path(name).is_absolute() or ".." in Path(name).parts or "/" in name or "\\" in name:
            raise ModelFileError(f"{json_path}: {FILES_KEY} names {name!r}, which is not a file of the model folder")
        data = read(name)
        if data is None:
            continue  # a plot or the history removed: no loader reads them (a missing weights file is named by the loader)
        actual = sha256_hex(data)
        if actual != digest:
            raise ModelFileError(
                f"{directory / name}: its SHA-256 is {actual[:16]}..., model.json records {digest[:16]}...; "
                "the file was changed after ga-nas wrote it (export or save the network again)"
            )


__all__ = [
    "FILES_KEY",
    "INTEGRITY_KEY",
    "ModelIntegrityWarning",
    "canonical_model_json",
    "check_model_folder",
    "model_json_digest",
    "sealed",
    "sha256_hex",
]
