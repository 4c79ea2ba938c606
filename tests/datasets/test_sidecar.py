"""The typed dataset sidecar: both kinds load from files written before it existed
(tests/data/sidecars, written at 6bdf35c), today's makers write the same records, a round trip
through a file keeps every field, and a bad sidecar is an error naming the file and the key."""

from __future__ import annotations

import copy
import json
from dataclasses import fields

import numpy as np
import pytest
from testpaths import REPO_ROOT

from ga_nas.datasets.io import read_dataset
from ga_nas.datasets.make import load_dataset_spec, make_dataset, write_dataset
from ga_nas.datasets.sidecar import (
    SIDECAR_KINDS,
    SIDECAR_SCHEMA,
    DatasetSidecar,
    ManoeuvreDatasetSidecar,
    TyreDatasetSidecar,
    read_sidecar,
)
from ga_nas.errors import DataError
from ga_nas.testing.documents import differences

OLD = REPO_ROOT / "tests" / "data" / "sidecars"
# what differs between two makings of the same spec: the time, the version, where the spec and data were
MAKING = ("created", "ga_nas_version", "spec_file", "file", "format")


def old_doc(name: str) -> dict:
    return json.loads((OLD / f"{name}.json").read_text(encoding="utf-8"))


def test_an_old_tyre_design_sidecar_loads_with_its_fields():
    dataset = read_dataset(OLD / "tyre_v1.csv")
    sidecar = dataset.sidecar
    assert type(sidecar) is TyreDatasetSidecar and sidecar.kind == "tyre_designs"
    assert "kind" not in old_doc("tyre_v1")  # written before the field existed
    assert (sidecar.name, sidecar.seed, sidecar.rows, sidecar.format) == ("tyre_v1", 5, 18, "csv")
    assert sidecar.splits == {"train": 7, "val": 2, "test": 9}
    assert [p["name"] for p in sidecar.parts] == ["sweep"] and sidecar.parts[0]["rows"] == 18
    assert sidecar.fingerprint == dataset.fingerprint  # the CSV still holds the data it was made with
    assert sidecar.utilisation == "lateral" and dataset.utilisation == "lateral"
    assert sidecar.tyre_spec["tir"] == "builtin:tvd3"
    # nothing lost: the document is the file's, plus the kind
    doc = sidecar.to_json()
    assert doc.pop("kind") == "tyre_designs" and doc == old_doc("tyre_v1")


def test_an_old_manoeuvre_sidecar_loads_with_its_fields_and_writes_back_the_same_document():
    dataset = read_dataset(OLD / "manoeuvres_v1.csv")
    sidecar = dataset.sidecar
    assert type(sidecar) is ManoeuvreDatasetSidecar
    assert sidecar.wheels == ["FR"] and [m["name"] for m in sidecar.manoeuvres] == ["slalom"]
    assert sidecar.vehicle["mass_kg"] == 1250 and sidecar.simulation["rate_hz"] == 10
    assert sidecar.tyre["scale_lmux"] is True and sidecar.utilisation == "lateral"
    assert sidecar.tyre_spec is None  # a manoeuvre spec's tyre section names no tyre model
    assert sidecar.fingerprint == dataset.fingerprint
    doc = sidecar.to_json()
    assert doc == old_doc("manoeuvres_v1") and list(doc) == list(old_doc("manoeuvres_v1"))


#: How closely data generated on another machine agree with the old files (relative to each
#: column's largest magnitude): numpy's SIMD loops and libm are not pinned (ga_nas/machine.py), and
#: the vehicle model integrates their last bits (measured here: 1.6e-15 against the development machine).
DATA_RTOL = 1e-12


def _column_differences(frame, recorded, rtol):
    out = []
    assert list(frame.columns) == list(recorded.columns) and len(frame) == len(recorded)
    for name in frame.columns:
        a, b = frame[name], recorded[name]
        if a.dtype.kind == "f":
            scale = max(float(np.abs(b).max()), 1e-300)
            worst = float(np.abs(a.to_numpy() - b.to_numpy()).max()) / scale
            if not worst <= rtol:
                out.append(f"{name}: {worst:.2g} of its magnitude")
        elif not a.astype(str).equals(b.astype(str)):
            out.append(f"{name}: other values")
    return out


@pytest.mark.parametrize("name", ["tyre_v1", "manoeuvres_v1"])
def test_todays_makers_record_what_the_old_code_recorded(name):
    spec_path = OLD / f"{name}.yaml"
    frame, sidecar = make_dataset(load_dataset_spec(spec_path), spec_path=spec_path)
    old = DatasetSidecar.from_json(old_doc(name))
    assert type(sidecar) is type(old)
    if sidecar.fingerprint != old.fingerprint:  # another machine's last bits: the data within DATA_RTOL
        assert _column_differences(frame, read_dataset(OLD / f"{name}.csv").frame, DATA_RTOL) == []
    skip = (*MAKING, "fingerprint")
    now = {k: v for k, v in sidecar.to_json().items() if k not in skip}
    assert differences(now, {k: v for k, v in old.to_json().items() if k not in skip}, rtol=DATA_RTOL) == []


