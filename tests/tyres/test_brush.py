"""The brush tyre model against the closed forms of Pasterkamp (1997) Sec. 3.2."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.columns import TYRE_COLUMNS
from ga_nas.errors import ConfigError, DataError
from ga_nas.tyres import BrushTyre, TyreModel, camber_equivalent_slip
from ga_nas.tyres.brush import force_ratio, trail_ratio

# A passenger-car-like brush tyre: |C_Falpha| = 60 kN/rad and a = 7 cm at 4 kN.
TYRE = BrushTyre.from_stiffness(cornering_stiffness=60_000.0, half_length=0.07, Fz_nominal=4000.0)


def psi_of(tyre: BrushTyre, alpha, mu):
    """psi = phi / mu with phi = (2/3) c_p Q^2 |tan alpha| (Eq. 3.13)."""
    return (2.0 / 3.0) * tyre.c_p * tyre.Q**2 * np.abs(np.tan(alpha)) / mu


def test_is_a_tyre_model_and_returns_the_tyre_columns():
    assert isinstance(TYRE, TyreModel)
    out = TYRE.evaluate(np.linspace(-0.2, 0.2, 5)[:, None], [2000.0, 4000.0, 6000.0], friction=0.5)
    assert tuple(out) == TYRE_COLUMNS
    for key, value in out.items():
        assert value.shape == (5, 3), key
        assert value.dtype == np.float64, key
    assert np.all(out["friction"] == 0.5) and np.all(out["mu"] == 0.5)
    assert np.all(out["Fz"][0] == [2000.0, 4000.0, 6000.0])
    scalar = TYRE.evaluate(0.05, 3000.0)
    assert all(v.shape == () for v in scalar.values())


def test_from_stiffness_gives_the_requested_stiffness_and_length():
    assert TYRE.contact_half_length(4000.0) == pytest.approx(0.07, rel=1e-14)
    s = TYRE.stiffnesses(4000.0)
    assert s["C_Falpha"] == pytest.approx(-60_000.0, rel=1e-14)  # ISO-W sign
    a = 0.07
    assert s["C_Malpha"] == pytest.approx((2.0 / 3.0) * TYRE.c_p * a**3, rel=1e-14)


@pytest.mark.parametrize("Fz", [1000.0, 4000.0, 9000.0])
@pytest.mark.parametrize("mu", [0.2, 1.0])
def test_cornering_and_aligning_stiffness_are_the_numerical_slopes_at_zero(Fz, mu):
    # Fy ~ C alpha (1 - psi) with psi ~ |alpha|: a central difference errs by about psi(h).
    h = 1e-10
    up, down = TYRE.evaluate(h, Fz, friction=mu), TYRE.evaluate(-h, Fz, friction=mu)
    a = TYRE.Q * math.sqrt(Fz)
    slope_fy = (up["Fy"] - down["Fy"]) / (2 * h)
    slope_mz = (up["Mz"] - down["Mz"]) / (2 * h)
    assert slope_fy == pytest.approx(-2.0 * TYRE.c_p * a**2, rel=1e-6)  # Eq. 3.7, ISO-W sign
    assert slope_mz == pytest.approx((2.0 / 3.0) * TYRE.c_p * a**3, rel=1e-6)  # Eq. 3.8
    s = TYRE.stiffnesses(Fz, friction=mu)
    assert s["C_Falpha"] == pytest.approx(slope_fy, rel=1e-6)
    assert s["C_Malpha"] == pytest.approx(slope_mz, rel=1e-6)


def test_trail_at_zero_slip_is_a_third_of_the_half_length():
    Fz = np.array([500.0, 4000.0, 8000.0])
    out = TYRE.evaluate(0.0, Fz, friction=0.3)
    np.testing.assert_allclose(out["trail"], TYRE.contact_half_length(Fz) / 3.0, rtol=1e-15)  # Eq. 3.6
    tiny = TYRE.evaluate(1e-6, Fz)
    np.testing.assert_allclose(-tiny["Mz"] / tiny["Fy"], TYRE.contact_half_length(Fz) / 3.0, rtol=1e-4)


def test_signs_are_iso_w_and_the_curves_antisymmetric():
    alpha = np.linspace(0.001, 1.4, 300)
    for mu in (0.1, 0.6, 1.2):
        pos = TYRE.evaluate(alpha, 4000.0, friction=mu)
        neg = TYRE.evaluate(-alpha, 4000.0, friction=mu)
        assert np.all(pos["Fy"] < 0)
        assert np.all(pos["Mz"] >= 0) and np.any(pos["Mz"] > 0)
        np.testing.assert_array_equal(neg["Fy"], -pos["Fy"])
        np.testing.assert_array_equal(neg["Mz"], -pos["Mz"])
        np.testing.assert_array_equal(neg["trail"], pos["trail"])
        np.testing.assert_array_equal(neg["mu_u"], -pos["mu_u"])


def test_partial_sliding_matches_the_thesis_closed_forms():
    # Eqs. 3.15-3.17 in the thesis' own form, with phi = (2/3) c_p Q^2 |tan alpha|.
    alpha = np.linspace(-0.25, 0.25, 101)
    Fz, mu = 3000.0, 0.8
    out = TYRE.evaluate(alpha, Fz, friction=mu)
    phi = (2.0 / 3.0) * TYRE.c_p * TYRE.Q**2 * np.abs(np.tan(alpha))
    partial = phi < mu
    a = TYRE.Q * math.sqrt(Fz)
    fy_book = Fz * phi * (3 * mu**2 - 3 * mu * phi + phi**2) / mu**2 * np.sign(alpha)
    minus_mz_book = Fz * a * phi * (mu - phi) ** 3 / mu**3 * np.sign(alpha)
    trail_book = a * (mu - phi) ** 3 / (mu * (3 * mu**2 - 3 * mu * phi + phi**2))
    # ISO-W: Fy(alpha) = Fy_book(-alpha) = -Fy_book(alpha); Mz likewise.
    np.testing.assert_allclose(out["Fy"][partial], -fy_book[partial], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out["Mz"][partial], minus_mz_book[partial], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out["trail"][partial], trail_book[partial], rtol=1e-12)


def test_force_identity_one_minus_one_minus_psi_cubed():
    alpha = np.linspace(-0.4, 0.4, 801)
    for mu in (0.15, 0.5, 1.0):
        out = TYRE.evaluate(alpha, 5000.0, friction=mu)
        psi = np.minimum(psi_of(TYRE, alpha, mu), 1.0)
        np.testing.assert_allclose(
            np.abs(out["Fy"]) / (mu * 5000.0), 1.0 - (1.0 - psi) ** 3, rtol=1e-12, atol=1e-15
        )


@pytest.mark.parametrize("mu", [0.1, 0.45, 1.0, 1.3])
def test_full_sliding_from_the_limit_on_and_continuity_there(mu):
    Fz = 4500.0
    alpha_sl = float(TYRE.sliding_angle(mu))
    # Eq. 3.18: phi = mu at the limit.
    assert (2.0 / 3.0) * TYRE.c_p * TYRE.Q**2 * math.tan(alpha_sl) == pytest.approx(mu, rel=1e-14)
    beyond = np.concatenate([[alpha_sl], np.linspace(alpha_sl, 1.5, 200)[1:]])
    out = TYRE.evaluate(beyond, Fz, friction=mu)
    np.testing.assert_allclose(out["Fy"], -mu * Fz, rtol=1e-14)
    # At alpha_sl itself psi = 1 up to rounding (tan(atan(x)) != x in the last bit).
    np.testing.assert_allclose(out["Mz"][0], 0.0, atol=1e-40)
    np.testing.assert_array_equal(out["Mz"][1:], 0.0)
    np.testing.assert_array_equal(out["trail"][1:], 0.0)
    np.testing.assert_allclose(out["mu_u"], -1.0, rtol=1e-14)
    # Continuity: approaching from below, Fy -> -mu Fz and Mz -> 0 like (alpha_sl - alpha)^3.
    for eps in (1e-3, 1e-5):
        below = TYRE.evaluate(alpha_sl * (1 - eps), Fz, friction=mu)
        assert abs(below["Fy"] + mu * Fz) <= mu * Fz * 10 * eps**3
        assert 0 < below["Mz"] <= mu * Fz * TYRE.contact_half_length(Fz) * 10 * eps**3
    # Peak |Mz| lies before the limit (at psi = 1/4).
    grid = np.linspace(0, alpha_sl, 4001)
    mz = TYRE.evaluate(grid, Fz, friction=mu)["Mz"]
    assert psi_of(TYRE, grid[np.argmax(mz)], mu) == pytest.approx(0.25, abs=2e-3)


def test_dimensionless_force_and_moment_are_load_invariant():
    # Eqs. 3.26-3.27: Fy* = Fy/Fz and Mz* = Mz/(a Fz) depend on alpha and mu only.
    alpha = np.linspace(-0.5, 0.5, 201)[:, None]
    Fz = np.array([300.0, 2000.0, 4000.0, 7000.0, 12000.0])
    for mu in (0.2, 0.7, 1.1):
        out = TYRE.evaluate(alpha, Fz, friction=mu)
        fy_star = out["Fy"] / out["Fz"]
        mz_star = out["Mz"] / (TYRE.contact_half_length(out["Fz"]) * out["Fz"])
        np.testing.assert_allclose(fy_star, np.repeat(fy_star[:, :1], Fz.size, axis=1), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(mz_star, np.repeat(mz_star[:, :1], Fz.size, axis=1), rtol=1e-12, atol=1e-15)


def test_utilised_friction_is_one_function_of_normalised_trail():
    # Fig. 3.6: mu_u against t* = t/a is a single curve for all loads and friction levels.
    rng = np.random.default_rng(20240611)
    n = 20_000
    Fz = rng.uniform(500.0, 10_000.0, n)
    mu = rng.uniform(0.05, 1.5, n)
    alpha = rng.uniform(-1.0, 1.0, n) * np.asarray(TYRE.sliding_angle(mu)) * 1.2
    out = TYRE.evaluate(alpha, Fz, friction=mu)
    t_star = out["trail"] / TYRE.contact_half_length(Fz)
    # The analytic curve (Eqs. 3.27c, 3.28), parametrised by psi on a fine grid.
    psi = np.linspace(0.0, 1.0, 200_001)
    curve_t, curve_mu_u = trail_ratio(psi), force_ratio(psi)
    expected = np.interp(t_star, curve_t[::-1], curve_mu_u[::-1])
    err = np.abs(np.abs(out["mu_u"]) - expected)
    assert err.max() < 1e-6, f"largest deviation from the invariant curve: {err.max():.3g}"
    assert np.all((t_star >= 0) & (t_star <= 1 / 3 + 1e-15))
    # And the curve is monotone: sorting by t* sorts |mu_u| the other way.
    order = np.argsort(t_star)
    assert np.all(np.diff(np.abs(out["mu_u"])[order]) <= 1e-12)


def test_combined_slip_reduces_to_pure_slip_at_zero_kappa():
    compliant = BrushTyre(
        c_p=TYRE.c_p,
        Q=TYRE.Q,
        carcass_stiffness_x=3e5,
        carcass_stiffness_y=1e5,
        carcass_eps_x=0.5,
        carcass_eps_y=0.3,
        fx_offset=0.012,
    )
    alpha = np.linspace(-0.4, 0.4, 161)
    pure = TYRE.evaluate(alpha, 4000.0, friction=0.7)
    combined = compliant.evaluate(alpha, 4000.0, kappa=0.0, friction=0.7)
    assert np.all(combined["Fx"] == 0.0)
    for key in ("Fy", "Mz", "trail", "mu_u"):
        np.testing.assert_array_equal(combined[key], pure[key], err_msg=key)
    # and converges to it as kappa -> 0
    near = compliant.evaluate(alpha, 4000.0, kappa=1e-9, friction=0.7)
    np.testing.assert_allclose(near["Fy"], pure["Fy"], rtol=1e-6, atol=1e-3)
    np.testing.assert_allclose(near["Mz"], pure["Mz"], rtol=1e-6, atol=1e-3)


def test_combined_slip_signs_friction_circle_and_moment_terms():
    tyre = BrushTyre(
        c_p=TYRE.c_p,
        Q=TYRE.Q,
        carcass_stiffness_x=3e5,
        carcass_stiffness_y=1e5,
        carcass_eps_x=0.6,
        carcass_eps_y=0.4,
        fx_offset=0.01,
    )
    kappa = np.linspace(-1.0, 1.0, 81)[:, None]
    alpha = np.linspace(-0.3, 0.3, 61)[None, :]
    Fz, mu = 4000.0, 0.9
    out = tyre.evaluate(alpha, Fz, kappa=kappa, friction=mu)
    assert np.all(np.sign(out["Fx"]) == np.sign(kappa))  # driving kappa > 0 -> Fx > 0
    assert np.all(np.hypot(out["Fx"], out["Fy"]) <= mu * Fz * (1 + 1e-14))
    np.testing.assert_allclose(out["mu_u"], out["Fy"] /  # Eq. 3.22 (lateral, the default)
         (mu * Fz), rtol=1e-14)
    # Longitudinal slip reduces the side force (friction circle).
    pure = tyre.evaluate(alpha, Fz, friction=mu)
    assert np.all(np.abs(out["Fy"]) <= np.abs(pure["Fy"]) + 1e-9)
    # The isotropic brush force points along the slip vector (kappa, tan alpha) (Eq. 3.68).
    np.testing.assert_allclose(out["Fx"] * np.tan(alpha), -out["Fy"] * kappa, atol=1e-8)
    # Eq. 3.71: what is left after the pneumatic moment is the carcass and offset terms.
    compliance = 0.6 / 3e5 - 0.4 / 1e5
    np.testing.assert_allclose(
        out["Mz"] + out["trail"] * out["Fy"],
        out["Fx"] * out["Fy"] * compliance + 0.01 * out["Fx"],
        rtol=1e-12,
        atol=1e-9,
    )
    # Locked wheel: full sliding, force along (-1, tan alpha).
    locked = tyre.evaluate(0.1, Fz, kappa=-1.0, friction=mu)
    assert math.hypot(locked["Fx"], locked["Fy"]) == pytest.approx(mu * Fz, rel=1e-14)
    assert locked["Fy"] / locked["Fx"] == pytest.approx(math.tan(0.1), rel=1e-12)
    assert locked["trail"] == 0.0


def test_pure_longitudinal_slip_stiffness_and_peak():
    # Pure kappa: C_Fkappa = 2 c_p a^2 as well (isotropic), Fy = 0, Mz = s Fx.
    tyre = BrushTyre(c_p=TYRE.c_p, Q=TYRE.Q, fx_offset=0.02)
    h = 1e-8
    slope = (tyre.evaluate(0.0, 4000.0, kappa=h)["Fx"] - tyre.evaluate(0.0, 4000.0, kappa=-h)["Fx"]) / (2 * h)
    assert slope == pytest.approx(2 * tyre.c_p * 0.07**2, rel=1e-6)
    out = tyre.evaluate(0.0, 4000.0, kappa=np.linspace(-0.5, 0.5, 11))
    np.testing.assert_array_equal(out["Fy"], 0.0)
    np.testing.assert_allclose(out["Mz"], 0.02 * out["Fx"], rtol=1e-15)
    assert np.all(out["mu_u"] >= 0)  # sgn(Fy = 0) := +1


def test_camber_is_a_horizontal_shift_with_the_declared_stiffnesses():
    tyre = BrushTyre(c_p=TYRE.c_p, Q=TYRE.Q, camber_force_ratio=0.12, camber_moment_ratio=-0.3)
    alpha = np.linspace(-0.3, 0.3, 121)
    gamma = 0.05
    with_camber = tyre.evaluate(alpha, 4000.0, gamma=gamma, friction=0.8)
    shifted_f = tyre.evaluate(alpha + 0.12 * gamma, 4000.0, friction=0.8)
    shifted_m = tyre.evaluate(alpha - 0.3 * gamma, 4000.0, friction=0.8)
    np.testing.assert_allclose(with_camber["Fy"], shifted_f["Fy"], rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(with_camber["Mz"], shifted_m["Mz"], rtol=1e-14, atol=1e-12)
    # The declared camber stiffnesses are the numerical slopes in gamma.
    h = 1e-7
    up, down = tyre.evaluate(0.0, 4000.0, gamma=h), tyre.evaluate(0.0, 4000.0, gamma=-h)
    s = tyre.stiffnesses(4000.0)
    assert (up["Fy"] - down["Fy"]) / (2 * h) == pytest.approx(s["C_Fgamma"], rel=1e-6)
    assert (up["Mz"] - down["Mz"]) / (2 * h) == pytest.approx(s["C_Mgamma"], rel=1e-6)
    # camber_equivalent_slip undoes the shift: the cambered curve is the plain one at alpha_F / alpha_M.
    alpha_f, alpha_m = camber_equivalent_slip(alpha, gamma, s)
    np.testing.assert_allclose(alpha_f, alpha + 0.12 * gamma, rtol=1e-14)
    np.testing.assert_allclose(alpha_m, alpha - 0.3 * gamma, rtol=1e-14)
    # Without camber ratios, camber does nothing.
    np.testing.assert_array_equal(TYRE.evaluate(alpha, 4000.0, gamma=0.1)["Fy"], TYRE.evaluate(alpha, 4000.0)["Fy"])


@settings(max_examples=200, deadline=None)
@given(
    alpha=st.floats(-1.5, 1.5),
    kappa=st.floats(-1.0, 3.0),
    Fz=st.floats(1.0, 2e4),
    mu=st.floats(0.01, 2.0),
)
def test_bounds_hold_for_any_input(alpha, kappa, Fz, mu):
    out = TYRE.evaluate(alpha, Fz, kappa=kappa, friction=mu)
    assert np.hypot(out["Fx"], out["Fy"]) <= mu * Fz * (1 + 1e-12)
    assert abs(out["mu_u"]) <= 1 + 1e-12
    assert 0.0 <= out["trail"] <= TYRE.contact_half_length(Fz) / 3 * (1 + 1e-15)
    assert all(np.isfinite(v) for v in out.values())


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"Fz": 0.0}, "'Fz' must be > 0"),
        ({"Fz": -10.0}, "'Fz' must be > 0"),
        ({"alpha": np.nan}, "'alpha' must be finite"),
        ({"gamma": np.inf}, "'gamma' must be finite"),
        ({"friction": 0.0}, "'friction' must be > 0"),
        ({"kappa": -1.5}, "'kappa' must be >= -1"),
        ({"alpha": 1.6}, "'alpha' must lie in"),
        ({"alpha": "x"}, "'alpha' must be numeric"),
        ({"alpha": np.zeros(3), "Fz": np.ones(4)}, "do not broadcast"),
    ],
)
def test_bad_inputs_are_refused_by_name(kwargs, fragment):
    args = {"alpha": 0.1, "Fz": 4000.0, **kwargs}
    with pytest.raises(DataError, match=fragment.replace("(", r"\(")):
        TYRE.evaluate(args.pop("alpha"), args.pop("Fz"), **args)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"c_p": 0.0, "Q": 1e-3}, "'c_p'"),
        ({"c_p": 1e6, "Q": float("nan")}, "'Q'"),
        ({"c_p": 1e6, "Q": 1e-3, "carcass_stiffness_y": -1.0}, "'carcass_stiffness_y'"),
        ({"c_p": 1e6, "Q": 1e-3, "carcass_eps_x": 1.5}, "'carcass_eps_x'"),
    ],
)
def test_bad_parameters_are_refused_by_name(kwargs, fragment):
    with pytest.raises(ConfigError, match=fragment):
        BrushTyre(**kwargs)
    with pytest.raises(ConfigError, match="cornering_stiffness"):
        BrushTyre.from_stiffness(cornering_stiffness=-60e3, half_length=0.07, Fz_nominal=4000.0)


def test_describe_is_json_ready():
    import json

    d = json.loads(json.dumps(TYRE.describe()))
    assert d["kind"] == "brush" and d["c_p"] == TYRE.c_p and d["carcass_stiffness_x"] is None
    assert BrushTyre(**{k: v for k, v in d.items() if k != "kind"}) == TYRE
