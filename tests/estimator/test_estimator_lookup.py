"""The look-up table estimator (Sec. 4.2): the similarity method is exact for the brush model,
camber, save/load as data, batch == stream."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from estimator_helpers import sweeps

from ga_nas.errors import ConfigError, ModelFileError, OutputExistsError
from ga_nas.estimator import FilterSettings, LookupSettings, LookupTableEstimator
from ga_nas.tyres import BrushTyre

SMALL = dict(n_random=60_000, grid_alpha=81, grid_friction=31, n_fy=81, n_mz=81)


def brush(**camber) -> BrushTyre:
    return BrushTyre.from_stiffness(cornering_stiffness=60_000.0, half_length=0.07, Fz_nominal=4000.0, **camber)


@pytest.fixture(scope="module")
def brush_table() -> LookupTableEstimator:
    return LookupTableEstimator.build(brush(), LookupSettings(friction_min=0.2, **SMALL))


def partial_sliding(frame: pd.DataFrame) -> np.ndarray:
    u = np.abs(frame["mu_u"].to_numpy())
    return (u > 0.3) & (u < 0.95)


def test_similarity_method_is_exact_for_the_brush_model(brush_table):
    assert brush_table.Fz0 == 4000.0  # the default for a model without FNOMIN
    data = sweeps(model=brush(), frictions=(0.4, 0.9), alpha_max=0.2, n=101)
    out = brush_table.predict(data)
    sliding = partial_sliding(data)
    err_alpha = np.abs(out["alpha_hat"] - data["alpha"]).to_numpy()
    err_mu = np.abs(out["mu_hat"] - data["mu"]).to_numpy()
    at = {Fz: (data["Fz"] == Fz).to_numpy() for Fz in (2000.0, 4000.0, 6000.0)}
    nominal = sliding & at[4000.0]
    assert err_alpha[nominal].mean() < 1e-3 and err_mu[nominal].mean() < 0.01  # the table's resolution
    # other loads are brought onto the nominal one without loss: the same alpha and friction give
    # the same estimates at 2 and 6 kN as at 4 kN (the sweeps run through the same slip angles)
    for Fz in (2000.0, 6000.0):
        for column in ("alpha_hat", "mu_hat", "mu_u_hat"):
            np.testing.assert_allclose(out[column].to_numpy()[at[Fz]], out[column].to_numpy()[at[4000.0]],
                                       rtol=1e-9, atol=1e-12)
    assert out.loc[sliding, "reliable"].all()


def test_camber_shifts_are_undone():
    # the brush model's camber shifts the Fy curve by C_Fgamma/C_Falpha gamma and the moment by
    # C_Mgamma/C_Malpha gamma (different); the table, built at zero camber, must undo both
    tyre = brush(camber_force_ratio=0.07, camber_moment_ratio=-0.12)
    alpha = np.linspace(-0.12, 0.12, 121)
    gamma = np.full_like(alpha, 0.05)
    data = pd.concat([pd.DataFrame(tyre.evaluate(alpha, Fz, gamma=gamma, friction=0.6)) for Fz in (3000.0, 5000.0)],
                     ignore_index=True)
    zero = pd.concat([pd.DataFrame(tyre.evaluate(alpha, Fz, friction=0.6)) for Fz in (3000.0, 5000.0)],
                     ignore_index=True)
    with_camber = LookupTableEstimator.build(tyre, LookupSettings(camber=True, friction_min=0.2, **SMALL))
    without = LookupTableEstimator.build(tyre, LookupSettings(camber=False, friction_min=0.2, **SMALL))
    assert with_camber.inputs == ("Fy", "Mz", "Fz", "gamma")
    rows = partial_sliding(data)

    def errors(est, frame):
        out = est.predict(frame)
        return (np.abs(out["alpha_hat"] - frame["alpha"]).to_numpy()[rows].mean(),
                np.abs(out["mu_hat"] - frame["mu"]).to_numpy()[rows].mean())

    reference = errors(with_camber, zero)  # no camber at all
    corrected = errors(with_camber, data)
    ignored = errors(without, data)
    assert ignored[0] > 0.5 * 0.07 * 0.05  # ignoring camber misses the shift
    # the shifts are undone to within the curvature of Mz over the difference of the shifts
    assert corrected[0] < 0.3 * ignored[0]
    assert corrected[0] < reference[0] + 5e-4
    assert corrected[1] < 0.5 * ignored[1]


def test_save_and_load_give_the_same_estimates(tmp_path, brush_table):
    path = brush_table.save(tmp_path / "table.npz")
    loaded = LookupTableEstimator.load(path)
    data = sweeps(model=brush(), frictions=(0.5,), n=31)
    pd.testing.assert_frame_equal(loaded.predict(data), brush_table.predict(data))
    assert loaded.header == json.loads(json.dumps(brush_table.header))
    with pytest.raises(OutputExistsError):
        brush_table.save(path)
    brush_table.save(path, overwrite=True)
    with pytest.raises(ConfigError, match=".npz"):
        brush_table.save(tmp_path / "table.pkl")


def _rewrite(path, **changes):
    with np.load(path) as npz:
        data = {k: npz[k] for k in npz.files}
    data.update(changes)
    for k, v in list(data.items()):
        if v is None:
            del data[k]
    np.savez(path, **data)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"header": None}, "missing entry 'header'"),
        ({"table_mu": None}, "missing entry table_mu"),
        ({"header": np.frombuffer(b'{"format": "other/9"}', np.uint8)}, "header.format is 'other/9'"),
        ({"table_alpha": np.zeros((3, 3))}, "table_alpha has shape"),
        ({"fy_axis": np.array([0.0, 1.0, 5.0])}, "evenly spaced"),
        ({"load_C_Falpha": np.array([1.0])}, "load_C_Falpha must be a finite vector"),
        ({"table_mu": np.array([[object()]], dtype=object)}, "not a readable .npz"),
    ],
)
def test_broken_table_files_are_refused(tmp_path, brush_table, change, message):
    path = brush_table.save(tmp_path / "t.npz")
    if any(isinstance(v, np.ndarray) and v.dtype == object for v in change.values()):
        np.savez(path, **change)  # an object array can only be unpickled
    else:
        _rewrite(path, **change)
    with pytest.raises(ModelFileError, match=message) as info:
        LookupTableEstimator.load(path)
    assert "t.npz" in str(info.value)
    with pytest.raises(ModelFileError, match="no such look-up table"):
        LookupTableEstimator.load(tmp_path / "absent.npz")


def test_outside_the_table_is_unreliable_but_finite(brush_table):
    frame = pd.DataFrame({"Fy": [-1e6, 0.0, -2000.0], "Mz": [0.0, 1e4, 20.0], "Fz": [4000.0, 4000.0, 50_000.0]})
    out = brush_table.predict(frame)
    assert not out["reliable"].any()
    assert np.all(np.isfinite(out[["alpha_hat", "mu_u_hat", "mu_hat"]].to_numpy()))


def test_stream_reproduces_the_batch(brush_table):
    data = sweeps(model=brush(), frictions=(0.4, 0.9), n=41)
    cfg = FilterSettings(length=8)
    batch = brush_table.predict(data, filter=cfg, series=())
    stream = brush_table.stream(filter=cfg)
    for i, sample in enumerate(data.to_dict("records")):
        got = stream.update(sample)
        assert tuple(got) == tuple(batch.iloc[i][["alpha_hat", "mu_u_hat", "mu_hat", "reliable", "mu_filtered", "accepted"]])


def test_build_needs_a_tyre():
    with pytest.raises(ConfigError, match="not a tyre model"):
        LookupTableEstimator.build(42)
    with pytest.raises(ValueError, match="load_range"):
        LookupSettings(load_range=(1.5, 2.0))
