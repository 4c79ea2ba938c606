"""The TyreModel contract, checked for every tyre model (brush, MF 6.1, MF 5.2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ga_nas.columns import TYRE_COLUMNS
from ga_nas.errors import DataError
from ga_nas.tyres import STIFFNESS_KEYS, BrushTyre, MagicFormula, TyreModel

MODELS = {
    "brush": lambda: BrushTyre.from_stiffness(cornering_stiffness=55_000.0, half_length=0.065, Fz_nominal=4000.0),
    "brush_camber_compliant": lambda: BrushTyre(
        c_p=6e6, Q=1.1e-3, camber_force_ratio=0.1, camber_moment_ratio=-0.2,
        carcass_stiffness_x=3e5, carcass_stiffness_y=1.2e5, carcass_eps_x=0.5, carcass_eps_y=0.5, fx_offset=0.01,
    ),
    "mf61_tvd3": lambda: MagicFormula.from_tir("builtin:tvd3"),
    "mf52_pac2002": lambda: MagicFormula.from_tir("builtin:pac2002_185_80R14"),
}


@pytest.fixture(params=sorted(MODELS), scope="module")
def model(request) -> TyreModel:
    return MODELS[request.param]()


def test_is_a_tyre_model_with_a_name_and_a_json_description(model):
    assert isinstance(model, TyreModel)
    assert model.name in {"brush", "magic_formula"}
    d = json.loads(json.dumps(model.describe()))
    assert d["kind"] == model.name


def test_evaluate_broadcasts_and_returns_the_tyre_columns(model):
    alpha = np.linspace(-0.2, 0.2, 5).reshape(5, 1, 1)
    Fz = np.array([2000.0, 5000.0]).reshape(1, 2, 1)
    friction = np.array([0.4, 1.0, 1.1])
    out = model.evaluate(alpha, Fz, gamma=0.02, kappa=0.0, friction=friction)
    assert tuple(out) == TYRE_COLUMNS
    for key, value in out.items():
        assert isinstance(value, np.ndarray) and value.shape == (5, 2, 3) and value.dtype == np.float64, key
        assert np.all(np.isfinite(value)), key
        assert value.flags.writeable, key  # callers may write into the columns
    # evaluating element by element gives the same numbers (no cross-talk in the vectorisation)
    single = model.evaluate(float(alpha[1, 0, 0]), float(Fz[0, 1, 0]), gamma=0.02, friction=float(friction[2]))
    for key in TYRE_COLUMNS:
        assert single[key] == pytest.approx(out[key][1, 1, 2], rel=1e-13, abs=1e-12), key
    np.testing.assert_array_equal(out["friction"][0, 0], friction)
    np.testing.assert_allclose(out["mu_u"], out["Fy"] /  # Eq. 3.22 (lateral, the default)
         (out["mu"] * out["Fz"]))


def test_iso_w_signs(model):
    out = model.evaluate(np.array([0.04, 0.08]), 4000.0)
    assert np.all(out["Fy"] < 0) and np.all(out["Mz"] > 0) and np.all(out["trail"] > 0)
    assert np.all(model.evaluate(0.0, 4000.0, kappa=0.1)["Fx"] > 0)
    assert np.all(model.evaluate(0.0, 4000.0, kappa=-0.1)["Fx"] < 0)


def test_stiffnesses_and_contact_length(model):
    Fz = np.array([2000.0, 4000.0, 6000.0])
    s = model.stiffnesses(Fz, friction=0.8)
    assert tuple(s) == STIFFNESS_KEYS
    assert all(np.shape(v) == (3,) for v in s.values())
    assert np.all(s["C_Falpha"] < 0) and np.all(s["C_Malpha"] > 0)
    assert np.all(np.diff(np.abs(s["C_Falpha"])) > 0)
    a = model.contact_half_length(Fz)
    assert a.shape == (3,) and np.all(a > 0) and np.all(np.diff(a) > 0)
    assert np.all(a < 0.2)


@pytest.mark.parametrize(
    "kwargs, name",
    [({"Fz": -1.0}, "Fz"), ({"Fz": 0.0}, "Fz"), ({"alpha": np.inf}, "alpha"), ({"gamma": np.nan}, "gamma"),
     ({"kappa": np.nan}, "kappa"), ({"friction": 0.0}, "friction")],
)
def test_bad_input_is_a_data_error_naming_the_argument(model, kwargs, name):
    args = {"alpha": 0.05, "Fz": 4000.0, **kwargs}
    with pytest.raises(DataError, match=f"'{name}'"):
        model.evaluate(args.pop("alpha"), args.pop("Fz"), **args)
    if name == "Fz":
        with pytest.raises(DataError, match="'Fz'"):
            model.stiffnesses(kwargs["Fz"])
        with pytest.raises(DataError, match="'Fz'"):
            model.contact_half_length(kwargs["Fz"])
