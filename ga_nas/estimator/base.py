"""What every friction estimator shares: reading signals, deriving the estimates, the fallback
of unreliable rows, the filter, and the on-line stream.

A concrete estimator (the network, :class:`~ga_nas.estimator.FrictionEstimator`; the table,
:class:`~ga_nas.estimator.LookupTableEstimator`) says which signals it reads (``inputs``) and
what it estimates (``gives``: ``alpha`` and ``mu`` and/or ``mu_u``), and implements one method,
:meth:`BaseFrictionEstimator.raw_estimates`; the base class does the rest, identically for all.

Outputs (:meth:`~BaseFrictionEstimator.predict`, one row per input row, same index):

============ ====== =============================================================================
column       unit   meaning
============ ====== =============================================================================
alpha_hat    rad    estimated side slip angle
mu_u_hat     \\-     estimated utilised friction (where derived: the sign of ``Fy``)
mu_hat       \\-     estimated friction coefficient (a fallback where not reliable, see below)
reliable     bool   the row passes :class:`~ga_nas.estimator.settings.ReliabilitySettings`
mu_filtered  \\-     with a filter: the weighted moving average of Sec. 5.4.4
accepted     bool   with a filter: the row entered the filter's buffer
============ ====== =============================================================================

Series: rows are taken in their order within each series; with ``series="auto"`` the label
columns ``manoeuvre`` and ``wheel`` that the frame has define the series (e.g. four wheels
per time step, several manoeuvres one after another), and the fallback and the filter restart
for each. ``series=()`` treats the frame as one series.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from ga_nas.columns import COLUMNS, DERIVED, base_columns
from ga_nas.columns import derive as derive_signal
from ga_nas.errors import DataError
from ga_nas.estimator.derive import (
    FORCE_SIGNALS,
    candidates,
    derive_one,
    finish,
    last_where,
    missing_force_message,
    reads_forces,
)
from ga_nas.estimator.filtering import MovingAverageFilter, filter_batch
from ga_nas.estimator.settings import FilterSettings, ReliabilitySettings

#: Output columns of every estimator, and the two a filter adds.
ESTIMATE_COLUMNS: tuple[str, ...] = ("alpha_hat", "mu_u_hat", "mu_hat", "reliable")
FILTER_COLUMNS: tuple[str, ...] = ("mu_filtered", "accepted")
#: Label columns that define independent series when ``series="auto"``.
SERIES_COLUMNS: tuple[str, ...] = ("manoeuvre", "wheel")
#: Signals the derivation reads besides the estimator's inputs where the estimator lacks ``mu``
#: or ``mu_u`` (Fx is 0 where absent); an estimator that gives both reads none.
DERIVATION_SIGNALS: tuple[str, ...] = FORCE_SIGNALS


class Estimate(NamedTuple):
    """One sample's estimates (see the module docstring); without a filter ``mu_filtered`` is
    ``mu_hat`` and ``accepted`` is false."""

    alpha_hat: float
    mu_u_hat: float
    mu_hat: float
    reliable: bool
    mu_filtered: float
    accepted: bool


SeriesSpec = str | Sequence[str] | None


class BaseFrictionEstimator(ABC):
    """Base class of the friction estimators (see the module docstring).

    Subclasses set ``inputs`` (signal columns, in the order :meth:`raw_estimates` receives
    them), ``gives`` (a subset of ``alpha, mu, mu_u`` with ``alpha`` and at least one of the
    others) and ``source`` (a path or name for messages), and implement :meth:`raw_estimates`;
    :meth:`raw_estimate_one` may be overridden with a faster path that returns the same numbers.
    An estimator that estimates forces itself (two networks in series) names them in
    ``provides`` and returns them from :meth:`raw_estimates` under those names: they stand in
    for the measured ones in the derivation and the reliability test.
    """

    inputs: tuple[str, ...]
    gives: tuple[str, ...]
    source: str
    reliability: ReliabilitySettings
    #: How ``mu`` and ``mu_u`` relate (:data:`ga_nas.tyres.base.UTILISATIONS`): ``lateral``
    #: (Eq. 3.22, ``mu_u = Fy / (mu Fz)``, ``Fx`` is not used) or ``resultant`` (``hypot(Fx, Fy)``).
    #: It must be the definition the estimator was made with; subclasses set it.
    utilisation: str = "lateral"
    #: Force signals (of :data:`~ga_nas.estimator.derive.FORCE_SIGNALS` and ``Fx``) the estimator
    #: estimates itself; they are not read from the data.
    provides: tuple[str, ...] = ()

    def __init__(self, *, reliability: ReliabilitySettings | None = None) -> None:
        self.reliability = reliability or ReliabilitySettings()

    # ------------------------------------------------------------------ for subclasses

    @abstractmethod
    def raw_estimates(self, signals: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
        """The estimator's own outputs for the signals ``inputs`` (one float64 vector of shape
        (n,) each, finite): ``{"alpha": ..., "mu" and/or "mu_u": ...}``, and optionally
        ``"valid"`` (bool, shape (n,)) where the estimator knows it is outside its range."""

    def raw_estimate_one(self, values: Sequence[float]) -> tuple[dict[str, float], bool]:
        """One sample: ``(outputs, valid)``; equal bit for bit to the batch row. This default
        runs :meth:`raw_estimates` on vectors of length 1."""
        raw = self.raw_estimates([np.array([v], dtype=np.float64) for v in values])
        valid = raw.pop("valid", None)
        return {k: float(v[0]) for k, v in raw.items()}, bool(True if valid is None else valid[0])

    def check_inputs(self, signals: Mapping[str, np.ndarray], data_name: str) -> None:
        """Called by :meth:`predict` with the signals it estimates from; an estimator that knows
        its valid range warns here (the network: :mod:`ga_nas.models.ranges`). Nothing by default."""
        return None

    def describe(self) -> dict[str, Any]:
        """JSON-ready summary: kind, source, inputs, outputs."""
        return {"kind": type(self).__name__, "source": self.source, "inputs": list(self.inputs),
                "gives": list(self.gives), "utilisation": self.utilisation}

    # ------------------------------------------------------------------ signals

    @property
    def force_signals(self) -> tuple[str, ...]:
        """The force signals the derivation of ``mu`` or ``mu_u`` reads from the data: ``Fy``
        and ``Fz`` where the estimator lacks ``mu`` or ``mu_u`` (``Fx`` too where present, for the
        ``resultant`` utilisation), none where it gives both or estimates them itself."""
        if not reads_forces(self.gives):
            return ()
        return tuple(s for s in FORCE_SIGNALS if s not in self.provides)

    @property
    def required_columns(self) -> tuple[str, ...]:
        """The columns a frame (or sample) must have: the inputs (the measured signals a derived
        input such as ``Fy_Fz`` is computed from), then :attr:`force_signals`."""
        return tuple(dict.fromkeys((*base_columns(self.inputs), *self.force_signals)))

    def missing_columns_message(self, columns: Sequence[str], data_name: str, *, what: str = "column") -> str | None:
        """Why data with ``columns`` cannot be estimated from (``None`` if it can): the missing
        signals, and for force signals why the estimator needs them. ``what``: ``column`` (a
        frame) or ``signal`` (one sample)."""
        missing = [c for c in self.required_columns if c not in columns]
        if not missing:
            return None
        forces = [c for c in missing if c in self.force_signals and c not in base_columns(self.inputs)]
        why = f"; {missing_force_message(self.gives, forces)}" if forces else ""
        holder = "data" if what == "column" else "sample"
        return (f"{data_name}: missing {what}{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))} "
                f"that the estimator {self.source} needs (it reads {', '.join(self.required_columns)}){why}; "
                f"the {holder} has {', '.join(map(str, columns)) or 'none'}")

    def _reads_fx(self, columns: Sequence[str]) -> bool:
        return bool(self.force_signals) and "Fx" not in self.provides and "Fx" in columns

    def _signals(self, frame: pd.DataFrame, data_name: str) -> dict[str, np.ndarray]:
        signals = self._measured(frame, data_name)
        for name in self.inputs:
            if name in DERIVED:
                try:
                    signals[name] = derive_signal(name, signals)
                except DataError as exc:
                    raise DataError(f"{data_name}: {exc.raw_message}") from None
        return signals

    def _measured(self, frame: pd.DataFrame, data_name: str) -> dict[str, np.ndarray]:
        problem = self.missing_columns_message(list(frame.columns), data_name)
        if problem:
            raise DataError(problem)
        names = list(dict.fromkeys([*self.required_columns, *(["Fx"] if self._reads_fx(frame.columns) else [])]))
        signals: dict[str, np.ndarray] = {}
        for name in names:
            col = frame[name]
            if pd.api.types.is_bool_dtype(col) or not pd.api.types.is_numeric_dtype(col):
                raise DataError(f"{data_name}: column {name!r} must be numeric; it holds {col.dtype} values")
            arr = col.to_numpy(dtype=np.float64, na_value=np.nan)
            bad = ~np.isfinite(arr)
            if bad.any():
                row = int(np.flatnonzero(bad)[0])
                raise DataError(
                    f"{data_name}: column {name!r} must hold finite numbers; {int(bad.sum())} are NaN or inf, "
                    f"first at row {row}: {arr[row]}"
                )
            signals[name] = np.ascontiguousarray(arr)
        return signals

    # ------------------------------------------------------------------ batch

    def predict(
        self,
        frame: pd.DataFrame,
        *,
        filter: FilterSettings | None = None,
        series: SeriesSpec = "auto",
        data_name: str = "data",
    ) -> pd.DataFrame:
        """Estimates for every row of ``frame`` (columns of the module docstring; same index).

        ``frame``: signals named as in :mod:`ga_nas.columns` (SI units), at least
        :attr:`required_columns`; rows in time order within each series. ``filter``: run the
        moving-average filter too (``None``: no filter columns). ``series``: ``"auto"``, a list
        of label columns, or ``()``/``None`` for one series. ``data_name`` names the data in
        error messages. Raises :class:`DataError` for a missing, non-numeric or non-finite column,
        :class:`TypeError` for a ``frame`` that is not a DataFrame.
        """
        if not isinstance(frame, pd.DataFrame):
            raise TypeError(
                f"{type(self).__name__}.predict: frame must be a pandas DataFrame with the columns "
                f"{', '.join(self.required_columns)} (one row per sample); got {type(frame).__name__} "
                "(for one sample use stream().update({...}))"
            )
        signals = self._signals(frame, data_name)
        self.check_inputs(signals, data_name)
        codes = series_codes(frame, series, data_name)
        columns = self._estimate_arrays(signals, codes, filter)
        return pd.DataFrame(columns, index=frame.index)

    def _estimate_arrays(
        self, signals: Mapping[str, np.ndarray], codes: np.ndarray | None, filter: FilterSettings | None
    ) -> dict[str, np.ndarray]:
        raw = self.raw_estimates([signals[name] for name in self.inputs])
        valid = raw.pop("valid", None)
        forces = {**signals, **{name: raw.pop(name) for name in self.provides}}
        Fx = Fy = Fz = None
        if reads_forces(self.gives):
            Fy, Fz = forces["Fy"], forces["Fz"]
            # lateral (Eq. 3.22): the planar force is Fy alone (sqrt(Fy * Fy) == |Fy| exactly)
            resultant = self.utilisation == "resultant" and "Fx" in forces
            Fx = forces["Fx"] if resultant else np.zeros_like(Fy)
        cand = candidates(raw, Fx, Fy, Fz, self.reliability, valid)
        fallback = last_where(cand.reliable, cand.mu, self.reliability.initial_mu, codes)
        out = finish(cand, fallback)
        if filter is not None:
            out["mu_filtered"], out["accepted"] = filter_batch(
                out["mu_hat"], out["mu_u_hat"], out["reliable"], filter, codes=codes
            )
        return out

    # ------------------------------------------------------------------ on-line

    def stream(self, *, filter: FilterSettings | None = None) -> EstimateStream:
        """An on-line estimator for one series: ``stream.update(sample) -> Estimate``."""
        return EstimateStream(self, filter)


class EstimateStream:
    """One series of samples, estimated one at a time (see :meth:`update`).

    ``update`` gives exactly the numbers that :meth:`BaseFrictionEstimator.predict` gives for
    the same rows in the same order (with the same filter settings).
    """

    def __init__(self, estimator: BaseFrictionEstimator, filter: FilterSettings | None = None) -> None:
        self.estimator = estimator
        self.filter = MovingAverageFilter(filter) if filter is not None else None
        self._inputs = estimator.inputs
        self._limits = estimator.reliability
        self._required = estimator.required_columns
        self._last_reliable_mu = self._limits.initial_mu
        self._forces = reads_forces(estimator.gives)

    def reset(self) -> None:
        """Start a new series: forget the last reliable value and empty the filter."""
        self._last_reliable_mu = self._limits.initial_mu
        if self.filter is not None:
            self.filter.reset()

    def update(self, sample: Mapping[str, float]) -> Estimate:
        """Estimate one sample: a mapping of signal names to values (SI units) holding at least
        ``estimator.required_columns``; ``Fx`` is 0 if absent. Raises :class:`DataError` for a
        missing or non-finite signal."""
        values, measured = self._read(sample)
        raw, valid = self.estimator.raw_estimate_one(values)
        forces = {**measured, **{name: raw.pop(name) for name in self.estimator.provides}}
        Fx = Fy = Fz = None
        if self._forces:
            Fy, Fz = forces["Fy"], forces["Fz"]
            resultant = self.estimator.utilisation == "resultant"
            Fx = forces.get("Fx", 0.0) if resultant else 0.0
        alpha_hat, mu_u_hat, mu_hat, reliable = derive_one(
            raw, Fx, Fy, Fz, self._limits, self._last_reliable_mu, valid
        )
        if reliable:
            self._last_reliable_mu = mu_hat
        if self.filter is None:
            return Estimate(alpha_hat, mu_u_hat, mu_hat, reliable, mu_hat, False)
        mu_filtered, accepted = self.filter.update(mu_hat, mu_u_hat, reliable)
        return Estimate(alpha_hat, mu_u_hat, mu_hat, reliable, mu_filtered, accepted)

    def _read(self, sample: Mapping[str, float]) -> tuple[list[float], dict[str, float]]:
        """The inputs' values and the measured force signals of one sample, checked."""
        est = self.estimator
        force_names = [*est.force_signals, *(["Fx"] if self._forces and est._reads_fx(list(sample)) else [])]
        try:
            values = [float(sample[name]) if name not in DERIVED else _derive_one(name, sample) for name in self._inputs]
            measured = {name: float(sample[name]) for name in force_names}
        except KeyError as exc:
            problem = est.missing_columns_message(list(sample), "sample", what="signal")
            raise DataError(problem or f"sample: missing signal {exc.args[0]!r} (the estimator {est.source} "
                                       f"reads {', '.join(self._required)})") from None
        except (TypeError, ValueError):
            bad = {k: sample.get(k) for k in (*self._required, "Fx") if k in sample}
            raise DataError(f"sample: signals must be numbers; got {bad}") from None
        for name, v in (*measured.items(), *zip(self._inputs, values, strict=True)):
            if not math.isfinite(v):
                raise DataError(f"sample: signal {name!r} must be finite; got {v}")
        return values, measured


