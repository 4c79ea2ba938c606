"""Reader for tyre property (.tir) files.

The format (ADAMS/TNO "TeimOrbit" style), as found in the files shipped in
``ga_nas/data/tyres/``:

- ``[SECTION]`` headers (case-insensitive; a trailing comment is allowed);
- ``KEY = value`` lines; ``value`` is a number (``1.75e+005``, Fortran ``1.0D-3`` too) or a quoted
  string (``'meter'``); anything after ``$`` or ``!`` outside quotes is a comment;
- lines starting with ``!`` or ``$`` are comments;
- table blocks: a ``{column names}`` line inside a section followed by rows of numbers until the
  next section (``[SHAPE]``);
- a ``[UNITS]`` block, which must be SI (meter, newton, radian(s), kg, second; pascal if given).

:func:`read_tir` parses and checks the units; the Magic Formula asks for the coefficients it
needs through :meth:`TirFile.number`, which raises :class:`~ga_nas.errors.TyreFileError` naming
the file, the coefficient, its section and the bad value. The model version comes from
``[MODEL] FITTYP`` or ``PROPERTY_FILE_FORMAT`` (see :data:`SUPPORTED_VERSIONS`).
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ga_nas.errors import TyreFileError

#: ``builtin:<name>`` -> file in ``ga_nas/data/tyres/``.
BUILTIN_TIR: dict[str, str] = {
    "tvd3": "pacejka2012_tvd3_reference_205_60R15_MF61.tir",
    "pac2002_185_80R14": "chrono_mf_185_80R14_PAC2002.tir",
}

#: FITTYP -> Magic Formula version. PAC2002 files (``PROPERTY_FILE_FORMAT = 'PAC2002'``)
#: without a FITTYP are MF 5.2 (FITTYP 6, as MFeval treats them).
SUPPORTED_VERSIONS: dict[int, str] = {5: "5.2", 6: "5.2", 61: "6.1", 62: "6.2"}
_PROPERTY_FILE_FORMATS: dict[str, int] = {"PAC2002": 6}

_SUPPORTED_TEXT = (
    "FITTYP 5 or 6 (MF 5.2 / PAC2002), 61 (MF 6.1), 62 (MF 6.2), "
    "or PROPERTY_FILE_FORMAT = 'PAC2002'"
)

#: Accepted (SI) unit names per [UNITS] key, lower case.
SI_UNITS: dict[str, frozenset[str]] = {
    "LENGTH": frozenset({"meter", "metre", "meters", "metres", "m"}),
    "FORCE": frozenset({"newton", "newtons", "n"}),
    "ANGLE": frozenset({"radian", "radians", "rad"}),
    "MASS": frozenset({"kg", "kilogram", "kilograms"}),
    "TIME": frozenset({"second", "seconds", "sec", "s"}),
    "PRESSURE": frozenset({"pascal", "pascals", "pa"}),
}

# Sections that hold metadata, not coefficients; kept out of the flat coefficient index.
_META_SECTIONS = frozenset({"UNITS", "MDI_HEADER"})

_SECTION_RE = re.compile(r"^\[\s*([A-Za-z0-9_]+)\s*\]")
_KEY_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*=(.*)$")


class Unquoted(str):
    """An unquoted value that is not a number (kept so that a lookup can name it)."""


@dataclass(frozen=True)
class TirFile:
    """A parsed .tir file.

    Attributes
    ----------
    source: the path (or ``builtin:<name>``) it was read from, used in messages.
    sections: ``{SECTION: {KEY: value}}``; numbers are ``float``, quoted strings ``str``, and
        unquoted non-numbers :class:`Unquoted`.
    tables: ``{SECTION: (column names, rows)}`` for ``{...}`` blocks such as ``[SHAPE]``.
    sha256: SHA-256 (hex) of the file's bytes.
    fittyp: the FITTYP (``6`` for a PAC2002 file without one).
    version: the Magic Formula version, ``"5.2"``, ``"6.1"`` or ``"6.2"``.
    """

    source: str
    sections: dict[str, dict[str, float | str]] = field(repr=False)
    tables: dict[str, tuple[tuple[str, ...], tuple[tuple[float, ...], ...]]] = field(repr=False)
    sha256: str
    fittyp: int
    version: str
    _index: dict[str, list[str]] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        for section, entries in self.sections.items():
            if section in _META_SECTIONS:
                continue
            for key in entries:
                self._index.setdefault(key, []).append(section)

    def __contains__(self, name: str) -> bool:
        return name.upper() in self._index

    def section_of(self, name: str) -> str | None:
        """The section that holds coefficient ``name`` (``None`` if absent)."""
        where = self._index.get(name.upper())
        return where[0] if where else None

    def value(self, name: str, section: str | None = None) -> float | str | None:
        """The raw value of ``name`` (searching all coefficient sections if ``section`` is None),
        or ``None`` if it is absent."""
        name = name.upper()
        if section is not None:
            return self.sections.get(section.upper(), {}).get(name)
        where = self._index.get(name)
        if not where:
            return None
        if len(where) > 1:
            raise TyreFileError(
                f"tyre file {self.source}: {name} is given in several sections "
                f"({', '.join('[' + s + ']' for s in where)}); it must appear once"
            )
        return self.sections[where[0]][name]

    def number(self, name: str, *, section: str, default: float | None = None) -> float:
        """Coefficient ``name`` as a float.

        ``section`` is where the coefficient belongs (for the message; the value is found in
        whichever section holds it). Without a ``default``, a missing coefficient raises
        :class:`TyreFileError`; a present but non-numeric one always does.
        """
        raw = self.value(name)
        where = self.section_of(name) or section
        if raw is None:
            if default is not None:
                return float(default)
            raise TyreFileError(
                f"tyre file {self.source}: coefficient {name.upper()} (section [{section}]) is missing"
            )
        if isinstance(raw, str):
            raise TyreFileError(
                f"tyre file {self.source}: coefficient {name.upper()} (section [{where}]) "
                f"must be a number; got {raw!r}"
            )
        return raw

    def text(self, name: str, section: str | None = None) -> str | None:
        """A string value (quoted or not), or ``None`` if absent; numbers are returned as text."""
        raw = self.value(name, section)
        if raw is None:
            return None
        return str(raw) if isinstance(raw, str) else repr(raw)


# --------------------------------------------------------------------------- reading


def resolve_tir_path(path: str | Path) -> tuple[str, bytes]:
    """(display name, bytes) of a .tir path or ``builtin:<name>``."""
    text = str(path)
    if text.startswith("builtin:"):
        name = text[len("builtin:") :]
        if name not in BUILTIN_TIR:
            known = ", ".join(f"builtin:{k}" for k in BUILTIN_TIR)
            raise TyreFileError(f"unknown built-in tyre file {text!r}; known: {known}")
        data = resources.files("ga_nas").joinpath("data", "tyres", BUILTIN_TIR[name]).read_bytes()
        return text, data
    p = Path(path)
    try:
        return str(p), p.read_bytes()
    except FileNotFoundError as exc:
        raise TyreFileError(f"tyre file {p} does not exist") from exc
    except IsADirectoryError as exc:
        raise TyreFileError(f"tyre file {p} is a directory, not a .tir file") from exc
    except OSError as exc:
        raise TyreFileError(f"tyre file {p} cannot be read: {exc.strerror or exc}") from exc


def read_tir(path: str | Path) -> TirFile:
    """Read and check a .tir file (a path or ``builtin:tvd3`` / ``builtin:pac2002_185_80R14``).

    Raises :class:`TyreFileError` for a file that cannot be read or parsed, non-SI units or an
    unsupported model version. Coefficients are checked when a model asks for them.
    """
    source, data = resolve_tir_path(path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    sections, tables = _parse(source, text)
    _check_units(source, sections.get("UNITS", {}))
    fittyp = _fittyp(source, sections)
    return TirFile(
        source=source,
        sections=sections,
        tables=tables,
        sha256=hashlib.sha256(data).hexdigest(),
        fittyp=fittyp,
        version=SUPPORTED_VERSIONS[fittyp],
    )


def _parse(
    source: str, text: str
) -> tuple[dict[str, dict[str, float | str]], dict[str, tuple[tuple[str, ...], tuple[tuple[float, ...], ...]]]]:
    sections: dict[str, dict[str, float | str]] = {}
    tables: dict[str, tuple[tuple[str, ...], list[tuple[float, ...]]]] = {}
    current = ""
    in_table = False
    for lineno, raw_line in enumerate(text.splitlines(), start=1):
        line = raw_line.strip()
        if not line or line[0] in "!$":
            continue
        where = f"tyre file {source}, line {lineno}"
        header = _SECTION_RE.match(line)
        if header:
            current = header.group(1).upper()
            sections.setdefault(current, {})
            in_table = False
            continue
        if line.startswith("{"):
            if not line.rstrip().endswith("}") and "}" not in line:
                raise TyreFileError(f"{where}: table header {line!r} has no closing '}}'")
            columns = tuple(line[1 : line.index("}")].split())
            tables[current] = (columns, [])
            in_table = True
            continue
        match = _KEY_RE.match(line)
        if match:
            key = match.group(1).upper()
            value = _parse_value(where, key, match.group(2))
            entries = sections.setdefault(current, {})
            if key in entries:
                raise TyreFileError(f"{where}: {key} is given twice in section [{current or '-'}]")
            entries[key] = value
            in_table = False
            continue
        if in_table:
            cells = _strip_comment(line).split()
            try:
                row = tuple(_to_float(c) for c in cells)
            except ValueError as exc:
                raise TyreFileError(
                    f"{where}: table row in section [{current}] must hold numbers; got {line!r}"
                ) from exc
            if row:
                tables[current][1].append(row)
            continue
        raise TyreFileError(f"{where}: cannot read {line!r} (expected [SECTION], KEY = value or a comment)")
    frozen_tables = {k: (cols, tuple(rows)) for k, (cols, rows) in tables.items()}
    return sections, frozen_tables


def _strip_comment(text: str) -> str:
    for marker in ("$", "!"):
        pos = text.find(marker)
        if pos >= 0:
            text = text[:pos]
    return text.strip()


def _parse_value(where: str, key: str, text: str) -> float | str:
    text = text.strip()
    if text[:1] in ("'", '"'):
        quote = text[0]
        end = text.find(quote, 1)
        if end < 0:
            raise TyreFileError(f"{where}: the string value of {key} has no closing quote: {text!r}")
        return text[1:end]
    token = _strip_comment(text)
    if not token:
        raise TyreFileError(f"{where}: {key} has no value")
    try:
        return _to_float(token)
    except ValueError:
        return Unquoted(token)


def _to_float(token: str) -> float:
    try:
        return float(token)
    except ValueError:
        # Fortran-style exponents: 1.0D-3
        if re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)[dD][+-]?\d+", token):
            return float(token.replace("D", "e").replace("d", "e"))
        raise


def _check_units(source: str, units: dict[str, float | str]) -> None:
    """Refuse non-SI units (a missing [UNITS] block is taken as SI)."""
    for key, allowed in SI_UNITS.items():
        if key not in units:
            continue
        value = units[key]
        if not isinstance(value, str) or value.strip().lower() not in allowed:
            raise TyreFileError(
                f"tyre file {source}: [UNITS] {key} = {value!r} is not supported; ga-nas reads SI files "
                f"only ({key} one of {', '.join(sorted(allowed))})"
            )


def _fittyp(source: str, sections: dict[str, dict[str, float | str]]) -> int:
    model = sections.get("MODEL", {})
    raw = model.get("FITTYP")
    if raw is not None:
        if isinstance(raw, str) or raw != int(raw) or int(raw) not in SUPPORTED_VERSIONS:
            raise TyreFileError(
                f"tyre file {source}: [MODEL] FITTYP = {raw!r} is not supported; supported: {_SUPPORTED_TEXT}"
            )
        return int(raw)
    fmt = model.get("PROPERTY_FILE_FORMAT")
    if isinstance(fmt, str) and fmt.strip().upper() in _PROPERTY_FILE_FORMATS:
        return _PROPERTY_FILE_FORMATS[fmt.strip().upper()]
    found = f"PROPERTY_FILE_FORMAT = {fmt!r}" if fmt is not None else "neither FITTYP nor PROPERTY_FILE_FORMAT"
    raise TyreFileError(
        f"tyre file {source}: [MODEL] has {found}; the Magic Formula version must be one of: {_SUPPORTED_TEXT}"
    )


__all__ = ["BUILTIN_TIR", "SI_UNITS", "SUPPORTED_VERSIONS", "TirFile", "Unquoted", "read_tir", "resolve_tir_path"]
