"""``DatasetCache``: a spec generated once is read back, the same frame to the bit; anything else is generated again."""

from __future__ import annotations

import pandas as pd
from run_helpers import small_config

from ga_nas.datasets.cache import DatasetCache
from ga_nas.datasets.io import fingerprint
from ga_nas.datasets.make import make_dataset


def _counting():
    calls = []

    def make(spec):
        calls.append(spec.name)
        return make_dataset(spec)

    return make, calls


def test_a_spec_is_generated_once_and_read_back_the_same(tmp_path):
    spec = small_config().data.generate
    make, calls = _counting()
    cache = DatasetCache(tmp_path / "data")
    first, utilisation = cache.get(spec, make)
    second, again = cache.get(spec, make)
    assert calls == ["small"]
    fresh, sidecar = make_dataset(spec)
    assert fingerprint(second) == fingerprint(first) == fingerprint(fresh)
    pd.testing.assert_frame_equal(second.reset_index(drop=True), fresh.reset_index(drop=True), check_dtype=False)
    assert utilisation == again == sidecar.utilisation
    assert sorted(p.suffix for p in (tmp_path / "data").iterdir()) == [".json", ".parquet"]


def test_a_damaged_or_other_file_is_generated_again(tmp_path):
    spec = small_config().data.generate
    make, calls = _counting()
    cache = DatasetCache(tmp_path / "data")
    cache.get(spec, make)
    data, meta = cache.paths(spec)
    data.write_bytes(b"not parquet")
    frame, _ = cache.get(spec, make)
    assert calls == ["small", "small"] and fingerprint(frame) == fingerprint(make_dataset(spec)[0])
    other = small_config(**{"data.generate.seed": 6}).data.generate
    assert cache.key(other) != cache.key(spec)
