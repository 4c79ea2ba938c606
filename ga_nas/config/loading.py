"""Loading YAML configuration files into validated models, with clear errors.

``load_config(path, Model)`` reads YAML with ``yaml.safe_load`` (never arbitrary objects),
applies ``key.sub=value`` overrides, validates, and turns a pydantic ``ValidationError``
into a :class:`~ga_nas.errors.ConfigError` whose message names the file, the dotted key,
the bad value and what is allowed.
"""

from __future__ import annotations

import contextlib
import copy
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from ga_nas.errors import ConfigError, option

M = TypeVar("M", bound=BaseModel)


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path``; errors name the file."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such configuration file")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:  # pragma: no cover - permissions and the like
        raise ConfigError(f"{path}: cannot be read ({exc.strerror})") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset {exc.start}); "
            "save the file as UTF-8"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the top level must be a mapping of keys, got {type(data).__name__}")
    return data


def parse_override(item: str) -> tuple[list[str], Any]:
    """Parse one ``key.sub=value`` override; the value is read as YAML (``1``, ``true``, ``[a, b]``)."""
    if "=" not in item:
        raise ConfigError(f"{option('overrides')} {item!r}: expected KEY=VALUE, for example ga.population=30")
    key, _, raw = item.partition("=")
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"{option('overrides')} {item!r}: the key must be a dotted path such as ga.population")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{option('overrides')} {item!r}: the value is not valid YAML: {exc}") from exc
    return key.split("."), value


def apply_overrides(data: Mapping[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """Return a copy of ``data`` with each ``key.sub=value`` override applied."""
    out = copy.deepcopy(dict(data))
    for item in overrides:
        parts, value = parse_override(item)
        node: Any = out
        for i, part in enumerate(parts[:-1]):
            child = node.get(part) if isinstance(node, dict) else None
            if child is None:
                child = {}
                node[part] = child
            elif not isinstance(child, dict):
                prefix = ".".join(parts[: i + 1])
                raise ConfigError(f"{option('overrides')} {item!r}: {prefix} is a value, not a section")
            node = child
        node[parts[-1]] = value
    return out


def format_validation_error(
    exc: ValidationError,
    source: str | None = None,
    data: Any = None,
    *,
    model: type[BaseModel] | None = None,
    overrides: Iterable[str] = (),
) -> str:
    """One readable line per problem: ``file: key.path: message (got value)``.

    ``data`` is the validated input; with it, the discriminator tags that pydantic puts
    into the locations of union members (``training.lm.epochs``) are dropped, so the path
    is the one the user wrote (``training.epochs``). With ``model``, an unknown key gets the
    nearest allowed key and the section's allowed keys; a problem with a value set by one of
    ``overrides`` (``key=value``) is blamed on that override, not on the file.
    """
    from ga_nas.config.suggest import allowed_keys, unknown_key_message

    cli = []
    for item in overrides:
        with contextlib.suppress(ConfigError):
            cli.append((".".join(parse_override(item)[0]), item))
    lines = []
    for err in exc.errors(include_url=False):
        path = _user_path(err["loc"], data)
        loc = ".".join(str(p) for p in path) or "(top level)"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            allowed = allowed_keys(model, path[:-1], data) if model is not None and path else None
            msg = unknown_key_message(str(path[-1]) if path else "", allowed)
        line = f"{loc}: {msg}"
        if not path and err["type"] == "value_error":
            # a check across sections (a model validator) names its keys in its message itself
            line = msg.removeprefix("Value error, ")
        if err["type"] != "extra_forbidden" and "input" in err and not isinstance(err["input"], dict):
            line += f" (got {err['input']!r})"
        given = [item for key, item in cli if loc == key or loc.startswith(key + ".")]
        if given:
            line = f"{option('overrides')} {given[-1]}: {line}"
        lines.append(line)
    prefix = f"{source}: " if source else ""
    if len(lines) == 1:
        return (prefix if not lines[0].startswith(option("overrides")) else "") + lines[0]
    if all(line.startswith(option("overrides")) for line in lines):
        prefix = ""
    return prefix + "invalid configuration:\n  " + "\n  ".join(lines)


def _user_path(loc: tuple[Any, ...], data: Any) -> list[Any]:
    path: list[Any] = []
    node = data
    tag_seen: dict[int, bool] = {}
    for i, part in enumerate(loc):
        if isinstance(part, str) and (part.startswith("function-") or part.endswith("]")):
            continue  # validator and union-member names, not keys
        if isinstance(node, dict):
            following = loc[i + 1] if i + 1 < len(loc) else None
            # a tag is the node's kind; or, for a kind filled in by a shorthand (``split:
            # {fractions: ...}``), a name that is not a key while the next one is
            is_tag = (node.get("kind") == part and (part not in node or following in node)) or (
                isinstance(part, str) and part not in node and following is not None and following in node
            ) or (
                # a tag that is also a key of the node: a scalar cannot have keys below it
                part in node and following is not None and not isinstance(node[part], (dict, list))
            )
            if is_tag and not tag_seen.get(id(node)):
                # pydantic puts the member's discriminator tag right after the union field
                # (``split.fractions.fractions`` for ``split: {kind: fractions, fractions: ...}``);
                # a key of the same name is told apart by what follows it.
                tag_seen[id(node)] = True
                continue
            if part in node:
                path.append(part)
                node = node[part]
                continue
            path.append(part)
            node = None
            continue
        if isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            path.append(part)
            node = node[part]
            continue
        path.append(part)
        node = None
    return path


def validate(
    model: type[M], data: Mapping[str, Any], source: str | None = None, *, overrides: Iterable[str] = ()
) -> M:
    """Validate ``data`` into ``model``, raising :class:`ConfigError` on failure.

    A model with file references (a ``resolve_file_paths`` class method: the run configuration)
    gets a spec file named by ``data.generate`` read and inlined first, relative to the working
    folder (:func:`ga_nas.config.paths.inline_spec_files`); :func:`load_config` has already
    inlined it relative to the config file.
    """
    resolver = getattr(model, "resolve_file_paths", None)
    if resolver is not None:
        data = resolver(data, Path.cwd(), specs_only=True)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, source, data, model=model, overrides=overrides)) from None


def load_config(path: str | Path, model: type[M], overrides: Iterable[str] = ()) -> M:
    """Read, override and validate a YAML configuration file.

    A model with a ``resolve_file_paths(data, base, cli_keys)`` class method (the run
    configuration) gets its file references resolved relative to the file's folder
    (:mod:`ga_nas.config.paths`), those set by ``overrides`` relative to the working folder.
    """
    overrides = list(overrides)
    data = apply_overrides(read_yaml(path), overrides)
    resolver = getattr(model, "resolve_file_paths", None)
    if resolver is not None:
        cli_keys = [".".join(parse_override(item)[0]) for item in overrides]
        data = resolver(data, Path(path).parent, cli_keys, str(path))
    return validate(model, data, str(path), overrides=overrides)
