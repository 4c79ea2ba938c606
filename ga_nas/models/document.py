"""``model.json`` as one pydantic model: :class:`ModelDocument` (schema version 1).

:func:`ga_nas.models.io.save_network` writes the document through it and every loader reads
through it (:func:`read_model_document`), so the estimator, prediction, the exports and the C
export share one schema. The model keeps keys it does not know (``extra="allow"``: an export's
``exports``, ``genome``, ``fitness``, ``errors`` ... and keys of later versions), and its fields
are strict (a number is not a string, ``true`` is not 1). What the tensors decide (shapes, that
the weights are finite) is checked against the weights by the loader.

A document that does not validate is a :class:`~ga_nas.errors.ModelFileError` naming the file
and the first problem, in the words of the schema: ``missing key 'layers'``, ``scaling.kind
'zscore' is not one of minmax, standard``, ``layers[0].activation 'relu' is not one of linear,
logistic, tanh``, ``schema_version 2 is not supported (this ga-nas reads 1)``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ga_nas.activations import ACTIVATIONS
from ga_nas.errors import ModelFileError

SCHEMA_VERSION = 1
MODEL_WEIGHTS = "model.safetensors"
ScalingKind = Literal["minmax", "standard"]
ActivationName = Literal[tuple(ACTIVATIONS)]  # type: ignore[valid-type]


class _Part(BaseModel):
    model_config = ConfigDict(extra="allow", strict=True, frozen=True)


class SignalEntry(_Part):
    """One input or output: its column name and unit."""

    name: str
    unit: str = ""

    @field_validator("name")
    @classmethod
    def _named(cls, value: str) -> str:
        if not value:
            raise ValueError("must be a non-empty string")
        return value


class ScalingEntry(_Part):
    """How the inputs and outputs are scaled: the statistics of each group (``min``/``max`` or
    ``mean``/``std``, one entry per column) and the kinds."""

    kind: ScalingKind
    inputs: dict[str, Any]
    outputs: dict[str, Any]
    outputs_kind: ScalingKind | None = None  # older files: the kind of the inputs
    constant_columns: str | None = None

    @property
    def output_kind(self) -> ScalingKind:
        return self.outputs_kind or self.kind


class LayerEntry(_Part):
    """One weight layer: the names of its tensors in the weights file and its activation."""

    weight: str
    bias: str
    activation: ActivationName


class ModelDocument(_Part):
    """The whole of ``model.json`` (see :mod:`ga_nas.models.io` for the meaning of each key)."""

    schema_version: int
    inputs: list[SignalEntry] = Field(min_length=1)
    outputs: list[SignalEntry] = Field(min_length=1)
    scaling: ScalingEntry
    layers: list[LayerEntry] = Field(min_length=1)
    architecture: dict[str, Any] | None = None
    n_params: int | None = None
    weights_file: str = MODEL_WEIGHTS
    versions: dict[str, str] | None = None

    @field_validator("schema_version")
    @classmethod
    def _version(cls, value: int) -> int:
        if value != SCHEMA_VERSION:
            raise ValueError(f"schema_version {value!r} is not supported (this ga-nas reads {SCHEMA_VERSION})")
        return value

    @field_validator("weights_file")
    @classmethod
    def _file_name(cls, value: str) -> str:
        if "/" in value or "\\" in value or value in ("", ".", ".."):
            raise ValueError(f"weights_file {value!r} must be a file name in the same folder")
        return value

    @field_validator("inputs", "outputs")
    @classmethod
    def _distinct(cls, entries: list[SignalEntry], info: Any) -> list[SignalEntry]:
        names = [e.name for e in entries]
        if len(set(names)) != len(names):
            raise ValueError(f"{info.field_name}: repeated name in {names}")
        return entries

    @model_validator(mode="after")
    def _statistics(self) -> ModelDocument:
        for group, kind, n in (("inputs", self.scaling.kind, len(self.inputs)),
                               ("outputs", self.scaling.output_kind, len(self.outputs))):
            stats = getattr(self.scaling, group)
            for stat in ("min", "max") if kind == "minmax" else ("mean", "std"):
                values = stats.get(stat)
                if not isinstance(values, list):
                    raise ValueError(f"scaling.{group}.{stat} missing or not a list")
                if len(values) != n:
                    raise ValueError(f"scaling.{group}.{stat} has {len(values)} entries, the {group} list has {n}")
                if not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in values):
                    raise ValueError(f"scaling.{group}.{stat} must hold finite numbers")
        return self

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.outputs)

    def to_json(self) -> dict[str, Any]:
        """The document as JSON values, keys in the schema's order, extras after them as given."""
        return self.model_dump(mode="json", exclude_unset=True)


# ---------------------------------------------------------------------------------------------
# pydantic's errors in the schema's words
# ---------------------------------------------------------------------------------------------
_TYPE_NAMES = {"list_type": "list", "dict_type": "dict", "model_type": "dict", "model_attributes_type": "dict",
               "string_type": "str", "int_type": "int", "float_type": "float", "bool_type": "bool"}


def _where(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _message(error: dict[str, Any]) -> str:
    kind, loc, value = error["type"], error["loc"], error.get("input")
    name = _where(loc)
    if kind == "missing":
        return f"missing key {name!r}"
    if kind == "value_error":
        text = str(error["ctx"]["error"])
        return text if text.startswith(("schema_version", "weights_file", "scaling.", "inputs", "outputs")) else f"{name} {text}"
    if kind == "literal_error":
        return f"{name} {value!r} is not one of {error['ctx']['expected'].replace(' or ', ', ').replace(chr(39), '')}"
    if kind == "too_short":
        return f"{name}: at least one entry is required"
    if kind in ("model_type", "model_attributes_type") and len(loc) >= 2 and loc[0] in ("inputs", "outputs"):
        return f"{name} must be an object with 'name' and 'unit'"
    if kind in ("model_type", "model_attributes_type") and loc and loc[0] == "layers":
        return f"{name} must be an object"
    if kind in _TYPE_NAMES:
        return f"{name} must be a {_TYPE_NAMES[kind]}, got {type(value).__name__}"
    return f"{name}: {error['msg']}"


def read_model_document(doc: Any, path: str | Path) -> ModelDocument:
    """``doc`` (the parsed ``model.json`` of ``path``) validated; :class:`ModelFileError` naming
    ``path`` and the first problem otherwise."""
    if not isinstance(doc, dict):
        raise ModelFileError(f"{path}: the top level must be a JSON object")
    if "schema_version" not in doc:
        raise ModelFileError(f"{path}: missing key 'schema_version'")
    try:
        return ModelDocument.model_validate(doc)
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        version = [e for e in errors if e["loc"][:1] == ("schema_version",)]
        if version and version[0]["type"] != "value_error":  # not an integer at all (a string, true)
            raise ModelFileError(f"{path}: schema_version {doc['schema_version']!r} is not supported "
                                 f"(this ga-nas reads {SCHEMA_VERSION})") from None
        raise ModelFileError(f"{path}: {_message((version or errors)[0])}") from None


__all__ = ["SCHEMA_VERSION", "LayerEntry", "ModelDocument", "ScalingEntry", "SignalEntry", "read_model_document"]
