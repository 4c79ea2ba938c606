"""Base class for every validated configuration model.

All configuration in ga-nas is a pydantic model derived from :class:`StrictModel`:
unknown keys are errors (``extra="forbid"``), instances are immutable, and values are
validated on assignment of defaults too. Pluggable parts use discriminated unions on a
``kind`` field.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class StrictModel(BaseModel):
    """A frozen pydantic model that rejects unknown keys."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        validate_default=True,
        populate_by_name=True,
    )
