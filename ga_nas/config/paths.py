"""File references inside a configuration: resolved relative to the file that holds them.

One resolver for every path a run configuration may hold, so that a config runs the same
from any working folder and a missing file is reported under the key that names it::

    data.path                  a CSV or Parquet file
    data.generate              a dataset spec file (inlined; its own paths are relative to it)
    data.generate.tyre.tir     a .tir property file (not ``builtin:...``)
    data.generate.vehicle      a vehicle parameter file (not ``builtin:...``)

A value given as an override (``data.path=x.csv`` in ``overrides``; on the command line, its
set option) is relative to the working folder, as any command-line path is. Absolute paths and ``builtin:`` references are kept.

Three entry points, all before or after validation, none inside a validator (no model touches
the file system):

- :func:`resolve_config_paths`: a config file's raw document, relative to its folder
  (:func:`ga_nas.config.load_config`);
- :func:`inline_spec_files`: only the spec file under ``data.generate``, read and inlined
  (:func:`ga_nas.config.validate`, with the working folder: a config built in Python);
- :func:`ga_nas.config.run.resolve_run_paths` (with :func:`absolute_ref`): a validated
  :class:`~ga_nas.config.run.RunConfig` made absolute when a run starts, so that the run
  directory's config means the same from any folder.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from ga_nas.errors import ConfigError, option

#: The dotted keys of a run configuration that hold file references.
RUN_PATH_KEYS: tuple[str, ...] = ("data.path", "data.generate", "data.generate.tyre.tir", "data.generate.vehicle")

#: Keys inside a dataset spec (relative to the spec) that hold file references.
SPEC_PATH_KEYS: tuple[str, ...] = ("tyre.tir", "vehicle")


def resolve_ref(ref: str, key: str, base: Path, *, origin: str, must_exist: bool = True) -> str:
    """``ref`` as an absolute path, relative to ``base``; with ``must_exist``, :class:`ConfigError`
    naming ``key`` if there is no such file. ``origin`` says what ``base`` is, for the message."""
    if ref.startswith("builtin:") or Path(ref).is_absolute():
        if must_exist and not ref.startswith("builtin:") and not Path(ref).exists():
            raise ConfigError(f"{key}: {ref}: no such file")
        return ref
    path = (base / ref).resolve()
    if must_exist and not path.exists():
        hint = ""
        if (Path.cwd() / ref).exists() and base.resolve() != Path.cwd().resolve():
            rel = Path(os.path.relpath(Path.cwd().joinpath(ref).resolve(), base.resolve()))
            better = f"write {rel.as_posix()!r}"
            hint = f"; it exists relative to the working folder: paths in a config are relative to its file, {better}"
        raise ConfigError(f"{key}: {ref!r}: no such file relative to {origin} ({base.resolve()}){hint}")
    return str(path)


def _get(data: Mapping[str, Any], dotted: str) -> Any:
    node: Any = data
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _set(data: dict[str, Any], dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    node = data
    for part in parts[:-1]:
        node = node[part]
    node[parts[-1]] = value


def _from_command_line(key: str, cli_keys: Iterable[str]) -> bool:
    return any(key == k or key.startswith(k + ".") for k in cli_keys)


def absolute_ref(ref: str, base: Path) -> str:
    """``ref`` absolute against ``base``; ``builtin:`` references and absolute paths as they are."""
    return ref if ref.startswith("builtin:") or Path(ref).is_absolute() else str((base / ref).resolve())


def _inlined_spec(resolved: str) -> dict[str, Any]:
    """The spec file at ``resolved`` (absolute), its own file references absolute relative to it."""
    from ga_nas.config.loading import read_yaml

    spec = read_yaml(resolved)
    spec_dir = Path(resolved).parent
    for inner in SPEC_PATH_KEYS:
        ref = _get(spec, inner)
        if isinstance(ref, str):
            _set(spec, inner, resolve_ref(ref, f"data.generate.{inner} (in {resolved})", spec_dir,
                                          origin="the spec file's folder", must_exist=False))
    return spec


def inline_spec_files(data: Any, base: Path, *, origin: str = "the working folder") -> Any:
    """The raw run configuration ``data`` with a spec file named by ``data.generate`` (a path,
    relative to ``base``) read and inlined, its own references made absolute relative to the
    spec file (a copy; ``data`` itself if it names no spec file). :class:`ConfigError` naming
    ``data.generate`` if there is no such file."""
    value = _get(data, "data.generate")
    if not isinstance(value, (str, Path)):
        return data
    out = copy.deepcopy(dict(data))
    resolved = resolve_ref(str(value), "data.generate", base, origin=origin)
    _set(out, "data.generate", _inlined_spec(resolved))
    return out


def resolve_config_paths(
    data: Mapping[str, Any], base: Path, *, cli_keys: Iterable[str] = (), source: str = "the config file"
) -> dict[str, Any]:
    """A copy of the raw run configuration ``data`` with its file references absolute.

    ``base``: the folder of the config file; ``cli_keys``: the dotted keys set by overrides
    (their paths are relative to the working folder). A spec file under ``data.generate`` is
    read and inlined, its own references made absolute relative to the spec file.
    """
    out = copy.deepcopy(dict(data))
    cli_keys = list(cli_keys)
    for key in RUN_PATH_KEYS:
        value = _get(out, key)
        if not isinstance(value, str):
            continue
        if _from_command_line(key, cli_keys):
            folder, origin = Path.cwd(), f"the working folder ({option('overrides')})"
        else:
            folder, origin = base, f"{source}'s folder"
        # a missing data file is reported when the data is read (data.path: ...), after the
        # whole config has been validated; a spec file must be read now, to inline it
        resolved = resolve_ref(value, key, folder, origin=origin, must_exist=key == "data.generate")
        _set(out, key, _inlined_spec(resolved) if key == "data.generate" else resolved)
    return out


__all__ = [
    "RUN_PATH_KEYS",
    "SPEC_PATH_KEYS",
    "inline_spec_files",
    "resolve_config_paths",
    "absolute_ref",
    "resolve_ref",
]
