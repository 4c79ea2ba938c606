"""A run's configuration identity: its document, its hash, and what a resume may change.

The hash leaves out :data:`ga_nas.config.run.RESUMABLE_CHANGES` (the keys a resume may change:
the generation count and where the work runs) and the keys of :data:`ga_nas.config.run.LATER_KEYS`
while they hold the value of the runs made before they existed; any other difference from the
configuration the run started with is refused, naming the keys that differ.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ga_nas.config import validate
from ga_nas.config.run import LATER_KEYS, RESUMABLE_CHANGES, RunConfig
from ga_nas.errors import ConfigError
from ga_nas.storage.reader import RunReader
from ga_nas.storage.run_info import RunInfo


def config_document(config: RunConfig) -> dict[str, Any]:
    """The configuration as plain JSON data, every default filled in (``config.yaml``'s content)."""
    return config.model_dump(mode="json", exclude_none=False)


def without(doc: Mapping[str, Any], dotted: tuple[str, ...]) -> dict[str, Any]:
    """A copy of ``doc`` without the dotted keys ``dotted``."""
    out = json.loads(json.dumps(doc))
    for key in dotted:
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.get(part, {})
        if isinstance(node, dict):
            node.pop(parts[-1], None)
    return out


def identity_document(doc: Mapping[str, Any], leave_out: tuple[str, ...] = RESUMABLE_CHANGES) -> dict[str, Any]:
    """``doc`` (a configuration document) without the keys ``leave_out`` and without the
    :data:`~ga_nas.config.run.LATER_KEYS` that hold their older value (absent in older runs)."""
    out = without(doc, leave_out)
    at_old_value = tuple(key for key, value in LATER_KEYS.items() if _get(out, key, value) == value)
    return without(out, at_old_value)


def _get(doc: Mapping[str, Any], dotted: str, default: Any) -> Any:
    node: Any = doc
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return default
        node = node[part]
    return node


def config_hash(config: RunConfig) -> str:
    """SHA-256 of the configuration, leaving out what a resume may change (and the later keys at
    their older value)."""
    doc = identity_document(config_document(config))
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    """The dotted keys whose values differ between the documents ``a`` and ``b``."""
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[str] = []
        for key in sorted(set(a) | set(b)):
            out += differences(a.get(key), b.get(key), f"{prefix}{key}.")
        return out
    return [] if a == b else [prefix.rstrip(".")]


def load_run_config(run: str | Path | RunReader, info: RunInfo | None = None) -> RunConfig:
    """The validated configuration of a run (``config.yaml``; ``run``: its directory or its
    reader, ``info``: its ``run.json`` when already read), refused when it differs from the one
    in ``run.json`` in anything a resume may not change."""
    reader = run if isinstance(run, RunReader) else RunReader(run)
    info = info if info is not None else reader.info()
    path = reader.rd.config_path
    config = validate(RunConfig, reader.config_document(), str(path))
    if isinstance(info.config, Mapping):
        changed = differences(identity_document(dict(info.config)), identity_document(config_document(config)))
        if changed and info.config_hash == config_hash(config):
            # config.yaml still has the hash the run started with: the copy in run.json was edited
            raise ConfigError(
                f"{reader.rd.run_json}: {', '.join(changed)} of the configuration it holds changed since the run "
                f"started (config.yaml and the recorded config hash still agree); restore run.json's config "
                "from config.yaml"
            )
        if changed:
            raise ConfigError(
                f"{path}: {', '.join(changed)} changed since the run started; a resume may change only "
                f"{', '.join(RESUMABLE_CHANGES)}"
            )
    return config


def with_changes(config: RunConfig, changes: Mapping[str, Any]) -> RunConfig:
    """``config`` with the dotted ``changes`` (only :data:`RESUMABLE_CHANGES`), validated again."""
    refused = sorted(k for k in changes if k not in RESUMABLE_CHANGES)
    if refused:
        raise ConfigError(
            f"resume: {', '.join(refused)} cannot change when a run is resumed; only "
            f"{', '.join(RESUMABLE_CHANGES)} may"
        )
    if not changes:
        return config
    doc = config_document(config)
    for dotted, value in changes.items():
        section, key = dotted.split(".")
        doc[section][key] = value
    return validate(RunConfig, doc, "resume")
