"""The Magic Formula's residual side force and moment: MFeval's (scaled by friction) against the
thesis's (Pasterkamp Sec. 3.3.3: independent of friction within the potential mu Fz)."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.errors import DataError
from ga_nas.tyres import MagicFormula

FRICTION = np.array([1.2, 1.0, 0.8, 0.6, 0.4, 0.3, 0.2, 0.1, 0.05, 0.03])


@pytest.mark.parametrize("tir", ["builtin:tvd3", "builtin:pac2002_185_80R14"])
@pytest.mark.parametrize("Fz", [2500.0, 4000.0, 6000.0])
def test_thesis_residuals_do_not_depend_on_friction_at_zero_slip(tir: str, Fz: float) -> None:
    tyre = MagicFormula.from_tir(tir, residuals="thesis")
    out = tyre.evaluate(0.0, Fz, friction=FRICTION)
    ref = tyre.evaluate(0.0, Fz, friction=1.0)
    within = out["mu"] * Fz > np.abs(ref["Fy"])
    assert within.sum() >= 8  # the test covers most levels
    np.testing.assert_allclose(out["Fy"][within], ref["Fy"], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out["Mz"][within], ref["Mz"], rtol=1e-12, atol=1e-9)
    # and the residuals are those of the file at friction 1, i.e. of the MFeval model there
    mfeval = MagicFormula.from_tir(tir).evaluate(0.0, Fz, friction=1.0)
    np.testing.assert_allclose(ref["Fy"], mfeval["Fy"], rtol=1e-12)
    np.testing.assert_allclose(ref["Mz"], mfeval["Mz"], rtol=1e-12, atol=1e-12)


def test_mfeval_residuals_do_depend_on_friction() -> None:
    """The issue's figures: TVD3, 4 kN, alpha = 0 (the effect the thesis option removes)."""
    out = MagicFormula.from_tir("builtin:tvd3").evaluate(0.0, 4000.0, friction=[1.0, 0.6, 0.3])
    np.testing.assert_allclose(out["Fy"], [69.9, 80.5, 88.3], atol=0.05)
    np.testing.assert_allclose(out["Mz"], [0.20, -0.95, -1.81], atol=0.006)


def test_thesis_residuals_shrink_with_the_friction_potential() -> None:
    """Beyond the potential the residual force is mu Fz (and the moment shrinks alike), to 0."""
    tyre = MagicFormula.from_tir("builtin:tvd3", residuals="thesis")
    ref = tyre.evaluate(0.0, 4000.0)
    friction = np.array([0.015, 0.01, 0.001, 1e-6])
    out = tyre.evaluate(0.0, 4000.0, friction=friction)
    potential = out["mu"] * 4000.0
    assert np.all(potential < abs(ref["Fy"]))
    np.testing.assert_allclose(np.abs(out["Fy"]), potential, rtol=1e-9)
    np.testing.assert_allclose(out["Mz"], ref["Mz"] * potential / abs(ref["Fy"]), rtol=1e-9)
    assert abs(out["Fy"][-1]) < 0.01  # mu Fz = 0.0035 N


def test_thesis_residuals_leave_the_slip_response_of_friction_one_alone() -> None:
    """At friction 1 the two options are the same model; away from it only the offsets differ."""
    alpha = np.linspace(-0.2, 0.2, 41)
    kappa = np.linspace(-0.1, 0.1, 41)
    a = MagicFormula.from_tir("builtin:tvd3").evaluate(alpha, 4000.0, kappa=kappa, gamma=0.02)
    b = MagicFormula.from_tir("builtin:tvd3", residuals="thesis").evaluate(alpha, 4000.0, kappa=kappa, gamma=0.02)
    for key in ("Fx", "Fy", "Mz", "mu"):
        np.testing.assert_allclose(b[key], a[key], rtol=1e-12, atol=1e-9)
    a = MagicFormula.from_tir("builtin:tvd3").evaluate(alpha, 4000.0, friction=0.5)
    b = MagicFormula.from_tir("builtin:tvd3", residuals="thesis").evaluate(alpha, 4000.0, friction=0.5)
    np.testing.assert_allclose(b["Fx"], a["Fx"])
    np.testing.assert_allclose(b["mu"], a["mu"])
    assert 5.0 < np.max(np.abs(b["Fy"] - a["Fy"])) < 40.0  # about the MFeval SVy change, 0.5 x 26 N


def test_residuals_option_is_checked_and_described() -> None:
    with pytest.raises(DataError, match="residuals must be one of mfeval, thesis; got 'dtm'"):
        MagicFormula.from_tir("builtin:tvd3", residuals="dtm")
    assert MagicFormula.from_tir("builtin:tvd3").describe()["residuals"] == "mfeval"
    assert MagicFormula.from_tir("builtin:tvd3", residuals="thesis").describe()["residuals"] == "thesis"
