"""The Magic Formula against MFeval 4.0 (the TVD3 oracle) and sense checks on the PAC2002 file."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.columns import TYRE_COLUMNS
from ga_nas.errors import DataError
from ga_nas.tyres import MagicFormula, TyreModel, TyreRangeWarning
from tests.conftest import ORACLE_DIR, PAC2002_TIR, TVD3_TIR

ORACLE = ORACLE_DIR / "tvd3_205_60R15_fy_mz_pure_lateral.csv"


@pytest.fixture(scope="module")
def tvd3() -> MagicFormula:
    return MagicFormula.from_tir("builtin:tvd3")


@pytest.fixture(scope="module")
def pac2002() -> MagicFormula:
    return MagicFormula.from_tir("builtin:pac2002_185_80R14")


@pytest.fixture(scope="module")
def oracle(tvd3) -> pd.DataFrame:
    """The oracle rows with our values next to MFeval's."""
    df = pd.read_csv(ORACLE, comment="#")
    assert len(df) == 4 * 61 * 7  # 4 loads x 61 slip angles x (5 LMUY + 2 camber) curves
    out = tvd3.evaluate_detailed(
        df["alpha_rad"].to_numpy(),
        df["fz_n"].to_numpy(),
        gamma=df["gamma_rad"].to_numpy(),
        kappa=df["kappa"].to_numpy(),
        friction=df["lmuy"].to_numpy(),  # the file's LMUY is 1, so friction = LMUY
        pressure=df["p_pa"].to_numpy(),
    )
    for ours in ("Fx", "Fy", "Mz", "trail", "mu", "Mzr", "Kya"):
        df[f"our_{ours}"] = out[ours]
    df["our_2a"] = 2 * tvd3.contact_half_length(df["fz_n"].to_numpy())
    return df


def _curve_errors(df: pd.DataFrame, ours: str, theirs: str) -> pd.Series:
    """Largest |error| per curve (Fz, gamma, LMUY), relative to that curve's peak |value|."""
    by_curve = df.groupby(["fz_n", "gamma_rad", "lmuy"])
    return by_curve.apply(lambda c: (c[ours] - c[theirs]).abs().max() / c[theirs].abs().max())


def test_oracle_fy_and_mz_over_the_whole_grid(oracle):
    # Requirement: within 0.5 % (Fy) and 1 % (Mz) of the peak |value| of each curve.
    fy = _curve_errors(oracle, "our_Fy", "fy_n")
    mz = _curve_errors(oracle, "our_Mz", "mz_nm")
    report = (
        f"largest error per curve, relative to the curve's peak: Fy {fy.max():.3e} at {fy.idxmax()}, "
        f"Mz {mz.max():.3e} at {mz.idxmax()}; absolute: Fy "
        f"{(oracle.our_Fy - oracle.fy_n).abs().max():.3e} N, Mz {(oracle.our_Mz - oracle.mz_nm).abs().max():.3e} N m"
    )
    print(report)
    assert fy.max() < 0.005 and mz.max() < 0.01, report
    # What we actually achieve (regression guard): Fy ~1e-9, Mz ~1e-7 of the peak; the Mz residue
    # is MFeval's eps_v / Vc in cos'alpha (1e-6 / 16.7 m/s), which we leave out.
    assert fy.max() < 1e-7 and mz.max() < 1e-6, report


def test_oracle_trail_muy_and_the_other_outputs(oracle):
    errors = {
        "trail [m]": (oracle.our_trail - oracle.trail_m).abs().max(),
        "muy [-]": (oracle.our_mu - oracle.muy).abs().max(),
        "Fx [N]": (oracle.our_Fx - oracle.fx_n).abs().max(),
        "Mzr [N m]": (oracle.our_Mzr - oracle.mzr_nm).abs().max(),
        "Kya rel": ((oracle.our_Kya - oracle.kya_n_per_rad) / oracle.kya_n_per_rad).abs().max(),
        "2a [m]": (oracle.our_2a - oracle.contact_len_2a_m).abs().max(),
    }
    report = ", ".join(f"{k} {v:.3e}" for k, v in errors.items())
    print(report)
    assert errors["trail [m]"] < 1e-7, report  # trail is up to 0.055 m
    assert errors["muy [-]"] < 1e-12, report
    assert errors["Fx [N]"] < 1e-5, report  # Fx(kappa = 0) is a few N from PHX/PVX
    assert errors["Mzr [N m]"] < 1e-6, report
    assert errors["Kya rel"] < 1e-9, report
    assert errors["2a [m]"] < 1e-9, report


