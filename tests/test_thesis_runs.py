"""The thesis's vehicle experiment (Sec. 5.4.5): the run configs name the car's six signals and the three
outputs with the thesis's settings, and a cut-down run -> export -> evaluation draws the time-series
figures of Figs. 5.19-5.22, one per test manoeuvre."""

from __future__ import annotations

import json

import pytest
import yaml
from testpaths import REPO_ROOT

from ga_nas.config import load_config
from ga_nas.config.run import RunConfig

SIX = ["steer_wheel", "wishbone", "wishbone_other", "kingpin_Fx", "kingpin_Fy", "link_force"]
THESIS_TEST_SET = {"slalom_high", "slalom_low", "sweep_low", "lane_changes_high_low"}


@pytest.mark.parametrize(("name", "maxima"), [("thesis_run1", (16, 8)), ("thesis_run2", (32, 8))])
def test_thesis_configs_name_the_six_car_signals_and_three_outputs(name, maxima, monkeypatch):
    monkeypatch.chdir(REPO_ROOT)
    cfg = load_config(REPO_ROOT / "configs" / f"{name}.yaml", RunConfig)
    assert list(cfg.data.inputs) == SIX
    assert list(cfg.data.outputs) == ["alpha", "mu_u", "mu"]
    assert cfg.encoding.select_inputs
    assert (cfg.encoding.hidden1.max, cfg.encoding.hidden2.max) == maxima
    assert (cfg.ga.population, cfg.ga.generations) == (20, 20)
    assert (cfg.fitness.INI, cfg.fitness.HNI1, cfg.fitness.HNI2) == (0.0, 0.05, 0.1)
    if name == "thesis_run2":
        assert list(cfg.encoding.activations.hidden) == ["tanh"]
        assert list(cfg.encoding.activations.output) == ["linear"]
    spec = cfg.data.generate
    assert spec.suspension and spec.tyre.residuals == "thesis" and spec.tyre.utilisation == "lateral"
    assert cfg.training.restarts == 1 and cfg.fitness.cache
    assert {m.name for m in spec.manoeuvres if m.split == "test"} == THESIS_TEST_SET
    levels = set()
    for m in spec.manoeuvres:
        f = m.friction
        levels |= {f.mu} if f.kind == "uniform" else set(f.mu)
    assert levels == {0.4, 0.8}  # two surfaces (Sec. 5.4.5)


def test_the_series_tyre_config_is_run_2_on_the_tyre_signals(monkeypatch):
    """configs/thesis_series_tyre.yaml (the tyre network of the series, issue 19 point 3) differs from
    thesis_run2.yaml only in its name and candidate inputs, all of them computed from the four
    signals the suspension network of Sec. 5.4.2 gives."""
    from ga_nas.columns import base_columns

    monkeypatch.chdir(REPO_ROOT)
    run2 = load_config(REPO_ROOT / "configs" / "thesis_run2.yaml", RunConfig).model_dump()
    tyre = load_config(REPO_ROOT / "configs" / "thesis_series_tyre.yaml", RunConfig).model_dump()
    inputs = tyre["data"].pop("inputs")
    assert inputs == ["Fy", "Mz", "Fz", "Fx", "Fy_Fz", "Mz_Fz"]
    assert set(base_columns(inputs)) == {"Fx", "Fy", "Fz", "Mz"}
    assert run2["data"].pop("inputs") == SIX
    assert (tyre.pop("name"), run2.pop("name")) == ("thesis-series-tyre", "thesis-run2")
    assert tyre == run2


SMALL_SPEC = {
    "kind": "manoeuvres",
    "name": "thesis_small",
    "seed": 3,
    "rate": 50,
    "wheels": ["FR"],
    "suspension": True,
    "tyre": {"residuals": "thesis"},
    "manoeuvres": [
        {"name": "slalom_high", "kind": "slalom", "split": "test", "speed": 20, "friction": 0.8,
         "amplitude": 0.035, "frequency": 0.5, "lead_in": 0.5, "duration": 4},
        {"name": "slalom_low", "kind": "slalom", "split": "test", "speed": 20, "friction": 0.4,
         "amplitude": 0.035, "frequency": 0.5, "lead_in": 0.5, "duration": 4},
        {"name": "slalom_high_train", "kind": "slalom", "speed": 20, "friction": 0.8,
         "amplitude": 0.045, "frequency": 0.4, "lead_in": 0.5, "duration": 4},
        {"name": "slalom_low_train", "kind": "slalom", "speed": 20, "friction": 0.4,
         "amplitude": 0.03, "frequency": 0.6, "lead_in": 0.5, "duration": 4},
    ],
    "validation": {"fraction": 0.25, "block": 1.0},
    "noise": {"wishbone": {"std": 0.0005}, "link_force": {"std": 10}},
    "output": {"path": "datasets/thesis_small.parquet"},
}


