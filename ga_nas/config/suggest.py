"""Help for a misspelt key: the keys a section allows, and the nearest of them (difflib).

:func:`allowed_keys` walks a configuration model along the path the user wrote
(``ga.populaton`` -> the fields of ``GaConfig``), following a discriminated union by the
``kind`` the data gives (or the kind a union takes by default), lists and mappings of sections
included. :func:`unknown_key_message` builds the message that :mod:`ga_nas.config.loading`
prints for an unknown key.
"""

from __future__ import annotations

import difflib
import typing
from collections.abc import Sequence
from typing import Any

from pydantic import BaseModel

from ga_nas.config.annotations import literals, models_in, strip, union_args


def _keys(model: type[BaseModel]) -> list[str]:
    return [info.alias or name for name, info in model.model_fields.items()]


def _pick(models: list[type[BaseModel]], node: Any) -> type[BaseModel] | None:
    if len(models) == 1:
        return models[0]
    kind = node.get("kind") if isinstance(node, dict) else None
    for m in models:
        info = m.model_fields.get("kind")
        if info is None:
            continue
        kinds = literals(info.annotation)
        if kind is not None and kind in kinds:
            return m
        if kind is None and not info.is_required():
            return m  # the union's default kind (the one a shorthand without kind gets)
    return None


def _field_models(model: type[BaseModel], key: str) -> tuple[list[type[BaseModel]], str]:
    """The section models under ``key`` of ``model`` and how they sit there ('' | '[]' | '{}')."""
    for name, info in model.model_fields.items():
        if key not in (name, info.alias):
            continue
        models = models_in(info.annotation)
        if models:
            return models, ""
        inner, _ = strip(info.annotation)
        for arg in union_args(inner) or (inner,):
            arg, _ = strip(arg)
            origin, args = typing.get_origin(arg), typing.get_args(arg)
            if origin in (list, tuple) and args and models_in(args[0]):
                return models_in(args[0]), "[]"
            if origin is dict and len(args) == 2 and models_in(args[1]):
                return models_in(args[1]), "{}"
        return [], ""
    return [], ""


def allowed_keys(model: type[BaseModel], section: Sequence[Any], data: Any) -> list[str] | None:
    """The keys allowed in the section at path ``section`` (a list of keys and list indices)
    of ``data`` validated as ``model``; ``None`` where the path cannot be followed."""
    current: type[BaseModel] | None = model
    node = data
    parts = list(section)
    i = 0
    while i < len(parts):
        if current is None:
            return None
        part = parts[i]
        models, how = _field_models(current, str(part))
        node = node.get(part) if isinstance(node, dict) else None
        if how in ("[]", "{}"):
            i += 1
            if i >= len(parts):
                return None  # the list or mapping itself
            index = parts[i]
            if isinstance(node, list) and isinstance(index, int) and 0 <= index < len(node):
                node = node[index]
            elif isinstance(node, dict):
                node = node.get(index)
            else:
                node = None
        current = _pick(models, node) if models else None
        i += 1
    return _keys(current) if current is not None else None


def unknown_key_message(key: str, allowed: Sequence[str] | None) -> str:
    """``unknown key; did you mean 'population'? (allowed here: ...)``."""
    if not allowed:
        return "unknown key (check the spelling; see docs/configuration.md or `ga-nas config schema`)"
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    if not close:
        lowered = {a.lower(): a for a in allowed}
        close = [lowered[key.lower()]] if key.lower() in lowered else []
    hint = f"did you mean {close[0]!r}? " if close else ""
    return f"unknown key; {hint}(allowed here: {', '.join(allowed)})"
