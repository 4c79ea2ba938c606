"""The best-members table of the report: it fits a 1300 px page, and shows what the journal holds."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path

from ga_nas.encoding import Architecture
from ga_nas.errors import python_option
from ga_nas.report import build_report
from ga_nas.report.html import _best_table
from ga_nas.storage.records import EvalStatus, EvaluationRecord

#: The width model of the page (its CSS): at a 1300 px window the body's content is 78em of 16 px;
#: the table's font is 0.9em (14.4 px), a cell of the members table has 0.4em of padding each side and a 1 px border.
CONTENT_PX = 78 * 16
FONT_PX = 0.9 * 16
#: Generous glyph widths: 0.62em a character of text (wider than the digits and the average letter
#: of common sans-serif faces), 0.6em of the code font (0.92em) for the genome.
TEXT_PX, CODE_PX = 0.62 * FONT_PX, 0.6 * 0.92 * FONT_PX
CELL_PX = 2 * 0.4 * FONT_PX + 1

#: A search as wide as the thesis runs' (six long signal names, three outputs, two hidden layers)
INPUTS = ("steer_wheel", "wishbone", "wishbone_other", "kingpin_Fx", "kingpin_Fy", "link_force")
OUTPUTS = ("alpha", "mu_u", "mu")


class _Cells(HTMLParser):
    """Per cell of the first ``table.members``: its unbreakable runs, as (text, is_code)."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[list[tuple[str, bool]]]] = []
        self._in_table = self._cell = False
        self._code = 0

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table" and "members" in (attrs.get("class") or ""):
            self._in_table = True
        elif self._in_table and tag == "tr":
            self.rows.append([])
        elif self._in_table and tag in ("td", "th"):
            self.rows[-1].append([("", False)])
            self._cell = True
        elif self._cell and tag in ("wbr", "br"):
            self.rows[-1][-1].append(("", False))
        elif self._cell and tag == "span" and "key" in (attrs.get("class") or ""):
            self._code += 1
            self.rows[-1][-1].append(("", True))

    def handle_endtag(self, tag):
        if tag == "table":
            self._in_table = False
        elif tag in ("td", "th"):
            self._cell = False
        elif tag == "span" and self._code:
            self._code -= 1
            self.rows[-1][-1].append(("", False))

    def handle_data(self, data):
        if not self._cell:
            return
        cell = self.rows[-1][-1]
        for i, word in enumerate(re.split(r"\s+", data)):
            if i:
                cell.append(("", bool(self._code)))
            text, code = cell[-1]
            cell[-1] = (text + word, code)


def min_content_px(html: str) -> tuple[int, float]:
    """The columns of the members table and the narrowest width it can be laid out in without
    breaking a word (each column as wide as its longest unbreakable run)."""
    parser = _Cells()
    parser.feed(html)
    rows = parser.rows
    n_columns = len(rows[0])
    assert all(len(r) == n_columns for r in rows), "every row has the header's columns"
    widths = [0.0] * n_columns
    for row in rows:
        for c, runs in enumerate(row):
            for text, code in runs:
                widths[c] = max(widths[c], len(text) * (CODE_PX if code else TEXT_PX))
    return n_columns, sum(w + CELL_PX for w in widths)


class _WideRun:
    """A run's view with the thesis runs' widths: what the table is drawn from."""

    path = Path("runs/thesis_run1-20260101-120000")
    outputs = list(OUTPUTS)

    def __init__(self) -> None:
        self.records = []
        for i in range(10):
            arch = Architecture(INPUTS, OUTPUTS, (16, 8), ("logistic", "logistic"), "logistic")
            errors = {s: {o: 0.000123456 + i for o in OUTPUTS} for s in ("train", "val", "test")}
            self.records.append(EvaluationRecord(
                key=arch.key + f"#{i}", genome="10110111011011101101", generation=120 + i, seed=i,
                architecture=arch.to_dict(), n_params=arch.n_params, status=EvalStatus.OK,
                fitness=0.123456789, accuracy=0.123456789, errors=errors))

    def ranking(self):
        return self.records

    def has_weights(self, key):
        return key.endswith("#0")


def test_the_table_of_a_wide_search_fits_a_1300_px_page():
    html = "\n".join(_best_table(_WideRun(), 10, python_option))
    n_columns, width = min_content_px(html)
    assert n_columns == 7 + 2 * len(OUTPUTS) + 1  # rank, network and genome, inputs, 4 numbers, RMSEs, status
    assert width <= CONTENT_PX, f"the table needs {width:.0f} px; the page has {CONTENT_PX}"
    assert '<div class="wide">' in html  # and a still wider one scrolls inside the page, not the page itself
    assert "wishbone_<wbr>other" in html and "16(logistic)-<wbr>8(logistic)" in html
    assert '<span class="key">10110111<wbr>01101110<wbr>1101</span>' in html


def test_the_table_of_a_real_run_fits(run_copy, tmp_path):
    build_report(run_copy, tmp_path / "r")
    n_columns, width = min_content_px((tmp_path / "r" / "index.html").read_text(encoding="utf-8"))
    assert n_columns == 7 + 2 * 2 + 1 and width <= CONTENT_PX


def test_a_text_in_a_number_field_is_shown_as_written(run_copy, tmp_path):
    """The journal's record says n/a where an error belongs: the table shows n/a (not nan, not -)."""
    from ga_nas.storage.journal import CHECKSUM_FIELD

    path = run_copy / "evaluations.jsonl"
    records = [json.loads(line) for line in path.read_text().splitlines()]
    best = max((r for r in records if r["status"] == "ok"), key=lambda r: (r["fitness"], r["key"]))
    best["errors"]["test"]["alpha"] = "n/a"
    for r in records:
        r.pop(CHECKSUM_FIELD, None)  # a journal of an older version: no checksums
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    result = build_report(run_copy, tmp_path / "r")
    html = (tmp_path / "r" / "index.html").read_text(encoding="utf-8")
    row = re.search(r'<tr><td class="num">1</td>.*?</tr>', html).group()
    cells = re.findall(r'<td class="num">([^<]*)</td>', row)
    assert cells[-2] == "n/a"  # test RMSE alpha, before test RMSE mu_u
    assert "nan" not in row
    assert result.problems == ()
