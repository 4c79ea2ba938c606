"""How the rows of a generated dataset are labelled train/val/test: the split specs.

``split: test`` is short for ``{kind: fixed, label: test}``. A leaf: it imports nothing of
ga-nas but :mod:`ga_nas.config.base`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import BeforeValidator, Field, FiniteFloat, field_validator, model_validator

from ga_nas.config.base import StrictModel

#: The split labels, in this order everywhere.
SPLIT_LABELS: tuple[str, ...] = ("train", "val", "test")
SplitLabel = Literal["train", "val", "test"]


class RandomSplit(StrictModel):
    """Seeded random split of the rows by ``fractions: [train, val, test]`` (summing to 1).

    Counts are rounded so that they add up to the number of rows (largest remainder).
    """

    kind: Literal["random"]
    fractions: tuple[
        Annotated[float, Field(ge=0, le=1)], Annotated[float, Field(ge=0, le=1)], Annotated[float, Field(ge=0, le=1)]
    ] = Field(description="shares of train, val, test (summing to 1)")

    @field_validator("fractions")
    @classmethod
    def _sum_to_one(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        if abs(sum(value) - 1.0) > 1e-6:
            raise ValueError(f"fractions [train, val, test] must sum to 1; they sum to {sum(value):g}")
        return value


class ByValueSplit(StrictModel):
    """Split by the values of one column, e.g. train on ``Fz`` = 2000 and 6000 N, test on 4000 N.

    Rows whose ``column`` value equals one of ``test`` (or ``val``, ``train``) to within
    ``tolerance`` (absolute, in the column's unit; plus 1e-9 relative) get that label. Without a
    ``train`` list, every other row is train; with one, a row matching no list is an error.
    ``val_fraction`` of the train rows are then held out at random as val (seeded).
    """

    kind: Literal["by_value"]
    column: Annotated[str, Field(min_length=1)] = Field(
        description="the column whose values decide the label",
    )
    train: list[FiniteFloat] | None = Field(
        None,
        description="values labelled train; null: every row not in val or test",
    )
    val: list[FiniteFloat] = Field([], description="values labelled val")
    test: list[FiniteFloat] = Field([], description="values labelled test")
    val_fraction: float = Field(
        0.0, ge=0, lt=1,
        description="share of the train rows held out at random as val",
    )
    tolerance: FiniteFloat = Field(
        0.0, ge=0,
        description="absolute tolerance of a value match, in the column's unit",
    )

    @model_validator(mode="after")
    def _lists(self) -> ByValueSplit:
        if not self.test and not self.val and not self.train:
            raise ValueError("give the column values of at least one of train, val, test")
        seen: dict[float, str] = {}
        for label in SPLIT_LABELS:
            for v in getattr(self, label) or ():
                for other_value, other in seen.items():
                    if other != label and abs(v - other_value) <= self.tolerance + 1e-9 * max(abs(v), abs(other_value)):
                        raise ValueError(f"{self.column} = {v:g} is listed under both {other} and {label}")
                seen[v] = label
        return self


class FixedSplit(StrictModel):
    """Every row gets one label; written as the bare label, ``split: test``."""

    kind: Literal["fixed"]
    label: SplitLabel = Field(description="the label of every row")


class ExistingSplit(StrictModel):
    """Take the labels from the data's own ``split`` column (users' files)."""

    kind: Literal["existing"]


def _label_shorthand(value: Any) -> Any:
    if isinstance(value, str):
        if value not in SPLIT_LABELS:
            raise ValueError(
                f"a split label must be one of {', '.join(SPLIT_LABELS)}, or a split spec such as "
                "{kind: random, fractions: [0.7, 0.15, 0.15]}"
            )
        return {"kind": "fixed", "label": value}
    return value


#: How rows are labelled train/val/test; ``split: test`` is short for ``{kind: fixed, label: test}``.
SplitSpec = Annotated[
    Annotated[Union[RandomSplit, ByValueSplit, FixedSplit, ExistingSplit], Field(discriminator="kind")],  # noqa: UP007
    BeforeValidator(_label_shorthand),
]

DEFAULT_SPLIT = RandomSplit(kind="random", fractions=(0.7, 0.15, 0.15))


__all__ = [
    "DEFAULT_SPLIT",
    "SPLIT_LABELS",
    "ByValueSplit",
    "ExistingSplit",
    "FixedSplit",
    "RandomSplit",
    "SplitLabel",
    "SplitSpec",
]
