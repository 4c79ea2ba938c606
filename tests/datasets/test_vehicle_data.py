"""Manoeuvre datasets: layout, splits, measurement errors, seeds, bad specs, the CLI."""

from __future__ import annotations

import copy
import json

import numpy as np
import pandas as pd
import pytest
import yaml

from ga_nas.columns import COLUMNS
from ga_nas.config import load_config
from ga_nas.config.vehicle import ManoeuvreDatasetSpec
from ga_nas.datasets.io import read_dataset
from ga_nas.datasets.make import load_dataset_spec
from ga_nas.datasets.vehicle_data import MANOEUVRE_COLUMNS, make_manoeuvre_dataset, wide_view
from ga_nas.errors import ConfigError

SPEC = {
    "kind": "manoeuvres",
    "name": "tiny",
    "seed": 11,
    "rate": 50,
    "manoeuvres": [
        {"name": "slalom_high", "kind": "slalom", "split": "test", "speed": 20, "friction": 0.8,
         "amplitude": 0.035, "frequency": 0.5, "lead_in": 0.5, "duration": 3},
        {"name": "random_low", "kind": "random_steer", "speed": 15, "friction": 0.4, "rms": 0.03,
         "bandwidth": 1.0, "lead_in": 0.5, "duration": 4},
        {"name": "lane_change", "kind": "lane_change", "speed": 20, "lateral_offset": 3.5, "steer_period": 2.0,
         "lead_in": 0.2, "duration": 2.5, "friction": {"kind": "lanes", "boundaries": [1.75], "mu": [0.8, 0.4]}},
    ],
    "validation": {"fraction": 0.25, "block": 1.0},
    "noise": {"Fy": {"std": 30}, "ay": {"std": 0.05}},
    "bias": {"Mz": 1.5},
    "sensor_bias": {"Fz": {"std": 40}, "yaw_rate": {"std": 0.01}},
}


def make(changes=None, **top):
    spec = copy.deepcopy(SPEC)
    spec.update(top)
    if changes:
        changes(spec)
    return make_manoeuvre_dataset(spec)


@pytest.fixture(scope="module")
def dataset():
    return make()


@pytest.fixture(scope="module")
def clean():
    return make(noise={}, bias={}, sensor_bias={})


def test_layout_columns_and_rows(dataset):
    frame, meta = dataset
    assert tuple(frame.columns) == MANOEUVRE_COLUMNS
    assert all(c in COLUMNS for c in frame.columns)
    samples = [151, 201, 126]
    assert len(frame) == 4 * sum(samples) == meta["rows"]
    assert list(frame["wheel"][:8]) == ["FL", "FR", "RL", "RR"] * 2
    assert list(pd.unique(frame["manoeuvre"])) == ["slalom_high", "random_low", "lane_change"]
    first = frame[frame["manoeuvre"] == "slalom_high"]
    np.testing.assert_allclose(first["t"].to_numpy()[::4], np.arange(151) / 50)
    assert [r["samples"] for r in meta["manoeuvres"]] == samples
    assert meta["kind"] == "manoeuvres" and meta["simulation"]["rate_hz"] == 50


def test_vehicle_signals_are_shared_by_the_wheels_of_a_time_step(dataset):
    frame, _ = dataset
    for column in ("speed", "yaw_rate", "ay", "steer", "split", "t"):
        values = frame[column].to_numpy().reshape(-1, 4)
        assert (values == values[:, :1]).all(), column


def test_splits_by_manoeuvre_and_contiguous_validation_blocks(dataset):
    frame, meta = dataset
    per = frame.groupby("manoeuvre")["split"].agg(lambda s: set(s))
    assert per["slalom_high"] == {"test"}
    assert per["random_low"] == {"train", "val"} and per["lane_change"] == {"train", "val"}
    for name in ("random_low", "lane_change"):
        rows = frame[(frame["manoeuvre"] == name) & (frame["wheel"] == "FR")]
        val_t = rows.loc[rows["split"] == "val", "t"].to_numpy()
        blocks = set(np.minimum((val_t / 1.0).astype(int), int(np.ceil(rows["t"].max())) - 1))
        assert len(blocks) == round(0.25 * np.ceil(rows["t"].max()))
        in_blocks = rows[np.isin(np.minimum((rows["t"] / 1.0).astype(int), int(np.ceil(rows["t"].max())) - 1),
                                 list(blocks))]
        assert (in_blocks["split"] == "val").all()
    assert meta["splits"] == {k: int((frame["split"] == k).sum()) for k in ("train", "val", "test")}


