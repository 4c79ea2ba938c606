"""The utilised friction mu_u: Eq. 3.22 ``Fy / (mu Fz)`` by default, the planar resultant on request."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.errors import ConfigError, DataError
from ga_nas.tyres import BrushTyre, MagicFormula

ALPHA = np.array([0.01, 0.03, -0.05, 0.1, 0.2])
KAPPA = np.array([0.02, -0.04, 0.05, 0.1, -0.02])


def _tyres(utilisation=None):
    kw = {} if utilisation is None else {"utilisation": utilisation}
    return [
        MagicFormula.from_tir("builtin:tvd3", scale_lmux=True, **kw),
        BrushTyre.from_stiffness(cornering_stiffness=60000, half_length=0.07, Fz_nominal=4000,
                                 carcass_stiffness_x=2e5, **kw),
    ]


@pytest.mark.parametrize("index", [0, 1])
def test_default_mu_u_is_eq_3_22_in_combined_slip(index):
    tyre = _tyres()[index]
    assert tyre.utilisation == "lateral"
    out = tyre.evaluate(ALPHA, 4000.0, kappa=KAPPA, friction=0.8)
    assert np.all(np.abs(out["Fx"]) > 50)  # combined slip indeed
    np.testing.assert_array_equal(out["mu_u"], out["Fy"] / (out["mu"] * out["Fz"]))


@pytest.mark.parametrize("index", [0, 1])
def test_resultant_mu_u_is_the_planar_resultant(index):
    tyre = _tyres("resultant")[index]
    out = tyre.evaluate(ALPHA, 4000.0, kappa=KAPPA, friction=0.8)
    expected = np.sign(out["Fy"]) * np.hypot(out["Fx"], out["Fy"]) / (out["mu"] * out["Fz"])
    np.testing.assert_allclose(out["mu_u"], expected, rtol=1e-15)
    lateral = _tyres()[index].evaluate(ALPHA, 4000.0, kappa=KAPPA, friction=0.8)
    assert np.all(np.abs(out["mu_u"]) > np.abs(lateral["mu_u"]))
    assert tyre.describe()["utilisation"] == "resultant"


def test_the_issues_brush_example():
    """Brush, kappa 0.02, alpha 0.01, mu 0.8: the resultant and the lateral definition differ."""
    kw = {"cornering_stiffness": 60000, "half_length": 0.07, "Fz_nominal": 4000}
    lat = BrushTyre.from_stiffness(**kw).evaluate(0.01, 4000.0, kappa=0.02, friction=0.8)
    res = BrushTyre.from_stiffness(**kw, utilisation="resultant").evaluate(0.01, 4000.0, kappa=0.02, friction=0.8)
    assert abs(res["mu_u"]) > 2 * abs(lat["mu_u"])
    assert lat["mu_u"] == pytest.approx(lat["Fy"] / (0.8 * 4000.0))


def test_a_bad_utilisation_is_refused():
    with pytest.raises(DataError, match="utilisation must be one of lateral, resultant; got 'planar'"):
        MagicFormula.from_tir("builtin:tvd3", utilisation="planar")
    with pytest.raises(ConfigError, match="utilisation"):
        BrushTyre(c_p=1e6, Q=0.001, utilisation="planar")