def test_output_contract(tvd3):
    assert isinstance(tvd3, TyreModel)
    out = tvd3.evaluate(np.linspace(-0.1, 0.1, 3)[:, None], np.array([3000.0, 5000.0]), gamma=0.01)
    assert tuple(out) == TYRE_COLUMNS
    assert all(v.shape == (3, 2) and v.dtype == np.float64 for v in out.values())
    assert np.all(out["friction"] == 1.0) and np.all(out["gamma"] == 0.01)
    np.testing.assert_allclose(out["mu_u"], out["Fy"] /  # Eq. 3.22 (lateral, the default)
         (out["mu"] * out["Fz"]), rtol=1e-15)
    assert np.all(np.sign(out["mu_u"]) == np.where(out["Fy"] < 0, -1, 1))
    scalar = tvd3.evaluate(0.05, 4000.0)
    assert all(v.shape == () for v in scalar.values())


def test_identity_and_description(tvd3, pac2002):
    import hashlib

    assert tvd3.sha256 == hashlib.sha256(TVD3_TIR.read_bytes()).hexdigest()
    assert pac2002.sha256 == hashlib.sha256(PAC2002_TIR.read_bytes()).hexdigest()
    assert (tvd3.fittyp, pac2002.fittyp) == (61, 6)
    d = json.loads(json.dumps(tvd3.describe()))
    assert d["kind"] == "magic_formula" and d["sha256"] == tvd3.sha256 and d["pressure"] == 220000.0
    assert pac2002.describe()["pressure"] is None


@pytest.mark.parametrize("name", ["tvd3", "pac2002"])
def test_sensible_pure_lateral_curves(name, tvd3, pac2002):
    mf = {"tvd3": tvd3, "pac2002": pac2002}[name]
    alpha = np.linspace(-0.5, 0.5, 2001)
    for Fz in (1500.0, 3800.0, 6500.0):
        out = mf.evaluate_detailed(alpha, Fz)
        # ISO-W signs: alpha > 0 gives Fy < 0 (beyond the small offsets SHy, SVy) and Mz > 0 at small alpha
        assert np.all(out["Fy"][alpha > 0.01] < 0) and np.all(out["Fy"][alpha < -0.01] > 0)
        # (the PAC2002 tyre has a residual moment of about -1 % of its peak at alpha = 0)
        assert np.all(out["Mz"][(alpha >= 0.02) & (alpha <= 0.05)] > 0)
        assert np.all(out["Mz"][(alpha <= -0.01) & (alpha >= -0.05)] < 0)
        # The peak is D = muy Fz plus the vertical shift SVy (a few per cent)
        muy = out["mu"][0]
        peak = np.abs(out["Fy"]).max()
        assert abs(peak / (muy * Fz) - 1) < 0.05, (Fz, peak, muy * Fz)
        # Cornering stiffness (numerical slope at alpha = 0) is close to Kya (4.E25)
        s = mf.stiffnesses(Fz)
        assert s["C_Falpha"] < 0 and s["C_Malpha"] > 0
        assert s["C_Falpha"] == pytest.approx(out["Kya"][0], rel=0.01)
        h = 1e-6
        slope = (mf.evaluate(h, Fz)["Fy"] - mf.evaluate(-h, Fz)["Fy"]) / (2 * h)
        assert s["C_Falpha"] == pytest.approx(slope, rel=1e-6)
        # Camber stiffness close to Kyg0 (4.E30 / the MF 5.2 form)
        assert s["C_Fgamma"] == pytest.approx(out["Kyg0"][0], rel=0.01)
        # Trail is positive near zero slip and of the order of a sixth of the contact length
        t0 = out["trail"][np.argmin(np.abs(alpha))]
        assert 0 < t0 < mf.contact_half_length(Fz)