def test_a_small_thesis_run_and_its_evaluation_draw_the_time_series(tmp_path, monkeypatch, cli):
    monkeypatch.chdir(tmp_path)
    doc = yaml.safe_load((REPO_ROOT / "configs" / "thesis_run2.yaml").read_text())
    del doc["data"]["generate"]
    doc["data"]["path"] = "datasets/thesis_small.parquet"  # made first: one simulation, not two
    doc["data"]["every"] = 2
    doc["ga"].update(population=4, generations=1)
    doc["training"].update(epochs=15, restarts=1)
    doc["runner"].update(backend="inline", workers=1)
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(doc))
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(SMALL_SPEC))
    for args in (
        ("dataset", "make", "spec.yaml"),
        ("run", "run.yaml", "--run-dir", "runs/small", "-q"),
        ("export", "runs/small", "--out", "runs/small/export", "--format", "safetensors"),
    ):
        code, _, err = cli(*args)
        assert code == 0, (args, err)
    code, out, err = cli("evaluate", "runs/small/export", "datasets/thesis_small.parquet", "--out", "evaluation",
                         "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["estimator"]["inputs"] and set(report["estimator"]["inputs"]) <= set(SIX)
    assert report["estimator"]["gives"] == ["alpha", "mu_u", "mu"]
    figures = sorted(p.name for p in (tmp_path / "evaluation").glob("timeseries_*.png"))
    assert figures == ["timeseries_slalom_high.png", "timeseries_slalom_low.png"]
    for name in figures:
        assert (tmp_path / "evaluation" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    _the_winner_runs_on_the_six_signals_alone(cli, tmp_path, report)
    _the_comparison_scripts_read_the_run(tmp_path, report)
    # a second evaluation into the same folder is refused (the figures too), and writes nothing
    for name in ("accuracy.csv", "accuracy.png", "metrics.csv"):
        (tmp_path / "evaluation" / name).unlink()
    before = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "evaluation").iterdir()}
    code, _, err = cli("evaluate", "runs/small/export", "datasets/thesis_small.parquet", "--out", "evaluation")
    assert code == 2 and "timeseries_slalom_high.png" in err and "already exist" in err
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "evaluation").iterdir()} == before


def _the_winner_runs_on_the_six_signals_alone(cli, tmp_path, report):
    """Issue 19: the car's data -- the six suspension signals and the labels, no tyre force --
    is enough for the exported winner (it gives mu: its reliability reads its own estimates)."""
    import numpy as np
    import pandas as pd

    frame = pd.read_parquet(tmp_path / "datasets" / "thesis_small.parquet")
    labels = [c for c in ("t", "manoeuvre", "wheel", "split", "alpha", "mu_u", "mu") if c in frame.columns]
    frame[[*SIX, *labels]].to_parquet(tmp_path / "car.parquet", index=False)
    code, out, err = cli("evaluate", "runs/small/export", "car.parquet", "--json", "--series", "manoeuvre,wheel")
    assert code == 0, err
    car = json.loads(out)
    # the same rows, the same estimates: the measured forces never entered
    assert car["rows"] == report["rows"] and car["reliable"] == report["reliable"]
    for key in ("mu_mean", "mu_filtered_mean", "mu_u_mean", "alpha_mean"):
        assert np.isfinite(car["overall"][key]) and car["overall"][key] == report["overall"][key], key
    code, _, err = cli("estimate", "runs/small/export", "car.parquet", "--out", "car_estimates.csv")
    assert code == 0, err
    assert np.isfinite(pd.read_csv(tmp_path / "car_estimates.csv")["mu_filtered"]).all()


def _the_comparison_scripts_read_the_run(tmp_path, report):
    """docs/thesis_comparison's summarise.py reads the run, and series_vs_merged.py's figures per
    manoeuvre (each evaluated on that manoeuvre's rows alone) add up to those of the whole test set
    (the filter and the fallback restart per manoeuvre)."""
    import sys

    import numpy as np

    sys.path.insert(0, str(REPO_ROOT / "docs" / "thesis_comparison"))
    try:
        from series_vs_merged import collect
        from summarise import run_summary
    finally:
        sys.path.pop(0)
    run = run_summary("runs/small")
    assert run["generations"] == 1 and run["last_population"]["members"] == 4
    assert run["winner_inputs"] == report["estimator"]["inputs"]
    out = collect([("small", "runs/small/export", tmp_path / "car.parquet")], tmp_path / "cmp", "20,0.3")
    figures = out["models"]["small"]
    assert set(figures["manoeuvres"]) == {"slalom_high", "slalom_low"}
    rows = [m["rows"] for m in figures["manoeuvres"].values()]
    assert sum(rows) == figures["overall"]["rows"] == report["rows"]
    for q in ("alpha", "mu_u", "mu", "mu_filtered"):
        parts = [m[q] for m in figures["manoeuvres"].values()]
        assert np.isclose(np.average(parts, weights=rows), figures["overall"][q], rtol=1e-12, atol=0), q
    assert figures["overall"]["mu"] == report["overall"]["mu_mean"]


@pytest.mark.slow
def test_the_suspension_network_meets_the_five_percent_target(tmp_path, monkeypatch, cli):
    """Sec. 5.4.2 / Fig. 5.16: the documented `ga-nas train` command on configs/datasets/suspension_slaloms.yaml;
    the test RMSE of Fy and Fz is below 5 % of their test range."""
    import pandas as pd

    (tmp_path / "configs").symlink_to(REPO_ROOT / "configs")
    monkeypatch.chdir(tmp_path)
    code, _, err = cli("dataset", "make", "configs/datasets/suspension_slaloms.yaml")
    assert code == 0, err
    code, out, err = cli("train", "--data", "datasets/suspension_slaloms.parquet", "--inputs", ",".join(SIX),
                         "--outputs", "Fx,Fy,Fz,Mz", "--hidden", "10", "--activation", "tanh", "--epochs", "300",
                         "--restarts", "3", "--seed", "1", "--threads", "1", "--json")
    assert code == 0, err
    rmse = json.loads(out)["test"]  # test RMSE per output [N, N m]
    frame = pd.read_parquet("datasets/suspension_slaloms.parquet")
    test = frame[frame["split"] == "test"]
    for name in ("Fy", "Fz"):
        assert rmse[name] < 0.05 * (test[name].max() - test[name].min()), (name, rmse[name])
