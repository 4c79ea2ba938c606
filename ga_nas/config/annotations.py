"""Walking the annotations of the configuration models: what a field's type is made of.

Shared by the generated schema reference (:mod:`ga_nas.config.schema_doc`) and the help for a
misspelt key (:mod:`ga_nas.config.suggest`), which both follow a field into the sections, unions
and literal kinds it may hold.
"""

from __future__ import annotations

import inspect
import types
import typing
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel

NONE = type(None)


def strip(annotation: Any) -> tuple[Any, list[Any]]:
    """``Annotated[X, m...]`` -> ``(X, [m...])`` (nested Annotated flattened)."""
    metadata: list[Any] = []
    while typing.get_origin(annotation) is Annotated:
        args = typing.get_args(annotation)
        annotation, metadata = args[0], [*metadata, *args[1:]]
    return annotation, metadata


def union_args(annotation: Any) -> tuple[Any, ...] | None:
    origin = typing.get_origin(annotation)
    if origin is Union or origin is types.UnionType:
        return typing.get_args(annotation)
    return None


def is_model(annotation: Any) -> bool:
    return inspect.isclass(annotation) and issubclass(annotation, BaseModel)


def models_in(annotation: Any) -> list[type[BaseModel]]:
    """The models a value of this annotation may be (a model, a union of models, Optional)."""
    annotation, _ = strip(annotation)
    if is_model(annotation):
        return [annotation]
    args = union_args(annotation)
    if args:
        out: list[type[BaseModel]] = []
        for arg in args:
            out += models_in(arg)
        return out
    return []


def literals(annotation: Any) -> list[Any]:
    annotation, _ = strip(annotation)
    if typing.get_origin(annotation) is Literal:
        return list(typing.get_args(annotation))
    args = union_args(annotation)
    if args:
        out: list[Any] = []
        for arg in args:
            out += literals(arg)
        return out
    if typing.get_origin(annotation) in (list, tuple):
        args = typing.get_args(annotation)
        if len(args) == 1 or (len(args) == 2 and args[1] is Ellipsis):
            return literals(args[0])
    return []


__all__ = ["NONE", "is_model", "literals", "models_in", "strip", "union_args"]