def test_friction_scaling_lmuy(tvd3):
    alpha = np.linspace(-0.3, 0.3, 601)
    Fz = 4000.0
    full = tvd3.evaluate_detailed(alpha, Fz, friction=1.0)
    for level in (0.2, 0.5, 0.8):
        low = tvd3.evaluate_detailed(alpha, Fz, friction=level)
        assert np.all(low["friction"] == level)
        np.testing.assert_allclose(low["mu"], level * full["mu"], rtol=1e-14)  # mu is muy, not LMUY
        np.testing.assert_allclose(low["Kya"], full["Kya"], rtol=1e-14)  # Kya independent of LMUY
        # the slope at alpha = 0 stays within about 1 % (the curve is shifted by SHy, and By ~ 1/LMUY)
        assert tvd3.stiffnesses(Fz, friction=level)["C_Falpha"] == pytest.approx(
            tvd3.stiffnesses(Fz)["C_Falpha"], rel=0.02
        )
        # Dy ~ LMUY: peak Fy0 less its vertical shift scales with the friction level
        np.testing.assert_allclose(
            np.abs(low["Fy0"] - low["SVy"]).max(), level * np.abs(full["Fy0"] - full["SVy"]).max(), rtol=2e-3
        )
        # the pneumatic trail collapses at a smaller slip angle on low friction (Bt ~ 1/LMUY)
        zero_full = alpha[alpha > 0][np.argmax(full["trail"][alpha > 0] < 0)]
        zero_low = alpha[alpha > 0][np.argmax(low["trail"][alpha > 0] < 0)]
        assert zero_low < zero_full
        assert np.all(np.abs(low["mu_u"]) <= 1.06)


def test_pressure(tvd3, pac2002):
    assert tvd3.default_pressure == 220000.0
    base = tvd3.evaluate_detailed(0.05, 4000.0)
    np.testing.assert_array_equal(base["Fy"], tvd3.evaluate(0.05, 4000.0, pressure=220000.0)["Fy"])
    high = tvd3.evaluate_detailed(0.05, 4000.0, pressure=250000.0)
    # Kya = PKY1 Fz0 (1 + PPY1 dpi) sin(PKY4 atan(Fz / (Fz0 PKY2 (1 + PPY2 dpi)))) (4.E25)
    p = tvd3.coefficients
    dpi = (250000.0 - 220000.0) / 220000.0
    expected = p["PKY1"] * 4000 * (1 + p["PPY1"] * dpi) * math.sin(p["PKY4"] * math.atan(1 / (p["PKY2"] * (1 + p["PPY2"] * dpi))))
    assert high["Kya"] == pytest.approx(expected, rel=1e-12)
    assert high["mu"] != base["mu"]
    # limit check: pressures beyond PRESMAX act as PRESMAX
    with pytest.warns(TyreRangeWarning, match=r"'pressure' outside the file's range \[186000, 255000\]"):
        clipped = tvd3.evaluate(0.05, 4000.0, pressure=400000.0)["Fy"]
    np.testing.assert_array_equal(clipped, tvd3.evaluate(0.05, 4000.0, pressure=255000.0)["Fy"])
    with pytest.raises(DataError, match="'pressure' cannot be used .* no inflation pressure model"):
        pac2002.evaluate(0.05, 4000.0, pressure=200000.0)
    with pytest.raises(DataError, match="'pressure' must be > 0"):
        tvd3.evaluate(0.05, 4000.0, pressure=-1.0)


