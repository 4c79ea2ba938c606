"""The text forms of command-line options, parsed into the typed values the library takes.

Only the command line has a syntax of its own (comma-separated lists, ``N,THRESHOLD``); the
library functions take tuples, numbers and settings objects, and check what the values mean
(a column named twice, an unknown activation). The errors here are about the syntax, so they
name the flag and the text as given.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ga_nas.errors import ConfigError

if TYPE_CHECKING:
    from ga_nas.estimator.base import SeriesSpec
    from ga_nas.estimator.settings import FilterSettings


def column_names(text: str, flag: str) -> tuple[str, ...]:
    """``"Fy,Mz,Fz"`` -> ``("Fy", "Mz", "Fz")``; an empty name (``"Fy,,Fz"``, ``""``) is an error."""
    names = tuple(part.strip() for part in text.split(","))
    if not text.strip() or any(not n for n in names):
        raise ConfigError(f"{flag} {text!r}: give comma-separated column names, e.g. Fy,Mz,Fz")
    return names


def hidden_sizes(text: str | None) -> tuple[int, ...]:
    """``--hidden``: ``"30,8"`` -> ``(30, 8)``; ``"0"``, ``""`` or ``None``: no hidden layer."""
    if text is None or text.strip() in ("", "0"):
        return ()
    sizes = []
    for part in text.split(","):
        try:
            size = int(part.strip())
        except ValueError:
            raise ConfigError(f"--hidden {text!r}: {part.strip()!r} is not an integer; e.g. --hidden 30 or 30,8") from None
        if size < 1:
            raise ConfigError(
                f"--hidden {text!r}: layer sizes must be >= 1 (got {size}); --hidden 0 alone means no hidden layer"
            )
        sizes.append(size)
    return tuple(sizes)


def activation_names(text: str) -> tuple[str, ...]:
    """``--activation``: ``"tanh"`` or ``"tanh,logistic"`` -> the names (checked by the library)."""
    return tuple(part.strip() for part in text.split(",")) if text.strip() else ()


def filter_option(filter_text: str | None, no_filter: bool) -> FilterSettings | None:
    """``--filter`` / ``--no-filter`` -> the filter's settings (``None``: no filter; neither
    given: the default filter)."""
    from ga_nas.estimator.settings import FilterSettings

    if no_filter and filter_text is not None:
        raise ConfigError("--filter and --no-filter exclude each other")
    if no_filter:
        return None
    return filter_settings(filter_text) if filter_text is not None else FilterSettings()


def filter_settings(text: str) -> FilterSettings:
    """``--filter``: ``"N,THRESHOLD"`` (e.g. ``"20,0.3"``) or ``"N"`` -> the filter's settings."""
    from pydantic import ValidationError

    from ga_nas.estimator.settings import FilterSettings

    parts = [p.strip() for p in text.split(",")]
    if not 1 <= len(parts) <= 2 or not all(parts):
        raise ConfigError(f"--filter {text!r}: expected N,THRESHOLD, for example 20,0.3")
    try:
        length = int(parts[0])
    except ValueError:
        raise ConfigError(f"--filter {text!r}: the buffer length N must be an integer, got {parts[0]!r}") from None
    values: dict[str, float | int] = {"length": length}
    if len(parts) == 2:
        try:
            values["threshold"] = float(parts[1])
        except ValueError:
            raise ConfigError(f"--filter {text!r}: THRESHOLD must be a number, got {parts[1]!r}") from None
    try:
        return FilterSettings(**values)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "filter"
        raise ConfigError(f"--filter {text!r}: {where}: {err['msg']}") from None


def series_spec(text: str | None) -> SeriesSpec:
    """``--series``: ``auto``, ``none`` or comma-separated label columns."""
    if text is None or text == "auto":
        return "auto"
    if text == "none":
        return None
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise ConfigError(f"--series {text!r}: give auto, none or column names such as manoeuvre,wheel")
    return names


def baseline_parts(text: str) -> tuple[tuple[int, ...], str, str]:
    """``--baseline``: ``"HIDDEN[:ACTIVATION[:OUTPUT_ACTIVATION]]"`` (``"30:tanh:linear"``,
    ``"30,8:logistic"``, ``"0::linear"``) -> hidden sizes, hidden activation, output activation
    (defaults tanh and linear, as ``ga-nas train``'s)."""
    parts = [p.strip() for p in text.split(":")]
    if not 1 <= len(parts) <= 3 or not parts[0]:
        raise ConfigError(f"--baseline {text!r}: expected HIDDEN[:ACTIVATION[:OUTPUT_ACTIVATION]], e.g. 30:tanh:linear")
    try:
        hidden = () if parts[0] == "0" else tuple(int(p) for p in parts[0].split(","))
    except ValueError:
        raise ConfigError(f"--baseline {text!r}: the hidden sizes {parts[0]!r} are not integers; "
                          "e.g. 30, or 30,8 for two layers, or 0 for none") from None
    activation = parts[1] if len(parts) > 1 and parts[1] else "tanh"
    output = parts[2] if len(parts) > 2 and parts[2] else "linear"
    return hidden, activation, output


__all__ = ["activation_names", "baseline_parts", "column_names", "filter_settings", "hidden_sizes", "series_spec"]
