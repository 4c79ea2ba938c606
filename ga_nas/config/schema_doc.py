"""The documented configuration schema, generated from the pydantic models.

``docs/configuration.md`` is the output of this module and is checked against it by the test
suite (``tests/config/test_schema_doc.py``), so the page cannot drift from the code. After a
change to a configuration model, regenerate it with::

    python -m ga_nas.config.schema_doc > docs/configuration.md

(or ``ga-nas config schema > docs/configuration.md``). Every key of a run configuration gets
a row: its dotted name, type, default, allowed values and one line of meaning (the field's
``description``, else the first sentence of its section's docstring). A pluggable part (a
discriminated union on ``kind``) gets one table per kind. A model used in several places is
documented once and referred to elsewhere.
"""

from __future__ import annotations

import enum
import inspect
import json
import re
import sys
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import annotated_types
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from ga_nas.config.annotations import NONE, is_model, literals, models_in, strip, union_args

REGENERATE = "python -m ga_nas.config.schema_doc > docs/configuration.md"


@dataclass(frozen=True)
class KeyDoc:
    """One documented key: ``key`` is the name inside its section."""

    key: str
    type: str
    default: str
    allowed: str
    meaning: str


@dataclass
class SectionDoc:
    """One table: the keys of one model at ``path`` (``ga.selection``), for one ``kind`` if a union."""

    path: str
    model: type[BaseModel]
    kind: str | None = None
    intro: str = ""
    keys: list[KeyDoc] = field(default_factory=list)

    #: set where another section has the same path and kind (``alpha`` of a random and of a grid part)
    model_label: str = ""

    @property
    def title(self) -> str:
        label = f" ({self.model_label})" if self.model_label else ""
        return f"`{self.path}`" + (f" (kind: `{self.kind}`)" if self.kind else "") + label

    @property
    def anchor(self) -> str:
        text = self.path + (f" kind {self.kind}" if self.kind else "") + (f" {self.model_label}" if self.model_label else "")
        return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


# --------------------------------------------------------------------------------------------
# types (the annotations walked by ga_nas.config.annotations)
# --------------------------------------------------------------------------------------------
def _type_name(annotation: Any) -> str:
    annotation, _ = strip(annotation)
    if annotation is NONE:
        return "null"
    args = union_args(annotation)
    if args:
        names = [_type_name(a) for a in args]
        models = [a for a in names if a.startswith("section")]
        rest = [n for n in names if not n.startswith("section")]
        if models:
            rest.insert(0, "section" if len(models) == 1 else "section (by kind)")
        return " or ".join(dict.fromkeys(rest))
    if is_model(annotation):
        return "section"
    origin = typing.get_origin(annotation)
    if origin is Literal:
        values = typing.get_args(annotation)
        return "bool" if all(isinstance(v, bool) for v in values) else "string"
    if origin in (list, tuple, set, frozenset):
        args = typing.get_args(annotation)
        if origin is tuple and args and args[-1] is not Ellipsis:
            return f"list of {len(args)}: " + ", ".join(_type_name(a) for a in args)
        item = _type_name(args[0]) if args else "any"
        return f"list of {item}"
    if origin is dict:
        key, value = typing.get_args(annotation) or (str, Any)
        return f"mapping {_type_name(key)} -> {_type_name(value)}"
    if annotation is Any:
        return "any"
    if inspect.isclass(annotation):
        if issubclass(annotation, bool):
            return "bool"
        if issubclass(annotation, int):
            return "int"
        if issubclass(annotation, float):
            return "number"
        if issubclass(annotation, str):
            return "string"
        if issubclass(annotation, Path):
            return "path"
        if issubclass(annotation, enum.Enum):
            return "string"
    return str(annotation).replace("typing.", "")


