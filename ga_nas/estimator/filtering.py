"""The weighted moving-average filter of the friction estimate (Pasterkamp 1997, Sec. 5.4.4).

A buffer of fixed length ``N`` keeps the last accepted friction estimates ``mu_hat_i`` with
their weights ``w_i = |mu_u_hat_i|``; the filtered friction coefficient is::

    mu_filtered = sum(w_i mu_hat_i) / sum(w_i)        (over the buffer)

A sample is accepted -- enters the buffer, pushing out the oldest -- only when it is reliable
and ``|mu_u_hat| > threshold`` (0.3 in the thesis); otherwise the filtered value holds. Before
the first accepted sample it is ``FilterSettings.initial``.

:class:`MovingAverageFilter` is the on-line form (one sample at a time) and
:func:`filter_batch` the batch form. They give the same numbers bit for bit: both sum the
buffer from the oldest to the newest entry, starting from 0.0, with the same IEEE operations.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ga_nas.estimator.derive import series_order
from ga_nas.estimator.settings import FilterSettings


class MovingAverageFilter:
    """The on-line filter: ``update(mu_hat, mu_u_hat, reliable) -> (mu_filtered, accepted)``."""

    __slots__ = ("_buffer", "_threshold", "_value", "settings")

    def __init__(self, settings: FilterSettings | None = None) -> None:
        self.settings = settings or FilterSettings()
        self._threshold = self.settings.threshold
        self._buffer: deque[tuple[float, float]] = deque(maxlen=self.settings.length)
        self._value = float(self.settings.initial)

    @property
    def value(self) -> float:
        """The current filtered friction coefficient."""
        return self._value

    @property
    def n_buffered(self) -> int:
        """How many accepted estimates the buffer holds (at most ``settings.length``)."""
        return len(self._buffer)

    def reset(self) -> None:
        """Empty the buffer; the value returns to ``settings.initial``."""
        self._buffer.clear()
        self._value = float(self.settings.initial)

    def update(self, mu_hat: float, mu_u_hat: float, reliable: bool = True) -> tuple[float, bool]:
        """Offer one estimate; returns the filtered value and whether the estimate was accepted."""
        weight = abs(mu_u_hat)
        if not (reliable and weight > self._threshold):
            return self._value, False
        self._buffer.append((weight, weight * mu_hat))
        num = 0.0
        den = 0.0
        for w, wm in self._buffer:  # oldest first, as filter_batch adds
            num += wm
            den += w
        self._value = num / den
        return self._value, True


def filter_batch(
    mu_hat: np.ndarray,
    mu_u_hat: np.ndarray,
    reliable: np.ndarray | None = None,
    settings: FilterSettings | None = None,
    *,
    codes: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The filter over whole series at once: ``(mu_filtered, accepted)``, arrays of shape (n,).

    ``mu_hat``, ``mu_u_hat``: the estimates, in time order within each series; ``reliable``:
    the estimator's flag (all true if ``None``); ``codes``: an integer series label per row
    (the filter restarts for each series; rows of different series may interleave, e.g. four
    wheels per time step); ``None`` for a single series.
    """
    settings = settings or FilterSettings()
    mu_hat = np.asarray(mu_hat, dtype=np.float64)
    weight = np.abs(np.asarray(mu_u_hat, dtype=np.float64))
    n = mu_hat.shape[0]
    if weight.shape != (n,) or mu_hat.ndim != 1:
        raise ValueError(f"filter_batch: mu_hat {mu_hat.shape} and mu_u_hat {weight.shape} must be vectors of one length")
    ok = np.ones(n, dtype=bool) if reliable is None else np.asarray(reliable, dtype=bool)
    accepted = ok & (weight > settings.threshold)

    order, start = series_order(codes, n)
    acc_s = accepted if order is None else accepted[order]
    pos = np.flatnonzero(acc_s)  # accepted positions in series order
    m = pos.shape[0]
    w = weight[pos] if order is None else weight[order][pos]
    wm = w * (mu_hat[pos] if order is None else mu_hat[order][pos])
    # rank of each accepted sample within its series: buffer entries before it
    first_acc = np.searchsorted(pos, start[pos], side="left")
    rank = np.arange(m) - first_acc
    num = np.zeros(m)
    den = np.zeros(m)
    deepest = min(settings.length, int(rank.max()) + 1 if m else 0)
    for lag in range(deepest - 1, -1, -1):  # oldest buffer entry first
        if lag == 0:
            num += wm
            den += w
            continue
        take = rank >= lag
        shifted_wm = np.zeros(m)
        shifted_w = np.zeros(m)
        shifted_wm[lag:] = wm[:-lag]
        shifted_w[lag:] = w[:-lag]
        num += np.where(take, shifted_wm, 0.0)
        den += np.where(take, shifted_w, 0.0)
    value_at_acc = num / den if m else np.zeros(0)

    # every row: the value after the last accepted row of its series at or before it
    idx = np.full(n, -1, dtype=np.intp)
    idx[pos] = np.arange(m)
    last_row = np.maximum.accumulate(np.where(acc_s, np.arange(n), -1)) if n else idx
    found = last_row >= start
    last_acc = idx[np.maximum(last_row, 0)] if n else idx
    filtered_s = np.where(found, value_at_acc[np.maximum(last_acc, 0)] if m else 0.0, settings.initial)
    filtered_s = np.asarray(filtered_s, dtype=np.float64)
    if order is None:
        return filtered_s, accepted
    filtered = np.empty(n, dtype=np.float64)
    filtered[order] = filtered_s
    return filtered, accepted


__all__ = ["MovingAverageFilter", "filter_batch"]