def _derive_one(name: str, sample: Mapping[str, float]) -> float:
    numerator, load = DERIVED[name]
    Fz = float(sample[load])
    if not Fz > 0:
        raise DataError(f"sample: {name} = {numerator} / {load} needs {load} > 0; got {Fz}")
    return float(sample[numerator]) / Fz


def series_codes(frame: pd.DataFrame, series: SeriesSpec, data_name: str = "data") -> np.ndarray | None:
    """An integer series label per row (``None``: one series); see :meth:`BaseFrictionEstimator.predict`."""
    if series is None:
        return None
    if isinstance(series, str):
        if series != "auto":
            names = [series]
        else:
            names = [c for c in SERIES_COLUMNS if c in frame.columns]
    else:
        names = list(series)
    if not names:
        return None
    missing = [c for c in names if c not in frame.columns]
    if missing:
        raise DataError(f"{data_name}: series column{'s' if len(missing) > 1 else ''} "
                        f"{', '.join(map(repr, missing))} not in the data")
    if len(names) == 1:
        codes, _ = pd.factorize(frame[names[0]], use_na_sentinel=False)
    else:
        codes = frame.groupby(names, sort=False, dropna=False).ngroup().to_numpy()
    return np.asarray(codes, dtype=np.intp)


def check_signal_unit(name: str, unit: str, where: str) -> str | None:
    """A message if ``name`` is not a known column or ``unit`` is not its unit (else ``None``)."""
    col = COLUMNS.get(name)
    if col is None:
        return f"{where} {name!r} is not a known signal (known: {', '.join(COLUMNS)})"
    if unit != col.unit:
        return f"{where} {name!r} has unit {unit!r}, but ga-nas measures {name} in {col.unit!r}"
    return None


__all__ = [
    "DERIVATION_SIGNALS",
    "ESTIMATE_COLUMNS",
    "FILTER_COLUMNS",
    "SERIES_COLUMNS",
    "BaseFrictionEstimator",
    "Estimate",
    "EstimateStream",
    "check_signal_unit",
    "series_codes",
]
