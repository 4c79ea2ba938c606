"""The equations of the steady-state Magic Formula (Pacejka & Besselink 2012, Sec. 4.3.2; TNO
forms as MFeval 4.0), as functions of the coefficient dict ``p`` and broadcast numpy inputs; the
model that combines them is :class:`ga_nas.tyres.MagicFormula` (see its module for the
modelling choices). Equation numbers as there."""

from __future__ import annotations

import numpy as np

from ga_nas.tyres.base import sign_plus as sgn

# Small numbers against division by zero, with the sign of the quantity they protect (MFeval).
EPS_X = EPS_Y = EPS_K = 1e-6


def _mf_sin(B: np.ndarray, C: float | np.ndarray, D: np.ndarray, E: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``D sin(C atan(B x - E (B x - atan(B x))))`` (4.E9, 4.E19)."""
    Bx = B * x
    return D * np.sin(C * np.arctan(Bx - E * (Bx - np.arctan(Bx))))


def _mf_cos(B: np.ndarray, C: float | np.ndarray, E: np.ndarray | float, x: np.ndarray) -> np.ndarray:
    """``cos(C atan(B x - E (B x - atan(B x))))`` (4.E33, 4.E51, 4.E59)."""
    Bx = B * x
    return np.cos(C * np.arctan(Bx - E * (Bx - np.arctan(Bx))))


def _limit_e(E: np.ndarray | float, limit: bool) -> np.ndarray | float:
    """Curvature factors E must not exceed 1 (4.E14, 4.E24, 4.E44, 4.E56, 4.E64)."""
    return np.minimum(E, 1.0) if limit else E


def fx0(p, Fz, kappa, gamma, dfz, dpi, lmux, limit):
    """Pure longitudinal force Fx0 (4.E9)-(4.E18), slip stiffness Kxk (4.E15), mux (4.E13), SVx."""
    Cx = p["PCX1"] * p["LCX"]  # (4.E11)
    mux = (p["PDX1"] + p["PDX2"] * dfz) * (1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2) * (1 - p["PDX3"] * gamma**2) * lmux  # (4.E13)
    Dx = mux * Fz  # (4.E12)
    Kxk = Fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2) * p["LKX"]  # (4.E15)
    Bx = Kxk / (Cx * Dx + EPS_X * sgn(Dx))  # (4.E16)
    SHx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]  # (4.E17)
    SVx = Fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * lmux  # (4.E18)
    kappa_x = kappa + SHx  # (4.E10)
    Ex = (p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2) * (1 - p["PEX4"] * sgn(kappa_x)) * p["LEX"]  # (4.E14)
    Ex = _limit_e(Ex, limit)
    return {"Fx0": _mf_sin(Bx, Cx, Dx, Ex, kappa_x) + SVx, "Kxk": Kxk, "mux": mux, "SVx": SVx}


def gxa(p, alpha, kappa, gamma, dfz, limit):
    """Weighting of Fx by side slip, Gxa (4.E51)-(4.E57)."""
    Cxa = p["RCX1"]  # (4.E55)
    Exa = _limit_e(p["REX1"] + p["REX2"] * dfz, limit)  # (4.E56)
    SHxa = p["RHX1"]  # (4.E57)
    Bxa = (p["RBX1"] + p["RBX3"] * gamma**2) * np.cos(np.arctan(p["RBX2"] * kappa)) * p["LXAL"]  # (4.E54)
    Gxa0 = _mf_cos(Bxa, Cxa, Exa, np.full_like(alpha, SHxa))  # (4.E52)
    return _mf_cos(Bxa, Cxa, Exa, alpha + SHxa) / Gxa0  # (4.E51), (4.E53)


def fy0(p, version, Fz, alpha, gamma, dfz, dpi, lmuy, limit, lmuy_res):
    """Pure lateral force Fy0 (4.E19)-(4.E30), MF 5.2 variant of SHy/Kyg0 where it applies."""
    Fz0p = p["FNOMIN"] * p["LFZO"]
    Kya = (
        p["PKY1"] * Fz0p * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * np.abs(gamma))
        * np.sin(p["PKY4"] * np.arctan((Fz / Fz0p) / ((p["PKY2"] + p["PKY5"] * gamma**2) * (1 + p["PPY2"] * dpi))))
        * p["LKY"]
    )  # (4.E25)
    Kya_prime = Kya + EPS_K * sgn(Kya)  # (4.E39)
    SVyg = Fz * (p["PVY3"] + p["PVY4"] * dfz) * gamma * p["LKYC"] * lmuy  # (4.E28)
    if version == "5.2":
        # MF-Tyre 5.2 equation manual (as in MFeval): camber shifts the curve through PHY3
        Kya0 = p["PKY1"] * Fz0p * np.sin(p["PKY4"] * np.arctan(Fz / (p["PKY2"] * Fz0p))) * p["LKYC"]
        Kyg0 = (p["PHY3"] * Kya0 + Fz * (p["PVY3"] + p["PVY4"] * dfz)) * p["LKYC"]
        SHy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + p["PHY3"] * gamma * p["LKYC"]
    else:
        Kyg0 = Fz * (p["PKY6"] + p["PKY7"] * dfz) * (1 + p["PPY5"] * dpi) * p["LKYC"]  # (4.E30)
        SHy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + (Kyg0 * gamma - SVyg) / Kya_prime  # (4.E27)
    SVy = Fz * (p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] * lmuy_res + SVyg  # (4.E29)
    alpha_y = alpha + SHy  # (4.E20)
    Cy = p["PCY1"] * p["LCY"]  # (4.E21)
    muy = (p["PDY1"] + p["PDY2"] * dfz) * (1 + p["PPY3"] * dpi + p["PPY4"] * dpi**2) * (1 - p["PDY3"] * gamma**2) * lmuy  # (4.E23)
    Dy = muy * Fz  # (4.E22)
    Ey = (p["PEY1"] + p["PEY2"] * dfz) * (1 + p["PEY5"] * gamma**2 - (p["PEY3"] + p["PEY4"] * gamma) * sgn(alpha_y)) * p["LEY"]  # (4.E24)
    Ey = _limit_e(Ey, limit)
    By = Kya / (Cy * Dy + EPS_Y * sgn(Dy))  # (4.E26)
    Fy0 = _mf_sin(By, Cy, Dy, Ey, alpha_y) + SVy  # (4.E19)
    return {"Fy0": Fy0, "muy": muy, "Kya": Kya, "Kya_prime": Kya_prime, "Kyg0": Kyg0,
            "SHy": SHy, "SVy": SVy, "By": By, "Cy": Cy}


def gyk(p, Fz, alpha, kappa, gamma, dfz, muy, limit):
    """Weighting of Fy by longitudinal slip, Gyk, and the kappa-induced side force SVyk (4.E59)-(4.E67)."""
    DVyk = muy * Fz * (p["RVY1"] + p["RVY2"] * dfz + p["RVY3"] * gamma) * np.cos(np.arctan(p["RVY4"] * alpha))  # (4.E67)
    SVyk = DVyk * np.sin(p["RVY5"] * np.arctan(p["RVY6"] * kappa)) * p["LVYKA"]  # (4.E66)
    SHyk = p["RHY1"] + p["RHY2"] * dfz  # (4.E65)
    Eyk = _limit_e(p["REY1"] + p["REY2"] * dfz, limit)  # (4.E64)
    Cyk = p["RCY1"]  # (4.E63)
    Byk = (p["RBY1"] + p["RBY4"] * gamma**2) * np.cos(np.arctan(p["RBY2"] * (alpha - p["RBY3"]))) * p["LYKA"]  # (4.E62)
    Gyk0 = _mf_cos(Byk, Cyk, Eyk, np.broadcast_to(SHyk, np.shape(Byk)))  # (4.E60)
    Gyk = _mf_cos(Byk, Cyk, Eyk, kappa + SHyk) / Gyk0  # (4.E59), (4.E61)
    return Gyk, SVyk


def aligning(p, Fz, alpha, kappa, gamma, dfz, dpi, lmuy, fy, Kxk, limit, lmuy_res):
    """Pneumatic trail t (4.E73) and residual moment Mzr (4.E75), combined slip, with
    ``Dt`` (A60), ``Bt`` (A58), ``alpha_eq`` (A54, A55). ``Fz`` is the low-limited load."""
    R0 = p["UNLOADED_RADIUS"]
    Fz0p = p["FNOMIN"] * p["LFZO"]
    cos_alpha = np.cos(alpha)  # cos'alpha = Vcx / Vc (4.E6)
    SHt = p["QHZ1"] + p["QHZ2"] * dfz + (p["QHZ3"] + p["QHZ4"] * dfz) * gamma  # (4.E35)
    Kya_prime = fy["Kya_prime"]
    SHf = fy["SHy"] + fy["SVy"] / Kya_prime  # (4.E38)
    alpha_r = alpha + SHf  # (4.E37)
    alpha_t = alpha + SHt  # (4.E34)
    Dt = (
        (p["QDZ1"] + p["QDZ2"] * dfz) * (1 - p["PPZ1"] * dpi) * (1 + p["QDZ3"] * gamma + p["QDZ4"] * gamma**2)
        * Fz * (R0 / Fz0p) * p["LTR"]
    )  # (A60)
    Bt = (p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2) * (1 + p["QBZ4"] * gamma + p["QBZ5"] * np.abs(gamma)) * p["LKY"] / lmuy  # (A58)
    Ct = p["QCZ1"]  # (4.E41)
    Et = (p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2) * (1 + (p["QEZ4"] + p["QEZ5"] * gamma) * (2 / np.pi) * np.arctan(Bt * Ct * alpha_t))  # (4.E44)
    Et = _limit_e(Et, limit)
    Dr = (
        Fz * R0
        * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"] * lmuy_res
           + ((p["QDZ8"] + p["QDZ9"] * dfz) * (1 + p["PPZ2"] * dpi) + (p["QDZ10"] + p["QDZ11"] * dfz) * np.abs(gamma)) * gamma * p["LKZC"] * lmuy)
        * cos_alpha
    )  # (4.E47)
    Br = p["QBZ9"] * p["LKY"] / lmuy + p["QBZ10"] * fy["By"] * fy["Cy"]  # (4.E45)
    Cr = 1.0  # (4.E46), no turn slip
    k_ratio_sq = (Kxk / Kya_prime) ** 2 * kappa**2
    alpha_r_eq = np.arctan(np.sqrt(np.tan(alpha_r) ** 2 + k_ratio_sq)) * sgn(alpha_r)  # (A54)
    alpha_t_eq = np.arctan(np.sqrt(np.tan(alpha_t) ** 2 + k_ratio_sq)) * sgn(alpha_t)  # (A55)
    Mzr = Dr * np.cos(Cr * np.arctan(Br * alpha_r_eq))  # (4.E75)
    t = Dt * _mf_cos(Bt, Ct, Et, alpha_t_eq) * cos_alpha * p["LFZO"]  # (4.E73); LFZO as TNO's dteval
    return {"t": t, "Mzr": Mzr}


__all__ = ["aligning", "fx0", "fy0", "gxa", "gyk"]