def test_a_sidecar_survives_a_round_trip_through_its_file(tmp_path):
    frame, sidecar = make_dataset(load_dataset_spec(OLD / "tyre_v1.yaml"), spec_path=OLD / "tyre_v1.yaml")
    data_path, meta_path = write_dataset(frame, sidecar, tmp_path / "d.parquet")
    back = read_sidecar(data_path)
    assert back.to_json() == sidecar.written_as("d.parquet", "parquet").to_json()
    assert json.loads(meta_path.read_text())["kind"] == "tyre_designs"
    # the mapping view is the JSON document
    assert dict(back) == back.to_json() and back["splits"] == back.splits and back == back.to_json()
    # keys this version does not know are kept
    doc = {**back.to_json(), "made_with": {"note": "a later version's field"}}
    again = DatasetSidecar.from_json(doc)
    assert again.extra == {"made_with": {"note": "a later version's field"}} and again.to_json() == doc


def test_write_dataset_takes_the_json_document_too(tmp_path):
    frame, sidecar = make_dataset(load_dataset_spec(OLD / "tyre_v1.yaml"))
    write_dataset(frame, sidecar.to_json(), tmp_path / "d.csv")
    assert read_sidecar(tmp_path / "d.csv").to_json() == sidecar.written_as("d.csv", "csv").to_json()


def test_the_document_order_and_the_type_checks_name_every_field():
    from ga_nas.datasets.sidecar import _FIELD_TYPES

    for klass in SIDECAR_KINDS.values():
        names = sorted(f.name for f in fields(klass) if f.name != "extra")
        assert sorted(klass.field_order) == names and set(names) <= set(_FIELD_TYPES)
    with pytest.raises(TypeError, match="make one of SIDECAR_KINDS"):
        DatasetSidecar(name="x")


def test_no_sidecar_and_someone_elses_json(tmp_path):
    (tmp_path / "d.csv").write_text("a,b\n1,2\n")
    assert read_sidecar(tmp_path / "d.csv") is None
    dataset = read_dataset(tmp_path / "d.csv")
    assert dataset.sidecar is None and dataset.meta == {} and dataset.utilisation is None
    (tmp_path / "d.json").write_text(json.dumps({"schema": "someone.else/3", "rows": "many"}))
    assert read_sidecar(tmp_path / "d.csv") is None
    (tmp_path / "d.json").write_text(json.dumps({"schema": SIDECAR_SCHEMA, "name": "mine"}))
    minimal = read_sidecar(tmp_path / "d.csv")
    assert type(minimal) is TyreDatasetSidecar and minimal.name == "mine" and minimal.fingerprint is None


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"rows": "18"}, r"d\.json: rows: expected an integer or null; got \"18\" \(the sidecar of d\.csv; fix or remove it\)"),
        ({"seed": True}, r"d\.json: seed: expected an integer or null; got true"),
        ({"tyre": ["magic_formula"]}, r"d\.json: tyre: expected an object or null"),
        ({"parts": {"name": "sweep"}}, r"d\.json: parts: expected a list or null"),
        ({"kind": "trailer"}, r"d\.json: kind: unknown dataset kind 'trailer'; allowed: tyre_designs, manoeuvres"),
    ],
)
def test_a_bad_sidecar_names_the_file_the_key_and_what_is_allowed(tmp_path, change, message):
    (tmp_path / "d.csv").write_text((OLD / "tyre_v1.csv").read_text())
    doc = {**copy.deepcopy(old_doc("tyre_v1")), **change}
    (tmp_path / "d.json").write_text(json.dumps(doc))
    with pytest.raises(DataError, match=message):
        read_dataset(tmp_path / "d.csv")


def test_from_json_of_one_kind_refuses_the_other():
    with pytest.raises(DataError, match=r"kind: 'manoeuvres'; expected 'tyre_designs'"):
        TyreDatasetSidecar.from_json(old_doc("manoeuvres_v1"))
    assert DatasetSidecar.of({}) is None and DatasetSidecar.of(None) is None


def test_the_baseline_tyre_of_old_sidecars():
    from ga_nas.estimator.evaluation import sidecar_tyre
    from ga_nas.tyres import MagicFormula

    tyre = sidecar_tyre(read_dataset(OLD / "tyre_v1.csv"))  # from the spec's tyre section
    assert isinstance(tyre, MagicFormula) and not tyre.scale_lmux
    tyre = sidecar_tyre(read_dataset(OLD / "manoeuvres_v1.csv"))  # from the tyre's description
    assert isinstance(tyre, MagicFormula) and tyre.scale_lmux
