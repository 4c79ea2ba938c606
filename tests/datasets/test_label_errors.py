"""Inexact friction labels (a spec's ``labels`` section, issue 19 point 4): the same seed gives
the same offsets, the exact and the inexact labels are both kept, one offset per surface or per
manoeuvre within the range, the noise of the std given; bad settings refused with their key;
evaluation can take either label set."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from ga_nas.config.loading import validate
from ga_nas.config.vehicle import ManoeuvreDatasetSpec
from ga_nas.datasets.labels import exact_name, with_labels
from ga_nas.datasets.make import DatasetSpec, make_dataset
from ga_nas.errors import ConfigError, DataError

TYRE = {
    "name": "labels", "seed": 11,
    "tyre": {"kind": "brush", "cornering_stiffness": 60000, "half_length": 0.07, "Fz_nominal": 4000},
    "parts": [{"name": "grid", "kind": "grid", "alpha": {"linspace": [0.01, 0.2, 8]}, "Fz": [3000, 5000],
               "friction": [0.4, 0.8, 1.0], "split": "train"}],
}
MANOEUVRES = {
    "kind": "manoeuvres", "name": "labels", "seed": 5, "rate": 50, "wheels": ["FL", "FR"],
    "manoeuvres": [
        {"name": "high", "kind": "slalom", "speed": 20, "friction": 0.8, "amplitude": 0.03, "frequency": 0.5,
         "lead_in": 0.5, "duration": 2},
        {"name": "low", "kind": "slalom", "speed": 20, "friction": 0.4, "amplitude": 0.03, "frequency": 0.5,
         "lead_in": 0.5, "duration": 2},
        {"name": "lanes", "kind": "lane_change", "speed": 20, "friction": {"kind": "lanes", "boundaries": [1.75],
         "mu": [0.8, 0.4]}, "lateral_offset": 3.5, "steer_period": 2.4},
    ],
}


def _tyre(labels=None, seed=11):
    spec = validate(DatasetSpec, {**copy.deepcopy(TYRE), "seed": seed, **({"labels": labels} if labels else {})})
    return make_dataset(spec)


def _manoeuvres(labels=None, seed=5):
    spec = {**copy.deepcopy(MANOEUVRES), "seed": seed, **({"labels": labels} if labels else {})}
    return make_dataset(validate(ManoeuvreDatasetSpec, spec))


@pytest.fixture(scope="module")
def exact_manoeuvres():
    return _manoeuvres()


def test_the_same_seed_gives_the_same_offsets_and_another_seed_others():
    (a, sa), (b, sb), (c, sc) = (_tyre({"mu": {"offset": 0.1}}, seed=s) for s in (11, 11, 12))
    assert a.equals(b) and sa.extra["label_errors"] == sb.extra["label_errors"]
    assert sa.extra["label_errors"]["mu"]["offsets"] != sc.extra["label_errors"]["mu"]["offsets"]


def test_exact_and_inexact_labels_are_both_kept_one_offset_per_surface():
    clean, _ = _tyre()
    frame, sidecar = _tyre({"mu": {"offset": 0.1}})
    assert list(frame.columns)[-2:] == [exact_name("mu"), "split"] and exact_name("mu") == "mu_exact"
    assert frame["mu_exact"].equals(clean["mu"])
    assert frame.drop(columns=["mu", "mu_exact"]).equals(clean.drop(columns=["mu"]))  # nothing else moved
    offsets = sidecar.extra["label_errors"]["mu"]["offsets"]
    assert sorted(offsets) == ["0.4", "0.8", "1"]  # the friction levels of the designs
    for level, offset in offsets.items():
        rows = np.isclose(frame["friction"], float(level))
        assert (frame.loc[rows, "mu"] - frame.loc[rows, "mu_exact"]).to_numpy() == pytest.approx(offset, abs=1e-15)
        assert abs(offset) <= 0.1
    assert len(set(offsets.values())) == 3


def test_one_offset_per_manoeuvre_or_per_road_surface(exact_manoeuvres):
    clean, _ = exact_manoeuvres
    frame, sidecar = _manoeuvres({"mu": {"offset": 0.1, "per": "manoeuvre"}})
    assert frame["mu_exact"].equals(clean["mu"])
    diff = frame["mu"] - frame["mu_exact"]
    per_manoeuvre = sidecar.extra["label_errors"]["mu"]["offsets"]
    for name, offset in per_manoeuvre.items():
        assert diff[frame["manoeuvre"] == name].to_numpy() == pytest.approx(offset, abs=1e-15)
    # per surface: the two lanes of the lane change share the offsets of the slaloms on 0.8 and 0.4
    frame, sidecar = _manoeuvres({"mu": {"offset": 0.1}})
    offsets = sidecar.extra["label_errors"]["mu"]["offsets"]
    assert sorted(offsets) == ["0.4", "0.8"]
    diff = (frame["mu"] - frame["mu_exact"]).to_numpy()
    lanes = (frame["manoeuvre"] == "lanes").to_numpy()
    on_high = lanes & (frame["friction"] > frame["friction"].min() * 1.5).to_numpy()
    assert set(np.round(diff[lanes], 12)) == {round(offsets["0.4"], 12), round(offsets["0.8"], 12)}
    assert diff[on_high] == pytest.approx(offsets["0.8"], abs=1e-15)


def test_noise_on_the_label_has_the_std_given(exact_manoeuvres):
    frame, _ = _manoeuvres({"mu": {"std": 0.02}, "mu_u": {"offset": 0.05, "std": 0.01}})
    assert 0.015 < np.std(frame["mu"] - frame["mu_exact"]) < 0.025
    assert frame["mu_u_exact"].equals(exact_manoeuvres[0]["mu_u"])
    assert np.abs(frame["mu_u"] - frame["mu_u_exact"]).max() < 0.05 + 6 * 0.01


@pytest.mark.parametrize(("labels", "message"), [
    ({"mu": {"offset": 1.5}}, r"labels\.mu\.offset"),
    ({"mu": {"std": -0.1}}, r"labels\.mu\.std"),
    ({"mu": {"offset": 0.1, "per": "lap"}}, r"labels\.mu\.per"),
    ({"Fy": {"offset": 0.1}}, "labels on Fy: not a friction label"),
])
def test_bad_label_settings_are_refused_with_the_key(labels, message):
    with pytest.raises(ConfigError, match=message):
        validate(ManoeuvreDatasetSpec, {**copy.deepcopy(MANOEUVRES), "labels": labels}, "spec.yaml")
    with pytest.raises(ConfigError, match=message):
        validate(DatasetSpec, {**copy.deepcopy(TYRE), "labels": labels}, "spec.yaml")


def test_noise_on_a_label_points_to_the_labels_section_and_per_manoeuvre_needs_manoeuvres():
    with pytest.raises(ConfigError, match=r"noise on mu: not a measured signal but a friction label.*labels\.mu"):
        validate(ManoeuvreDatasetSpec, {**copy.deepcopy(MANOEUVRES), "noise": {"mu": {"std": 0.1}}}, "spec.yaml")
    with pytest.raises(ConfigError, match=r"labels\.mu\.per: manoeuvre, but the dataset has no manoeuvre column"):
        _tyre({"mu": {"offset": 0.1, "per": "manoeuvre"}})


def test_evaluation_takes_the_exact_or_the_measured_labels():
    frame, _ = _tyre({"mu": {"offset": 0.1}})
    assert with_labels(frame, "measured") is frame
    exact = with_labels(frame, "exact")
    assert exact["mu"].equals(frame["mu_exact"]) and not exact["mu"].equals(frame["mu"])
    clean, _ = _tyre()
    with pytest.raises(DataError, match="no <label>_exact column"):
        with_labels(clean, "exact")
    with pytest.raises(ConfigError, match="allowed are measured, exact"):
        with_labels(frame, "true")


def test_a_spec_without_labels_records_no_labels_key():
    spec = validate(DatasetSpec, copy.deepcopy(TYRE))
    assert "labels" not in spec.model_dump(mode="json")
    _, sidecar = _tyre()
    assert "label_errors" not in sidecar.to_json() and "labels" not in sidecar.spec


def test_read_dataset_takes_the_exact_labels_and_keeps_the_files_fingerprint(tmp_path):
    from ga_nas.datasets.io import read_dataset

    frame, _ = _tyre({"mu": {"offset": 0.1}})
    path = tmp_path / "d.parquet"
    frame.to_parquet(path, index=False)
    measured, exact = read_dataset(path), read_dataset(path, labels="exact")
    assert exact.fingerprint == measured.fingerprint
    assert exact.frame["mu"].equals(frame["mu_exact"]) and measured.frame["mu"].equals(frame["mu"])
