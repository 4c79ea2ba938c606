"""Comparing documents (JSON-like values, CSV rows) that two machines computed: equal in their
structure, their words and their counts, and in their numbers within a relative tolerance
(:data:`ga_nas.machine.CROSS_MACHINE_RTOL` by default)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from ga_nas.machine import CROSS_MACHINE_RTOL


def _number(value: Any) -> float | None:
    """``value`` as a float if it is one or a text that reads as a non-integer number."""
    if isinstance(value, bool):
        return None
    if isinstance(value, float):
        return value
    if isinstance(value, str) and any(c in value for c in ".eE") and value.strip() not in ("", "."):
        try:
            return float(value)
        except ValueError:
            return None
    return None


def differences(a: Any, b: Any, *, rtol: float = CROSS_MACHINE_RTOL, path: str = "") -> list[str]:
    """Where ``a`` and ``b`` differ beyond ``rtol`` (empty: they agree). Floats (and texts that
    hold one, as CSV cells do) compare within ``rtol`` of the larger magnitude; everything else,
    integers included, exactly."""
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        out = [f"{path}: keys {sorted(set(a) ^ set(b))} in one only"] if set(a) != set(b) else []
        for key in a:
            if key in b:
                out += differences(a[key], b[key], rtol=rtol, path=f"{path}.{key}")
        return out
    if isinstance(a, Sequence) and isinstance(b, Sequence) and not isinstance(a, str) and not isinstance(b, str):
        if len(a) != len(b):
            return [f"{path}: {len(a)} against {len(b)} items"]
        out = []
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            out += differences(x, y, rtol=rtol, path=f"{path}[{i}]")
        return out
    x, y = _number(a), _number(b)
    if x is not None and y is not None:
        if x == y or (math.isnan(x) and math.isnan(y)):
            return []
        if math.isfinite(x) and math.isfinite(y) and abs(x - y) <= rtol * max(abs(x), abs(y)):
            return []
        return [f"{path}: {a!r} against {b!r}"]
    return [] if a == b else [f"{path}: {a!r} against {b!r}"]


__all__ = ["differences"]