def _bounds(metadata: list[Any]) -> list[str]:
    out = []
    for m in metadata:
        for attr, symbol in (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<")):
            value = getattr(m, attr, None)
            if isinstance(m, annotated_types.BaseMetadata) and value is not None:
                out.append(f"{symbol} {_number(value)}")
        if isinstance(m, annotated_types.MinLen) and m.min_length:
            out.append(f"at least {m.min_length} long")
        if isinstance(m, annotated_types.MaxLen):
            out.append(f"at most {m.max_length} long")
        pattern = getattr(m, "pattern", None)
        if isinstance(pattern, str):
            out.append(f"matches `{pattern}`")
    return out


def _number(value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 2**20:
        exponent = value.bit_length() - 1
        if value == 2**exponent:
            return f"2^{exponent}"
    return json.dumps(value)


def _allowed(info: FieldInfo) -> str:
    annotation, metadata = strip(info.annotation)
    parts = _bounds([*info.metadata, *metadata])
    values = literals(annotation)
    if values and not all(isinstance(v, bool) for v in values):
        parts.insert(0, " \\| ".join(f"`{v}`" for v in values))
    if union_args(annotation) and NONE in union_args(annotation):
        parts.append("null")
    return ", ".join(parts)


def _default(info: FieldInfo) -> str:
    if info.default_factory is not None:
        try:
            value = info.default_factory()  # type: ignore[call-arg]
        except TypeError:
            return "(computed)"
    elif info.default is PydanticUndefined:
        return "**required**"
    else:
        value = info.default
    if isinstance(value, BaseModel):
        return "(section defaults)"
    if isinstance(value, Path):
        value = str(value)
    if isinstance(value, enum.Enum):
        value = value.value
    try:
        return "`" + json.dumps(value) + "`"
    except TypeError:
        return f"`{value}`"


def _first_sentence(text: str | None) -> str:
    if not text:
        return ""
    paragraph = inspect.cleandoc(text).split("\n\n")[0].replace("\n", " ")
    # a sentence ends at ". " before a capital (not "Eq. 4.14", "Sec. 5", "e.g. x")
    match = re.match(r"(.+?[.;:])(\s+(?=[A-Z`(])|$)", paragraph)
    sentence = match.group(1) if match else paragraph
    return sentence.rstrip(":;").replace("``", "`")


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ") if "\\|" not in text else text.replace("\n", " ")


# --------------------------------------------------------------------------------------------
# walking the models
# --------------------------------------------------------------------------------------------
def _kind_of(model: type[BaseModel]) -> str | None:
    info = model.model_fields.get("kind")
    if info is None:
        return None
    values = literals(info.annotation)
    return str(values[0]) if len(values) == 1 else None


def collect_sections(model: type[BaseModel], path: str = "") -> list[SectionDoc]:
    """The tables of ``model`` and of every section below it, in document order."""
    sections: list[SectionDoc] = []
    seen: dict[type[BaseModel], SectionDoc] = {}

    def visit(current: type[BaseModel], where: str, kind: str | None) -> SectionDoc:
        section = SectionDoc(where or "top level", current, kind, intro=_first_sentence(current.__doc__))
        if any(other.path == section.path and other.kind == kind for other in sections):
            section.model_label = current.__name__
        seen[current] = section
        sections.append(section)
        children: list[tuple[str, list[type[BaseModel]]]] = []
        for name, info in current.model_fields.items():
            key = info.alias or name
            child_path = f"{where}.{key}" if where else key
            models = models_in(info.annotation)
            container = ""
            if not models:
                inner, _ = strip(info.annotation)
                for arg in union_args(inner) or (inner,):
                    origin = typing.get_origin(strip(arg)[0])
                    args = typing.get_args(strip(arg)[0])
                    if origin in (list, tuple) and args:
                        models, container = models_in(args[0]), "[]"
                    elif origin is dict and len(args) == 2:
                        models, container = models_in(args[1]), ".<name>"
                    if models:
                        break
            meaning = (info.description or "").replace("``", "`")
            if not meaning and name == "kind":
                meaning = "selects this kind" if len(literals(info.annotation)) == 1 else "the kind"
            refs = ""
            if models:
                target = child_path + container
                first_visit = [m for m in models if m not in seen]
                if not meaning:
                    meaning = (
                        _first_sentence(models[0].__doc__)
                        if len(models) == 1
                        else "one of the kinds below, chosen by `kind`"
                    )
                refs = ", ".join(
                    f"[{seen[m].title}](#{seen[m].anchor})" for m in models if m in seen and m not in first_visit
                )
                if first_visit:
                    children.append((target, first_visit))
            type_text = _type_name(info.annotation)
            if refs:
                type_text += f" (see {refs})"
            section.keys.append(KeyDoc(key, type_text, _default(info), _allowed(info), meaning))
        for target, models in children:
            for m in models:
                if m not in seen:
                    visit(m, target, _kind_of(m) if len(models) > 1 or _kind_of(m) else None)
        return section

    visit(model, path, None)
    return sections


# --------------------------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------------------------
_HEADER = """\
# Configuration reference

<!-- Generated from the pydantic models by ga_nas/config/schema_doc.py; do not edit by hand.
     Regenerate with: {regenerate}
     (the test suite checks that this file matches the code). -->

Every key that a run configuration (`ga-nas run CONFIG.yaml`) accepts, with its type,
default, allowed values and meaning. A dataset spec file (`ga-nas dataset make SPEC.yaml`)
has the keys of `data.generate` (tyre designs, or vehicle manoeuvres with `kind: manoeuvres`). Unknown keys are errors (the message suggests the nearest
allowed key). `ga-nas config schema` prints this page (with its JSON option: the JSON Schema of
a run configuration), and `ga-nas config init`, given a data file of your own and its input and
output columns, writes a commented starter configuration for it (example: `configs/own_data.yaml`).

**Paths** inside a configuration file (`data.path`, `data.generate` as a spec file,
`tyre.tir`, `vehicle`) are relative to the folder of the file that holds them, so a config
runs the same from any working folder; a path given on the command line (a `key=value`
override) is relative to the working folder. A dataset spec's `output.path` is relative to the
working folder (like an output path given on the command line).

**Shorthands**: `data.split` takes `{{column: split}}` (labels in a column; the default),
`{{fractions: [0.7, 0.15, 0.15]}}` (a seeded random split by the run's `seed`) or
`{{kind: by_value, column: Fz, test: [4000]}}`; a `kind` may be left out where the table says
it has a default. `training` without `kind` is `lm`.

"""


def _table(section: SectionDoc) -> list[str]:
    lines = [f"### {section.title}", ""]
    if section.intro:
        lines += [section.intro, ""]
    lines += ["| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
    for k in section.keys:
        lines.append(
            f"| `{k.key}` | {_cell(k.type)} | {_cell(k.default)} | {k.allowed} | {_cell(k.meaning)} |"
        )
    return [*lines, ""]


def schema_markdown() -> str:
    """The text of ``docs/configuration.md``."""
    from ga_nas.config.run import RunConfig

    lines = [_HEADER.format(regenerate=REGENERATE), "## Run configuration (`ga-nas run`)", ""]
    for section in collect_sections(RunConfig):
        lines += _table(section)
    return "\n".join(lines).rstrip() + "\n"


def schema_json() -> dict[str, Any]:
    """The JSON Schema of a run configuration (for editors and validators)."""
    from ga_nas.config.run import RunConfig

    return RunConfig.model_json_schema()


def main(argv: list[str] | None = None) -> int:
    """``python -m ga_nas.config.schema_doc``: print the page (no arguments; the command line's
    ``ga-nas config schema`` prints it too, and the JSON Schema)."""
    args = sys.argv[1:] if argv is None else argv
    if args:
        sys.stderr.write(
            "usage: python -m ga_nas.config.schema_doc > docs/configuration.md (no arguments; the JSON "
            "Schema: ga-nas config schema, see its help)\n"
        )
        return 2
    sys.stdout.write(schema_markdown())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