def test_measurement_errors_touch_only_the_named_columns(dataset, clean):
    noisy, meta = dataset
    exact, _ = clean
    for column in ("alpha", "mu", "mu_u", "Fx", "gamma", "speed", "steer", "trail", "friction"):
        np.testing.assert_array_equal(noisy[column], exact[column])
    assert 25 < (noisy["Fy"] - exact["Fy"]).std() < 35
    np.testing.assert_allclose(noisy["Mz"] - exact["Mz"], 1.5)
    # a sensor offset per manoeuvre and wheel (Fz), per manoeuvre (yaw_rate), as recorded
    offsets = (noisy["Fz"] - exact["Fz"]).to_numpy().reshape(-1, 4)
    record = meta["sensor_bias"]["Fz"]["offsets"]
    start = 0
    for m in meta["manoeuvres"]:
        block = offsets[start:start + m["samples"]]
        np.testing.assert_allclose(block, np.tile([record[m["name"]][w] for w in ("FL", "FR", "RL", "RR")],
                                                  (m["samples"], 1)), atol=1e-9)
        start += m["samples"]
    assert set(meta["measurement_errors"]) == {"Fy", "ay", "Mz"}


def test_reproducible_from_the_seed_and_different_with_another(dataset):
    again, meta_again = make()
    frame, meta = dataset
    pd.testing.assert_frame_equal(frame, again)
    assert meta["fingerprint"] == meta_again["fingerprint"]
    other, meta_other = make(seed=12)
    assert meta_other["fingerprint"] != meta["fingerprint"]
    slalom = frame["manoeuvre"] == "slalom_high"
    random = frame["manoeuvre"] == "random_low"
    # the noise differs ...
    assert not np.allclose(frame.loc[slalom, "Fy"], other.loc[slalom, "Fy"])
    # ... a slalom's clean signals do not depend on the seed, random steering does
    np.testing.assert_array_equal(frame.loc[slalom, "alpha"], other.loc[slalom, "alpha"])
    assert not np.allclose(frame.loc[random, "steer"], other.loc[random, "steer"], atol=1e-3)


def test_a_wheel_filter_keeps_the_same_rows(dataset):
    frame, _ = dataset
    fr, meta = make(wheels=["FR"])
    assert set(fr["wheel"]) == {"FR"} and meta["wheels"] == ["FR"] and meta["rows"] == len(frame) // 4
    pd.testing.assert_frame_equal(fr, frame[frame["wheel"] == "FR"].reset_index(drop=True))


def test_wide_view(dataset):
    frame, _ = dataset
    wide = wide_view(frame, wheels=["FR", "FL"])
    assert len(wide) == len(frame) // 4
    assert {"FR_Fy", "FL_Fy", "FR_mu", "ay", "split"} <= set(wide.columns) and "RL_Fy" not in wide.columns
    np.testing.assert_array_equal(wide["FR_Fy"], frame.loc[frame["wheel"] == "FR", "Fy"])
    np.testing.assert_array_equal(wide["ay"], frame.loc[frame["wheel"] == "FL", "ay"])


def test_sidecar_records_the_manoeuvres_and_small_residuals(dataset):
    _, meta = dataset
    json.dumps(meta.to_json())  # JSON-ready
    records = {r["name"]: r for r in meta["manoeuvres"]}
    assert records["lane_change"]["road_mu"] == [0.4, 0.8]
    assert 0.02 < records["lane_change"]["steer_amplitude_rad"] < 0.1
    assert all(r["lift_off_samples"] == 0 for r in records.values())
    assert meta["simulation"]["max_load_transfer_residual_N"] < 5
    assert meta["simulation"]["max_drive_force_residual_N"] < 20
    assert meta["vehicle"]["mass_kg"] == 1250 and meta["tyre"]["kind"] == "magic_formula"
    assert meta["vehicle"]["tyre_peak_mu_at_reference_load"] == pytest.approx(0.8785)


# --------------------------------------------------------------------------- bad specs


def load(tmp_path, spec):
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return load_config(path, ManoeuvreDatasetSpec)


def set_in(spec, dotted, value):
    node = spec
    *path, key = dotted.split(".")
    for part in path:
        node = node[int(part)] if part.isdigit() else node[part]
    node[key] = value


