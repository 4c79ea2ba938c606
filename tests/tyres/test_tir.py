"""The .tir reader on the shipped files and on broken copies of them."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest

from ga_nas.errors import DataError, TyreFileError
from ga_nas.tyres import BUILTIN_TIR, MagicFormula, TirFile, read_tir
from tests.conftest import PAC2002_TIR, TVD3_TIR, TYRE_DIR


def _edit(src: Path, dst: Path, pattern: str, replacement: str) -> Path:
    text = src.read_text()
    new, n = re.subn(pattern, replacement, text, count=1, flags=re.MULTILINE)
    assert n == 1, f"pattern {pattern!r} not found in {src.name}"
    dst.write_text(new)
    return dst


def test_both_shipped_files_parse():
    tvd3 = read_tir(TVD3_TIR)
    assert isinstance(tvd3, TirFile)
    assert (tvd3.fittyp, tvd3.version) == (61, "6.1")
    assert tvd3.number("PDY1", section="LATERAL_COEFFICIENTS") == 0.8785
    assert tvd3.number("FNOMIN", section="VERTICAL") == 4000.0
    assert tvd3.value("TYRESIDE") == "LEFT"
    assert tvd3.sections["UNITS"]["ANGLE"] == "radians"
    # '$' trailing comments are dropped, '!' comment lines skipped (Q_FZ1 is commented out)
    assert tvd3.number("Q_V1", section="VERTICAL") == 7.742e-4 and "Q_FZ1" not in tvd3
    assert tvd3.sha256 == hashlib.sha256(TVD3_TIR.read_bytes()).hexdigest()

    pac = read_tir(PAC2002_TIR)
    assert (pac.fittyp, pac.version) == (6, "5.2")
    assert pac.value("PROPERTY_FILE_FORMAT") == "PAC2002"
    assert pac.number("VERTICAL_STIFFNESS", section="VERTICAL") == 1.75e5  # written 1.75e+005
    assert pac.number("PDX3", section="LONGITUDINAL_COEFFICIENTS") == 9.9376e-006
    columns, rows = pac.tables["SHAPE"]
    assert columns == ("radial", "width")
    assert rows == ((1.0, 0.0), (1.0, 0.4), (1.0, 0.9), (0.9, 1.0))
    assert pac.sha256 == hashlib.sha256(PAC2002_TIR.read_bytes()).hexdigest()


def test_builtin_names_resolve_to_the_shipped_files():
    assert set(BUILTIN_TIR) == {"tvd3", "pac2002_185_80R14"}
    assert read_tir("builtin:tvd3").sha256 == read_tir(TVD3_TIR).sha256
    assert read_tir("builtin:pac2002_185_80R14").sha256 == read_tir(PAC2002_TIR).sha256
    for name in BUILTIN_TIR.values():
        assert (TYRE_DIR / name).is_file()
    with pytest.raises(TyreFileError, match=r"unknown built-in tyre file 'builtin:nope'; known: builtin:tvd3"):
        read_tir("builtin:nope")


def test_missing_coefficient_is_refused_naming_file_coefficient_and_section(tmp_path):
    broken = _edit(TVD3_TIR, tmp_path / "no_qdz1.tir", r"^QDZ1 .*\n", "")
    read_tir(broken)  # the reader itself does not know which coefficients a model needs
    with pytest.raises(TyreFileError) as err:
        MagicFormula.from_tir(broken)
    message = str(err.value)
    assert str(broken) in message and "QDZ1" in message and "[ALIGNING_COEFFICIENTS]" in message
    assert "missing" in message


def test_non_numeric_coefficient_is_refused_with_the_bad_value(tmp_path):
    broken = _edit(TVD3_TIR, tmp_path / "pdy1_abc.tir", r"^PDY1 .*$", "PDY1    = abc        $ broken")
    with pytest.raises(TyreFileError) as err:
        MagicFormula.from_tir(broken)
    message = str(err.value)
    assert str(broken) in message and "PDY1" in message and "[LATERAL_COEFFICIENTS]" in message
    assert "'abc'" in message and "must be a number" in message
    # and a quoted string where a number belongs is refused the same way
    quoted = _edit(PAC2002_TIR, tmp_path / "quoted.tir", r"^QBZ1 .*$", "QBZ1 = '9.2824'")
    with pytest.raises(TyreFileError, match=r"QBZ1 \(section \[ALIGNING_COEFFICIENTS\]\) must be a number; got '9.2824'"):
        MagicFormula.from_tir(quoted)


def test_tyre_file_error_is_a_data_error():
    assert issubclass(TyreFileError, DataError)


@pytest.mark.parametrize(
    "pattern, replacement, fragment",
    [
        (r"^LENGTH .*$", "LENGTH = 'mm'", r"\[UNITS\] LENGTH = 'mm' is not supported"),
        (r"^FORCE .*$", "FORCE = 'kN'", r"\[UNITS\] FORCE = 'kN' is not supported"),
        (r"^ANGLE .*$", "ANGLE = 'deg'", r"\[UNITS\] ANGLE = 'deg' is not supported.*radian"),
    ],
)
def test_non_si_units_are_refused_naming_key_and_value(tmp_path, pattern, replacement, fragment):
    broken = _edit(TVD3_TIR, tmp_path / "units.tir", pattern, replacement)
    with pytest.raises(TyreFileError, match=fragment):
        read_tir(broken)


def test_unknown_fittyp_lists_the_supported_ones(tmp_path):
    broken = _edit(TVD3_TIR, tmp_path / "fittyp.tir", r"^FITTYP .*$", "FITTYP = 52")
    with pytest.raises(TyreFileError) as err:
        read_tir(broken)
    message = str(err.value)
    assert "FITTYP = 52.0 is not supported" in message
    for supported in ("5 or 6", "61", "62", "PAC2002"):
        assert supported in message
    unknown_format = _edit(PAC2002_TIR, tmp_path / "fmt.tir", r"^PROPERTY_FILE_FORMAT .*$", "PROPERTY_FILE_FORMAT = 'MF_99'")
    with pytest.raises(TyreFileError, match=r"PROPERTY_FILE_FORMAT = 'MF_99'.*must be one of"):
        read_tir(unknown_format)


def test_fittyp_62_is_mf_6_2(tmp_path):
    mf62 = _edit(TVD3_TIR, tmp_path / "mf62.tir", r"^FITTYP .*$", "FITTYP = 62")
    assert read_tir(mf62).version == "6.2"
    assert MagicFormula.from_tir(mf62).fittyp == 62


@pytest.mark.parametrize(
    "line, fragment",
    [
        ("PDY1 = 'oops", "has no closing quote"),
        ("this is not a tir line", r"line \d+: cannot read 'this is not a tir line'"),
        ("PCY1 = 1.0", r"PCY1 is given twice in section \[LATERAL_COEFFICIENTS\]"),
        ("PCY1 =", "PCY1 has no value"),
    ],
)
def test_malformed_lines_are_refused_with_their_line_number(tmp_path, line, fragment):
    broken = _edit(TVD3_TIR, tmp_path / "bad.tir", r"^(PCY1 .*)$", r"\1" + "\n" + line.replace("\\", "\\\\"))
    with pytest.raises(TyreFileError, match=fragment):
        read_tir(broken)


def test_value_syntax_details(tmp_path):
    extra = "\n".join(
        [
            "[EXTRA]",
            "A_FORTRAN = 1.5D-3 ! fortran exponent, '!' comment",
            "B_QUOTED = 'a $ inside quotes' $ comment",
            "C_PLAIN=2",
        ]
    )
    path = tmp_path / "extra.tir"
    path.write_text(TVD3_TIR.read_text() + "\n" + extra + "\n")
    tir = read_tir(path)
    assert tir.number("A_FORTRAN", section="EXTRA") == 1.5e-3
    assert tir.value("B_QUOTED") == "a $ inside quotes"
    assert tir.number("C_PLAIN", section="EXTRA") == 2.0


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(TyreFileError, match="does not exist"):
        read_tir(tmp_path / "absent.tir")
    with pytest.raises(TyreFileError, match="is a directory"):
        read_tir(tmp_path)
