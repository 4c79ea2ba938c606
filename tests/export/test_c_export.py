"""The estimator as C: every network shape the encoding allows, compiled with cc (C99, every
warning an error) and run sample by sample against ``FrictionEstimator.stream()``."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from c_helpers import model_folder, random_network, tyre_signals

from ga_nas.estimator import FilterSettings, ReliabilitySettings
from ga_nas.export.c import COptions, build_c, check_generated, describe_estimator, generate, load_model
from ga_nas.export.c.precision import PRECISIONS

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler (cc)")

# (inputs, outputs, hidden, hidden activations, output activation, scaling, utilisation)
SHAPES = {
    "1 tanh, alpha+mu_u": (("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (5,), ("tanh",), "linear", "minmax", "lateral"),
    "2 layers logistic/tanh, alpha+mu": (("Fy", "Mz", "Fz"), ("alpha", "mu"), (4, 3), ("logistic", "tanh"),
                                         "logistic", "minmax", "lateral"),
    "derived inputs, linear, 3 outputs": (("Fy_Fz", "Mz_Fz", "Fz"), ("alpha", "mu_u", "mu"), (6,), ("linear",),
                                          "tanh", "minmax", "lateral"),
    "no hidden layer": (("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (), (), "linear", "minmax", "lateral"),
    "resultant, 2 layers tanh/logistic": (("Fx", "Fy", "Mz", "Fz"), ("alpha", "mu_u"), (3, 2), ("tanh", "logistic"),
                                          "linear", "minmax", "resultant"),
    "mu_u first, one input": (("Mz_Fz",), ("mu_u", "alpha"), (3,), ("logistic",), "tanh", "minmax", "lateral"),
    "standard scaling": (("Fy_Fz", "Mz", "Fz"), ("alpha", "mu"), (4,), ("tanh",), "linear", "standard", "lateral"),
}
FIXED_SHAPES = [k for k, v in SHAPES.items() if v[5] == "minmax"]


@pytest.fixture(scope="module")
def signals():
    return tyre_signals(n_series=4, n=300, seed=3)


def _check(tmp_path, signals, shape, precision, filter=FilterSettings(length=8, threshold=0.2), seed=0):  # noqa: B008
    inputs, outputs, hidden, acts, out_act, scaling, utilisation = SHAPES[shape]
    net = random_network(signals, inputs, outputs, hidden, acts, out_act, scaling=scaling, seed=seed)
    folder = model_folder(tmp_path / "model", net, utilisation=utilisation)
    loaded = load_model(folder)
    plan = describe_estimator(loaded.estimator, filter, digests=loaded.digests)
    generated = generate(plan, PRECISIONS[precision], "est", version="test")
    return check_generated(generated, plan, loaded.estimator, "signals", filter=filter, frame=signals), generated


@pytest.mark.parametrize("shape", list(SHAPES))
def test_double_equals_the_stream_to_1e_12_with_the_same_flags(tmp_path, signals, shape):
    report, _ = _check(tmp_path, signals, shape, "double")
    assert report.rows == 1200 and report.series == 4
    assert max(report.max_abs.values()) <= 1e-12, report.max_abs
    assert report.flag_mismatches == {"reliable": 0, "accepted": 0}
    assert report.passed


@pytest.mark.parametrize("shape", list(SHAPES))
def test_float_is_within_1e_5_relative_and_differs_in_flags_only_at_thresholds(tmp_path, signals, shape):
    report, _ = _check(tmp_path, signals, shape, "float")
    assert max(report.net_max_rel.values()) <= 1e-5, report.net_max_rel
    assert report.flags_at_threshold == report.flag_mismatches
    assert max(report.net_max_rel.values()) > 1e-9  # it computed in single precision
    assert report.passed


@pytest.mark.parametrize("precision", ["q15", "q31"])
@pytest.mark.parametrize("shape", FIXED_SHAPES)
def test_fixed_point_stays_within_its_stated_bounds(tmp_path, signals, shape, precision):
    report, generated = _check(tmp_path, signals, shape, precision)
    assert report.rows_outside_range == 0
    assert all(report.net_max_abs[k] <= report.net_bounds[k] for k in report.net_bounds), (report.net_max_abs,
                                                                                          report.net_bounds)
    assert generated.fixed[0].output_bounds == tuple(report.net_bounds.values())
    if precision == "q31":  # far finer than q15
        assert max(report.net_max_rel.values()) < 1e-4
    assert "#include <stdint.h>" in generated.header


def test_the_reliability_settings_and_no_filter_are_baked_in(tmp_path, signals):
    net = random_network(signals, ("Fy", "Mz", "Fz"), ("alpha", "mu_u"), seed=4)
    folder = model_folder(tmp_path / "model", net)
    strict = ReliabilitySettings(min_abs_mu_u=0.2, min_force_ratio=0.05, min_load=1000.0, initial_mu=0.6)
    export = build_c(folder, COptions(filter=None, reliability=strict))
    header = export.generated.header
    for text in ("reliability.min_abs_mu_u = 0.2", "reliability.min_load = 1000.0", "reliability.initial_mu = 0.6",
                 "filter = none", "abs_mu_u >= 0.2"):
        assert text in header
    assert "FILTER_LENGTH" not in header  # no buffer in the state
    report = check_generated(export.generated, export.plan, export.estimator, "signals", filter=None, frame=signals)
    assert report.passed and report.flag_mismatches == {"reliable": 0, "accepted": 0}
    assert 0 < sum(report.max_abs.values()) < 1e-12 or max(report.max_abs.values()) == 0.0


def test_the_check_reports_a_difference_it_is_shown(tmp_path, signals):
    """The comparison can fail: a generated file edited to a different threshold is caught."""
    report, generated = _check(tmp_path, signals, "1 tanh, alpha+mu_u", "double")
    assert report.passed
    edited = generated.source.replace("(abs_mu_u >= 0.05)", "(abs_mu_u >= 0.5)")
    assert edited != generated.source
    from dataclasses import replace

    net = random_network(signals, *SHAPES["1 tanh, alpha+mu_u"][:5], seed=0)
    loaded = load_model(model_folder(tmp_path / "again", net))
    filter = FilterSettings(length=8, threshold=0.2)
    plan = describe_estimator(loaded.estimator, filter)
    bad = check_generated(replace(generated, source=edited), plan, loaded.estimator, "signals", filter=filter,
                          frame=signals)
    assert bad.flag_mismatches["reliable"] > 0 and not bad.passed
    assert np.isfinite(bad.max_abs["mu_hat"])


def test_a_plan_of_two_networks_in_series_compiles_and_gives_their_composition(tmp_path):
    """The chained estimator of issue 19 is a plan with two networks: the first estimates Fy and Fz
    from suspension-like signals, the second reads Fy_Fz of those estimates (a ratio of network
    outputs) and Fz. The generated C equals the composition of the numpy forwards."""
    from dataclasses import replace

    from ga_nas.estimator import LeanMLP
    from ga_nas.export.c.compile import DRIVER_FIELDS, compile_c, driver_source
    from ga_nas.export.c.plan import Ratio, Signal, network_plan

    rng = np.random.default_rng(1)
    frame = tyre_signals(n_series=1, n=400, seed=9).assign(
        link_force=lambda f: f["Fy"] * 0.3 + rng.normal(0, 50, len(f)), wishbone=lambda f: f["Fz"] * 1e-5)
    first = random_network(frame, ("link_force", "wishbone"), ("Fy", "Fz"), (5,), ("tanh",), seed=1)
    second = random_network(frame, ("Fy_Fz", "Fz"), ("alpha", "mu_u"), (4,), ("logistic",), seed=2)
    loaded = load_model(model_folder(tmp_path / "second", second))
    single = describe_estimator(loaded.estimator, FilterSettings())
    plan = replace(
        single,
        signals=(Signal("link_force", "N", ""), Signal("wishbone", "rad", "")),
        values=(network_plan(LeanMLP.from_network(first), first, name="suspension"), Ratio("Fy_Fz", "Fy", "Fz"),
                network_plan(LeanMLP.from_network(second), second, name="tyre")),
    )
    generated = generate(plan, PRECISIONS["double"], "chain", version="test")
    for name, data in generated.files.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "driver.c").write_text(driver_source("chain"))
    compile_c([tmp_path / "chain.c", tmp_path / "driver.c"], tmp_path / "driver")
    x = frame[["link_force", "wishbone"]].to_numpy()
    np.column_stack([np.r_[1.0, np.zeros(len(x) - 1)], x]).astype("<f8").tofile(tmp_path / "in.bin")
    import subprocess

    subprocess.run([str(tmp_path / "driver"), str(tmp_path / "in.bin"), str(tmp_path / "out.bin")], check=True)
    out = np.fromfile(tmp_path / "out.bin", dtype="<f8").reshape(len(x), -1)
    forces = LeanMLP.from_network(first).forward(x)
    tyre = LeanMLP.from_network(second).forward(np.column_stack([forces[:, 0] / forces[:, 1], forces[:, 1]]))
    ok = forces[:, 1] > 0  # where the estimated load is not above 0 the step refuses the sample
    assert ok.mean() > 0.5 and np.all(out[~ok, 0] == 2) and np.all(out[ok, 0] == 0)
    net = out[:, len(DRIVER_FIELDS):]
    np.testing.assert_allclose(net[ok], np.column_stack([forces, tyre])[ok], rtol=0, atol=1e-12)