def test_limit_checks_clip_inputs_to_the_file_ranges(tvd3):
    lo, hi = tvd3.limits["alpha"]
    assert (lo, hi) == (-0.96, 0.96)
    with pytest.warns(TyreRangeWarning, match=r"1 value\(s\) of 'alpha' outside the file's range \[-0.96, 0.96\]"):
        out = tvd3.evaluate(np.array([0.1, 1.2]), 4000.0)
    np.testing.assert_array_equal(out["Fy"][1], tvd3.evaluate(hi, 4000.0)["Fy"])
    assert out["alpha"][1] == 1.2  # the columns report the inputs as given
    with pytest.warns(TyreRangeWarning, match="'Fz'"):
        np.testing.assert_array_equal(tvd3.evaluate(0.1, 12000.0)["Mz"], tvd3.evaluate(0.1, 10000.0)["Mz"])
    with pytest.warns(TyreRangeWarning, match="'gamma'"):
        np.testing.assert_array_equal(
            tvd3.evaluate(0.1, 4000.0, gamma=0.3)["Fy"], tvd3.evaluate(0.1, 4000.0, gamma=0.105)["Fy"]
        )
    # the PAC2002 file's FZMIN = 190 N limits the load of the trail and residual moment only
    pac = MagicFormula.from_tir("builtin:pac2002_185_80R14")
    with pytest.warns(TyreRangeWarning, match=r"'Fz' outside the file's range \[190, inf\]"):
        light = pac.evaluate_detailed(0.05, 100.0)
    assert light["Fy"] != pac.evaluate(0.05, 190.0)["Fy"]
    free = MagicFormula.from_tir("builtin:tvd3", limit_checks=False)
    assert free.evaluate(1.2, 4000.0)["Fy"] != out["Fy"][1]
    np.testing.assert_allclose(free.evaluate(0.1, 4000.0)["Fy"], tvd3.evaluate(0.1, 4000.0)["Fy"], rtol=1e-15)


@pytest.mark.parametrize("name", ["tvd3", "pac2002"])
def test_combined_slip(name, tvd3, pac2002):
    mf = {"tvd3": tvd3, "pac2002": pac2002}[name]
    kappa = np.linspace(-1.0, 1.0, 201)[:, None]
    alpha = np.array([-0.1, -0.03, 0.03, 0.1])[None, :]
    Fz = 4000.0
    out = mf.evaluate(alpha, Fz, kappa=kappa)
    pure = mf.evaluate(alpha, Fz)
    # (below |kappa| ~ 0.05 the shifts SHyk = RHY1 + RHY2 dfz and SVyk can raise |Fy| a little)
    big = np.abs(kappa[:, 0]) > 0.05
    # Fx follows the sign of kappa (driving kappa > 0 -> Fx > 0)
    assert np.all(np.sign(out["Fx"][big]) == np.sign(kappa[big]))
    # longitudinal slip takes side force away (friction-ellipse-like), strongly at large |kappa|
    assert np.all(np.abs(out["Fy"][big]) < np.abs(pure["Fy"]))
    assert np.all(np.abs(out["Fy"][np.abs(kappa[:, 0]) > 0.5]) < 0.5 * np.abs(pure["Fy"]))
    assert np.all(np.abs(out["mu_u"]) < 1.25)
    # kappa = 0 row is the pure-slip evaluation, and the solution is continuous there
    row0 = np.flatnonzero(kappa[:, 0] == 0)[0]
    for key in TYRE_COLUMNS:
        np.testing.assert_array_equal(out[key][row0], pure[key][0], err_msg=key)
    near = mf.evaluate(alpha, Fz, kappa=1e-7)
    np.testing.assert_allclose(near["Fy"], pure["Fy"], rtol=1e-4, atol=0.5)
    np.testing.assert_allclose(near["Mz"], pure["Mz"], rtol=1e-3, atol=0.05)
    # Gyk = 1 and SVyk = 0 at kappa = 0 (4.E58-4.E66)
    detail = mf.evaluate_detailed(alpha, Fz)
    np.testing.assert_allclose(detail["Gyk"], 1.0, rtol=1e-15)
    np.testing.assert_array_equal(detail["SVyk"], 0.0)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"Fz": 0.0}, "'Fz' must be > 0"),
        ({"Fz": np.array([4000.0, -1.0])}, "'Fz' must be > 0"),
        ({"alpha": np.nan}, "'alpha' must be finite"),
        ({"kappa": np.array([0.0, np.inf])}, r"'kappa' must be finite; got inf at index \(1,\)"),
        ({"friction": -0.5}, "'friction' must be > 0"),
        ({"gamma": "x"}, "'gamma' must be numeric"),
    ],
)
def test_bad_inputs_are_refused_by_name(tvd3, kwargs, fragment):
    args = {"alpha": 0.1, "Fz": 4000.0, **kwargs}
    with pytest.raises(DataError, match=fragment):
        tvd3.evaluate(args.pop("alpha"), args.pop("Fz"), **args)


