"""The split table (split.csv of a run and of an exported model): one row per data row, in order."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.datasets.splits import RowSplit
from ga_nas.errors import DataError


def test_the_table_is_the_documented_form_and_reads_back():
    split = RowSplit(np.array(["train", "", "test", "val"], dtype=object))
    assert split.to_csv() == "row,split\n0,train\n1,\n2,test\n3,val\n"
    back = RowSplit.from_csv(split.to_csv())
    assert list(back.labels) == ["train", "", "test", "val"] and back.n_rows == 4
    assert back.counts() == {"train": 1, "val": 1, "test": 1}
    assert list(back.column()) == ["train", None, "test", "val"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("row,label\n0,train\n", r"t.csv: not a split table \(its first line must be 'row,split'\)"),
        ("row,split\n0,train\n2,test\n", r"t.csv: line 3 is '2,test'; expected row 1"),
        ("row,split\n0,training\n", r"line 2 is '0,training'"),
        ("", "not a split table"),
    ],
)
def test_a_damaged_table_is_refused_naming_the_line(text, message):
    with pytest.raises(DataError, match=message):
        RowSplit.from_csv(text, source="t.csv")


def test_labels_other_than_the_splits_are_refused():
    with pytest.raises(ValueError, match="labels must be"):
        RowSplit(np.array(["train", "x"], dtype=object))