@pytest.mark.parametrize(
    ("dotted", "value", "message"),
    [
        ("seeed", 3, r"seeed: unknown key"),
        ("manoeuvres.0.amplitud", 0.1, r"manoeuvres\.0\.amplitud: unknown key"),
        ("manoeuvres.1.kind", "zigzag", r"manoeuvres\.1.*'slalom'.*'ramp_steer'"),
        ("manoeuvres.0.speed", -5, r"manoeuvres\.0\.speed: .*greater than or equal to 1.*\(got -5\)"),
        ("rate", 0, r"rate: .*greater than 0.*\(got 0\)"),
        ("rate", -100, r"rate: .*greater than 0"),
        ("noise", {"mu": {"std": 0.1}}, r"noise: .*noise on mu: not a measured signal"),
        ("wheels", ["FR", "XX"], r"wheels\.1: "),
        ("manoeuvres.2.amplitude", 0.02, r"exactly one of amplitude and lateral_offset"),
        ("manoeuvres.2.friction", {"kind": "lanes", "boundaries": [1.0, 2.0], "mu": [0.4, 0.8]}, r"one value more"),
        ("manoeuvres.1.name", "slalom_high", r"used twice"),
        ("manoeuvres.0.duration", 0.2, r"duration \(0\.2 s\) must exceed lead_in"),
    ],
)
def test_bad_specs_are_refused_with_the_key_named(tmp_path, dotted, value, message):
    spec = copy.deepcopy(SPEC)
    set_in(spec, dotted, value)
    with pytest.raises(ConfigError, match=message):
        load(tmp_path, spec)


def test_an_unknown_dataset_kind_is_refused(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump({**SPEC, "kind": "manouvres"}), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"kind: unknown dataset kind 'manouvres'; allowed: manoeuvres"):
        load_dataset_spec(path)


def test_a_missing_vehicle_file_is_named(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump({**SPEC, "vehicle": "cars/mine.yaml"}), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"spec\.yaml: vehicle: vehicle 'cars/mine.yaml': no such file"):
        make_manoeuvre_dataset(load_dataset_spec(path), spec_path=path)


# --------------------------------------------------------------------------- the command


def test_dataset_make_writes_a_file_that_reads_back(cli, tmp_path):
    spec = copy.deepcopy(SPEC)
    spec["manoeuvres"] = spec["manoeuvres"][:1] + [{**spec["manoeuvres"][1], "duration": 2}]
    spec["wheels"] = ["FR"]
    spec["output"] = {"path": str(tmp_path / "out" / "tiny.csv")}
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    code, out, err = cli("dataset", "make", path)
    assert code == 0, err
    assert "tiny.csv" in out and "rows" in out
    data = read_dataset(tmp_path / "out" / "tiny.csv", columns=["Fy", "Mz", "Fz", "Fx", "gamma", "ay", "mu"])
    assert set(data.frame["wheel"]) == {"FR"} and data.meta["kind"] == "manoeuvres"
    assert data.fingerprint == data.meta["fingerprint"]
    code, _, err = cli("dataset", "make", path)
    assert code != 0 and "--force" in err


def test_tyre_residuals_option_reaches_the_tyre_and_the_sidecar():
    """``tyre: {residuals: thesis}`` overrides the vehicle file's tyre option (default mfeval)."""
    from ga_nas.datasets.vehicle_data import build_model

    spec = copy.deepcopy(SPEC)
    assert build_model(ManoeuvreDatasetSpec.model_validate(spec)).tyre.residuals == "mfeval"
    spec["tyre"] = {"residuals": "thesis"}
    assert build_model(ManoeuvreDatasetSpec.model_validate(spec)).tyre.residuals == "thesis"
    spec["manoeuvres"] = spec["manoeuvres"][:1]
    spec["manoeuvres"][0]["duration"] = 1.0
    _, meta = make_manoeuvre_dataset(spec)
    assert meta["tyre"]["residuals"] == "thesis"
    spec["tyre"] = {"residuals": "dtm97"}
    with pytest.raises(ConfigError, match="residuals"):
        make_manoeuvre_dataset(spec)


def test_manoeuvre_labels_use_eq_3_22_unless_resultant_is_asked_for():
    spec = copy.deepcopy(SPEC)
    spec["manoeuvres"] = spec["manoeuvres"][1:2]
    spec["manoeuvres"][0]["duration"] = 1.5
    for utilisation in ("lateral", "resultant"):
        spec["tyre"] = {"utilisation": utilisation}
        frame, meta = make_manoeuvre_dataset({**spec, "noise": {}, "bias": {}, "sensor_bias": {}})
        assert meta["tyre"]["utilisation"] == utilisation
        driven = frame[frame["Fx"].abs() > 50]
        assert len(driven) > 10  # the drive force of the front wheels
        force = driven["Fy"].abs() if utilisation == "lateral" else np.hypot(driven["Fx"], driven["Fy"])
        np.testing.assert_allclose(driven["mu_u"].abs(), force / (driven["mu"] * driven["Fz"]), rtol=1e-12)