@settings(max_examples=150, deadline=None)
@given(
    alpha=st.floats(-0.96, 0.96),
    kappa=st.floats(-1.0, 1.0),
    gamma=st.floats(-0.105, 0.105),
    Fz=st.floats(50.0, 10_000.0),
    friction=st.floats(0.05, 1.5),
)
def test_outputs_are_finite_and_bounded_over_the_file_ranges(alpha, kappa, gamma, Fz, friction):
    out = TVD3_BOTH_FRICTIONS.evaluate_detailed(alpha, Fz, gamma=gamma, kappa=kappa, friction=friction)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    # The pure-slip curves stay within their peaks D = mu Fz around the vertical shifts (4.E9, 4.E19),
    # and the combined forces are their weighted versions (4.E50, 4.E58).
    assert abs(out["Fx0"] - out["SVx"]) <= out["mux"] * Fz * (1 + 1e-12)
    assert abs(out["Fy0"] - out["SVy"]) <= out["mu"] * Fz * (1 + 1e-12)
    assert out["Fx"] == pytest.approx(out["Gxa"] * out["Fx0"], rel=1e-14)
    assert out["Fy"] == pytest.approx(out["Gyk"] * out["Fy0"] + out["SVyk"], rel=1e-12, abs=1e-9)
    assert 0 < out["Gxa"] < 1.1 and 0 < out["Gyk"] < 1.1
    # Not a strict friction circle: mux/muy is about 1.19 for this tyre and at low friction the
    # shifts (SHy with a steep By ~ 1/LMUY) give a sizeable side force at zero slip.
    assert abs(out["mu_u"]) < 1.6
    assert abs(out["trail"]) < TVD3_BOTH_FRICTIONS.contact_half_length(Fz)
    lateral_only = TVD3_LATERAL_FRICTION.evaluate(alpha, Fz, gamma=gamma, kappa=kappa, friction=friction)
    assert all(np.isfinite(v) for v in lateral_only.values())
    np.testing.assert_array_equal(lateral_only["mu"], out["mu"])


TVD3_BOTH_FRICTIONS = MagicFormula.from_tir(TVD3_TIR, scale_lmux=True)
TVD3_LATERAL_FRICTION = MagicFormula.from_tir(TVD3_TIR)


def test_scale_lmux_lowers_the_longitudinal_friction_only_when_asked(tvd3):
    both = MagicFormula.from_tir("builtin:tvd3", scale_lmux=True)
    kappa = np.linspace(0.05, 0.5, 10)
    full = tvd3.evaluate(0.0, 4000.0, kappa=kappa)
    np.testing.assert_array_equal(tvd3.evaluate(0.0, 4000.0, kappa=kappa, friction=0.4)["Fx"], full["Fx"])
    low = both.evaluate(0.0, 4000.0, kappa=kappa, friction=0.4)
    assert np.abs(low["Fx"]).max() == pytest.approx(0.4 * np.abs(full["Fx"]).max(), rel=0.02)
    # pure lateral Fy does not depend on LMUX
    alpha = np.linspace(-0.3, 0.3, 61)
    np.testing.assert_array_equal(both.evaluate(alpha, 4000.0, friction=0.4)["Fy"], tvd3.evaluate(alpha, 4000.0, friction=0.4)["Fy"])
    assert both.describe()["scale_lmux"] is True
