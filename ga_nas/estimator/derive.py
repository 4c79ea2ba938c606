"""From an estimator's raw outputs to the three estimates ``alpha_hat, mu_u_hat, mu_hat``.

An estimator gives ``alpha`` and the friction coefficient ``mu``, the utilised friction
``mu_u``, or both. The missing one follows from the measured planar force (Pasterkamp 1997,
Eq. 3.22 and Sec. 5.3.1, "the actual friction value mu was calculated from the estimated
mu_u")::

    |F| = sqrt(Fx^2 + Fy^2)                   (Fx = 0 where it is not measured)
    mu   = |F| / (|mu_u| Fz)                  (from mu_u)
    mu_u = sgn(Fy) |F| / (mu Fz)              (from mu; sgn(0) = +1, as the tyre models)

with the rules of :class:`~ga_nas.estimator.settings.ReliabilitySettings` for rows where that
is ill-posed. An estimator that gives both ``mu`` and ``mu_u`` derives nothing: it reads no
force (:func:`reads_forces` is false; the estimators pass ``None`` for the forces), and its
reliability rests on its own estimates alone (``|mu_u_hat|``, the range of ``mu_hat``,
finiteness); a non-finite ``mu_u`` then becomes 0. Every function here exists twice, for arrays (batch) and for Python floats (one
sample on-line), and the two perform the same IEEE operations in the same order, so that a
stream of samples gives bit for bit the numbers of the batch.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ga_nas.errors import option
from ga_nas.estimator.settings import ReliabilitySettings

#: The quantities an estimator may give (model outputs), by name.
ESTIMATED: tuple[str, ...] = ("alpha", "mu", "mu_u")
#: The signals the derivation reads where it reads forces (``Fx``: 0 where absent; read only for
#: the ``resultant`` utilisation).
FORCE_SIGNALS: tuple[str, ...] = ("Fy", "Fz")


def reads_forces(gives: Sequence[str]) -> bool:
    """Whether an estimator that gives ``gives`` reads the planar force and the load: where it
    lacks ``mu`` (``mu = |F| / (|mu_u| Fz)``) or ``mu_u`` (``mu_u = sgn(Fy) |F| / (mu Fz)``)."""
    return not {"mu", "mu_u"} <= set(gives)


def missing_force_message(gives: Sequence[str], missing: Sequence[str]) -> str:
    """Why an estimator that gives ``gives`` needs the force signals ``missing``."""
    if "mu" not in gives:
        why = "it gives mu_u, not mu, and derives mu = |F| / (|mu_u| Fz)"
    else:
        why = "it gives mu, not mu_u, and derives mu_u = sgn(Fy) |F| / (mu Fz)"
    names = ", ".join(map(repr, missing))
    return (f"{why} from the planar force and the load, so it needs {names}, measured or estimated "
            f"(e.g. by a suspension network in series: ga-nas export {option('chain')} FIRST SECOND)")


@dataclass(frozen=True)
class Candidates:
    """The estimates of a batch before the fallback of unreliable rows (arrays of shape (n,)).

    ``mu``: the estimator's ``mu`` or the one derived from its ``mu_u`` (may be non-finite);
    ``replace``: rows where ``mu`` must be replaced by the fallback; ``reliable``: the flag;
    ``f_ratio``: ``|F| / max(Fz, min_load)``; ``sign``: ``sgn(Fy)`` (both ``None`` where no
    force is read).
    """

    alpha: np.ndarray
    mu: np.ndarray
    mu_u: np.ndarray | None
    reliable: np.ndarray
    replace: np.ndarray
    f_ratio: np.ndarray | None
    sign: np.ndarray | None


def candidates(
    raw: dict[str, np.ndarray],
    Fx: np.ndarray | None,
    Fy: np.ndarray | None,
    Fz: np.ndarray | None,
    limits: ReliabilitySettings,
    valid: np.ndarray | None = None,
) -> Candidates:
    """Derive ``mu`` (or ``mu_u``) and the reliability of each row (arrays of shape (n,)).

    ``raw`` holds ``alpha`` and ``mu`` and/or ``mu_u``; ``valid`` (optional, bool) is the
    estimator's own verdict (e.g. a look-up outside its table) and is and-ed into ``reliable``.
    Without forces (``None``: an estimator that gives both ``mu`` and ``mu_u``, see the module
    docstring) the tests read the estimates only; ``raw`` must then hold both.
    """
    alpha = raw["alpha"]
    if Fx is None or Fy is None or Fz is None:
        return _direct_candidates(raw, limits, valid)
    direct_mu = "mu" in raw
    f_ratio = np.sqrt(Fx * Fx + Fy * Fy) / np.maximum(Fz, limits.min_load)
    sign = np.where(Fy < 0, -1.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if direct_mu:
            mu = raw["mu"]
        else:
            abs_mu_u = np.abs(raw["mu_u"])
            mu = np.where(abs_mu_u > 0, f_ratio / np.where(abs_mu_u > 0, abs_mu_u, 1.0), np.inf)
        if "mu_u" in raw:
            mu_u_check = raw["mu_u"]
        else:
            usable = np.isfinite(mu) & (mu > 0)
            mu_u_check = np.where(usable, (sign * f_ratio) / np.where(usable, mu, 1.0), 0.0)
    finite = np.isfinite(alpha) & np.isfinite(mu) & np.isfinite(mu_u_check)
    in_range = (mu >= limits.min_mu) & (mu <= limits.max_mu)
    reliable = (
        finite
        & in_range
        & (np.abs(mu_u_check) >= limits.min_abs_mu_u)
        & (f_ratio >= limits.min_force_ratio)
        & (Fz >= limits.min_load)
    )
    if valid is not None:
        reliable &= valid
    replace = ~(np.isfinite(mu) & in_range) if direct_mu else ~reliable
    return Candidates(alpha, mu, raw.get("mu_u"), reliable, replace, f_ratio, sign)


def _direct_candidates(raw: dict[str, np.ndarray], limits: ReliabilitySettings, valid: np.ndarray | None) -> Candidates:
    """``mu`` and ``mu_u`` both estimated: the tests read the estimates only."""
    alpha, mu, mu_u = raw["alpha"], raw["mu"], raw["mu_u"]
    in_range = (mu >= limits.min_mu) & (mu <= limits.max_mu)
    finite = np.isfinite(alpha) & np.isfinite(mu) & np.isfinite(mu_u)
    reliable = finite & in_range & (np.abs(mu_u) >= limits.min_abs_mu_u)
    if valid is not None:
        reliable &= valid
    return Candidates(alpha, mu, mu_u, reliable, ~(np.isfinite(mu) & in_range), None, None)


def finish(cand: Candidates, fallback_mu: np.ndarray) -> dict[str, np.ndarray]:
    """``alpha_hat, mu_u_hat, mu_hat, reliable`` once ``fallback_mu`` (the last reliable ``mu``
    of each row's series, shape (n,)) is known."""
    mu_hat = np.where(cand.replace, fallback_mu, cand.mu)
    if cand.f_ratio is None or cand.sign is None:  # no force read: a non-finite mu_u becomes 0
        assert cand.mu_u is not None
        mu_u_hat = np.where(np.isfinite(cand.mu_u), cand.mu_u, 0.0)
        alpha_hat = np.where(np.isfinite(cand.alpha), cand.alpha, 0.0)
        return {"alpha_hat": alpha_hat, "mu_u_hat": mu_u_hat, "mu_hat": mu_hat, "reliable": cand.reliable}
    derived_mu_u = (cand.sign * cand.f_ratio) / mu_hat
    if cand.mu_u is None:
        mu_u_hat = derived_mu_u
    else:
        mu_u_hat = np.where(np.isfinite(cand.mu_u), cand.mu_u, derived_mu_u)
    alpha_hat = np.where(np.isfinite(cand.alpha), cand.alpha, 0.0)
    return {"alpha_hat": alpha_hat, "mu_u_hat": mu_u_hat, "mu_hat": mu_hat, "reliable": cand.reliable}


def derive_one(
    raw: dict[str, float],
    Fx: float | None,
    Fy: float | None,
    Fz: float | None,
    limits: ReliabilitySettings,
    fallback_mu: float,
    valid: bool = True,
) -> tuple[float, float, float, bool]:
    """One sample: ``(alpha_hat, mu_u_hat, mu_hat, reliable)``, exactly as
    :func:`candidates` + :func:`finish` compute the row (``fallback_mu``: the last reliable
    ``mu_hat`` of the series)."""
    alpha = raw["alpha"]
    if Fx is None or Fy is None or Fz is None:
        return _direct_one(raw, limits, fallback_mu, valid)
    direct_mu = "mu" in raw
    f_ratio = math.sqrt(Fx * Fx + Fy * Fy) / max(Fz, limits.min_load)
    sign = -1.0 if Fy < 0 else 1.0
    if direct_mu:
        mu = raw["mu"]
    else:
        abs_mu_u = abs(raw["mu_u"])
        mu = f_ratio / abs_mu_u if abs_mu_u > 0 else math.inf
    if "mu_u" in raw:
        mu_u_check = raw["mu_u"]
    else:
        mu_u_check = (sign * f_ratio) / mu if (math.isfinite(mu) and mu > 0) else 0.0
    finite = math.isfinite(alpha) and math.isfinite(mu) and math.isfinite(mu_u_check)
    in_range = limits.min_mu <= mu <= limits.max_mu
    reliable = (
        finite
        and in_range
        and abs(mu_u_check) >= limits.min_abs_mu_u
        and f_ratio >= limits.min_force_ratio
        and Fz >= limits.min_load
        and valid
    )
    replace = not (math.isfinite(mu) and in_range) if direct_mu else not reliable
    mu_hat = fallback_mu if replace else mu
    derived_mu_u = (sign * f_ratio) / mu_hat
    raw_mu_u = raw.get("mu_u")
    mu_u_hat = raw_mu_u if (raw_mu_u is not None and math.isfinite(raw_mu_u)) else derived_mu_u
    alpha_hat = alpha if math.isfinite(alpha) else 0.0
    return alpha_hat, mu_u_hat, mu_hat, bool(reliable)


def _direct_one(raw: dict[str, float], limits: ReliabilitySettings, fallback_mu: float, valid: bool) -> tuple[float, float, float, bool]:
    """:func:`_direct_candidates` + :func:`finish` for one sample."""
    alpha, mu, mu_u = raw["alpha"], raw["mu"], raw["mu_u"]
    in_range = limits.min_mu <= mu <= limits.max_mu
    finite = math.isfinite(alpha) and math.isfinite(mu) and math.isfinite(mu_u)
    reliable = finite and in_range and abs(mu_u) >= limits.min_abs_mu_u and valid
    mu_hat = mu if (math.isfinite(mu) and in_range) else fallback_mu
    mu_u_hat = mu_u if math.isfinite(mu_u) else 0.0
    return (alpha if math.isfinite(alpha) else 0.0), mu_u_hat, mu_hat, bool(reliable)


# --------------------------------------------------------------------------- series


def series_order(codes: np.ndarray | None, n: int) -> tuple[np.ndarray | None, np.ndarray]:
    """``(order, start)``: a stable order that puts each series' rows together in their
    original order (``None`` for one series), and for each position of that order the position
    where its series starts."""
    if codes is None:
        return None, np.zeros(n, dtype=np.intp)
    order = np.argsort(codes, kind="stable")
    c = codes[order]
    starts = np.flatnonzero(np.r_[True, c[1:] != c[:-1]]) if n else np.zeros(0, dtype=np.intp)
    lengths = np.diff(np.r_[starts, n])
    return order, np.repeat(starts, lengths)


def last_where(
    mask: np.ndarray, values: np.ndarray, initial: float, codes: np.ndarray | None = None
) -> np.ndarray:
    """For each row, ``values`` at the last row of its series (``codes``; one series if
    ``None``) at or before it where ``mask`` holds; ``initial`` before the first such row."""
    n = len(values)
    order, start = series_order(codes, n)
    m = mask if order is None else mask[order]
    v = values if order is None else values[order]
    last = np.maximum.accumulate(np.where(m, np.arange(n), -1)) if n else np.zeros(0, dtype=np.intp)
    found = last >= start
    out_sorted = np.where(found, v[np.maximum(last, 0)], initial) if n else np.zeros(0)
    if order is None:
        return out_sorted.astype(np.float64, copy=False)
    out = np.empty(n, dtype=np.float64)
    out[order] = out_sorted
    return out


__all__ = [
    "ESTIMATED",
    "FORCE_SIGNALS",
    "Candidates",
    "candidates",
    "derive_one",
    "finish",
    "last_where",
    "missing_force_message",
    "reads_forces",
    "series_order",
]
