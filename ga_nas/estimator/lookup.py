"""The table look-up estimator of Pasterkamp (1997) Sec. 4.2: the baseline of the network.

**The table.** At a nominal load ``Fz0`` and zero camber a tyre model maps ``(alpha, mu)`` to
``(Fy, Mz)`` (Eq. 4.4); the table holds the inverse, ``(Fy, Mz) -> (alpha, mu)``, on a regular
grid of ``(Fy, Mz)``. It is filled as the thesis describes: the model is evaluated at regularly
spaced and at random inputs, each output lands on its nearest node (the node keeps the mean
``alpha`` and ``mu`` of its samples), remaining gaps inside the reachable region are filled by
interpolation from their neighbours, and nodes outside it take the value of the nearest filled
nodes (so the bilinear interpolation of a look-up is defined everywhere) but are marked as
outside the domain. ``mu`` in the table is the tyre's actual peak coefficient at ``Fz0``.

**The similarity method** (Eqs. 4.1-4.3) brings a measurement ``(Fy, Mz)`` at load ``Fz`` and
camber ``gamma`` to the nominal conditions at the same road friction, and the result back.
With ``r(Fz) = mu(Fz) / mu(Fz0)`` (the load dependence of the friction coefficient, the same
on every road), the stiffnesses ``C_Falpha(Fz)``, ``C_Malpha(Fz)`` and the camber shifts
``rF = C_Fgamma / C_Falpha``, ``rM = C_Mgamma / C_Malpha`` (ISO-W derivatives,
:func:`ga_nas.tyres.camber_equivalent_slip`)::

    s    = Fz0 / (r Fz)                                    (= mu0 Fz0 / (mu Fz))
    k    = s C_Falpha(Fz) / C_Falpha0                      (alpha_eq = k (alpha + rF gamma), Eq. 4.3)
    Fy_0 = s Fy                                            (Eq. 4.1)
    Mz_0 = s (C_Malpha0 / C_Malpha(Fz)) (C_Falpha(Fz) / C_Falpha0) Mz      (Eq. 4.2)

The table gives ``alpha_eq`` and ``mu_0`` at ``(Fy_0, Mz_0)``; then ``alpha = alpha_eq / k - rF
gamma`` and ``mu = r mu_0``. The aligning moment is shifted by the camber differently from the
side force (``alpha_Meq = alpha_eq + k (rM - rF) gamma``); the table stores ``dMz_0/dalpha``
(and ``dFy_0/dalpha``) too, and with camber ``Mz_0`` is moved to the side force's slip angle,
``Mz_0 += mean(dMz_0/dalpha) k (rF - rM) gamma`` (the mean slope over that step by Heun's rule,
from look-ups at both ends), before the table is read for the estimate.

The similarity method is exact for the brush model and approximate for real tyres (and the
Magic Formula), as the thesis remarks. Stiffnesses and ``r`` are tabulated over a range of
loads and interpolated linearly; a load outside that range is clamped and the row flagged.

Saved as one ``.npz`` file of plain arrays plus a JSON header (no pickle); see :meth:`save`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ga_nas.atomic import atomic_open
from ga_nas.errors import ConfigError, ModelFileError
from ga_nas.estimator.base import BaseFrictionEstimator
from ga_nas.estimator.settings import LookupSettings, ReliabilitySettings

#: Format identifier written into (and required from) a saved table.
TABLE_FORMAT = "ga-nas.lookup-table/1"
DEFAULT_NOMINAL_LOAD = 4000.0

_TABLE_ARRAYS = ("alpha", "mu", "slope_mz", "slope_fy", "count", "domain")
_LOAD_ARRAYS = ("loads", "mu_ratio", "C_Falpha", "C_Malpha", "C_Fgamma", "C_Mgamma")


class LookupTableEstimator(BaseFrictionEstimator):
    """``(Fy, Mz, Fz[, gamma]) -> (alpha, mu)`` by table look-up and the similarity method.

    Build it with :meth:`build` from a tyre model, or :meth:`load` a saved table. Its
    :meth:`predict` and :meth:`stream` are those of every estimator
    (:class:`~ga_nas.estimator.base.BaseFrictionEstimator`).

    Attributes:
        fy_axis, mz_axis: node coordinates [N], [N m] at nominal conditions, shapes (n_fy,), (n_mz,).
        table: ``alpha`` [rad], ``mu`` [-], ``slope_mz`` (dMz0/dalpha [N m/rad]), ``slope_fy``
            (dFy0/dalpha [N/rad]) of shape (n_fy, n_mz); ``count`` (samples per node) and
            ``domain`` (bool: inside the reachable region).
        load_table: ``loads`` [N] and at each ``mu_ratio``, ``C_Falpha``, ``C_Malpha``,
            ``C_Fgamma``, ``C_Mgamma``.
        nominal: ``Fz0`` [N], ``C_Falpha0``, ``C_Malpha0``.
        header: JSON-ready record (format, settings, tyre description, sizes).
    """

    gives = ("alpha", "mu")

    def __init__(
        self,
        fy_axis: np.ndarray,
        mz_axis: np.ndarray,
        table: Mapping[str, np.ndarray],
        load_table: Mapping[str, np.ndarray],
        header: Mapping[str, Any],
        *,
        reliability: ReliabilitySettings | None = None,
        source: str = "lookup table",
    ) -> None:
        super().__init__(reliability=reliability)
        self.source = source
        self.fy_axis = np.asarray(fy_axis, dtype=np.float64)
        self.mz_axis = np.asarray(mz_axis, dtype=np.float64)
        self.table = {k: np.asarray(table[k]) for k in _TABLE_ARRAYS}
        self.load_table = {k: np.asarray(load_table[k], dtype=np.float64) for k in _LOAD_ARRAYS}
        self.header = dict(header)
        self.settings = LookupSettings(**self.header["settings"])
        nominal = self.header["nominal"]
        self.Fz0 = float(nominal["Fz"])
        self.C_Falpha0 = float(nominal["C_Falpha"])
        self.C_Malpha0 = float(nominal["C_Malpha"])
        self.inputs = ("Fy", "Mz", "Fz", "gamma") if self.settings.camber else ("Fy", "Mz", "Fz")
        self._fy0, self._dfy = float(self.fy_axis[0]), float(self.fy_axis[1] - self.fy_axis[0])
        self._mz0, self._dmz = float(self.mz_axis[0]), float(self.mz_axis[1] - self.mz_axis[0])
        self._flat = {k: np.ascontiguousarray(self.table[k], dtype=np.float64).reshape(-1)
                      for k in ("alpha", "mu", "slope_mz", "slope_fy")}
        self._domain = np.ascontiguousarray(self.table["domain"], dtype=bool).reshape(-1)
        tyre = self.header.get("tyre")
        utilisation = tyre.get("utilisation") if isinstance(tyre, Mapping) else None
        self.utilisation = utilisation if utilisation in ("lateral", "resultant") else "lateral"

    # ------------------------------------------------------------------ building

    @classmethod
    def build(
        cls,
        tyre: Any,
        settings: LookupSettings | None = None,
        *,
        reliability: ReliabilitySettings | None = None,
    ) -> LookupTableEstimator:
        """Fill the table from a tyre model: a :class:`~ga_nas.tyres.TyreModel`, or a
        .tir spec for :meth:`MagicFormula.from_tir <ga_nas.tyres.MagicFormula.from_tir>`
        (``"builtin:tvd3"`` or a path)."""
        settings = settings or LookupSettings()
        model = _tyre_model(tyre)
        Fz0 = settings.nominal_load or _default_nominal_load(model)
        rng = np.random.default_rng(np.random.SeedSequence(settings.seed))
        a_max = settings.alpha_max
        f_lo, f_hi = settings.friction_min, settings.friction_max
        grid_a, grid_f = np.meshgrid(
            np.linspace(-a_max, a_max, settings.grid_alpha), np.linspace(f_lo, f_hi, settings.grid_friction)
        )
        alpha = np.concatenate([grid_a.ravel(), rng.uniform(-a_max, a_max, settings.n_random)])
        friction = np.concatenate([grid_f.ravel(), rng.uniform(f_lo, f_hi, settings.n_random)])
        out = model.evaluate(alpha, Fz0, friction=friction)
        h = 1e-4  # rad; central differences for dFy/dalpha, dMz/dalpha
        up = model.evaluate(alpha + h, Fz0, friction=friction)
        down = model.evaluate(alpha - h, Fz0, friction=friction)
        channels = {"alpha": alpha, "mu": out["mu"], "slope_mz": (up["Mz"] - down["Mz"]) / (2 * h),
                    "slope_fy": (up["Fy"] - down["Fy"]) / (2 * h)}
        fy_axis, mz_axis, table = _fill_table(out["Fy"], out["Mz"], channels, settings)

        lo, hi = settings.load_range
        load_lo, load_hi = lo * Fz0, hi * Fz0
        limits = getattr(model, "limits", None)
        if isinstance(limits, Mapping) and "Fz" in limits:  # stay inside the .tir file's load range
            load_lo, load_hi = max(load_lo, float(limits["Fz"][0])), min(load_hi, float(limits["Fz"][1]))
        loads = np.linspace(load_lo, load_hi, settings.load_points)
        stiff = model.stiffnesses(loads)
        stiff0 = model.stiffnesses(np.array([Fz0]))
        mu_at = model.evaluate(0.0, loads)["mu"]
        mu0 = float(model.evaluate(0.0, np.array([Fz0]))["mu"][0])
        load_table = {
            "loads": loads,
            "mu_ratio": mu_at / mu0,
            **{k: np.asarray(stiff[k], dtype=np.float64) for k in ("C_Falpha", "C_Malpha", "C_Fgamma", "C_Mgamma")},
        }
        describe = getattr(model, "describe", None)
        header = {
            "format": TABLE_FORMAT,
            "settings": settings.model_dump(mode="json"),
            "tyre": describe() if callable(describe) else {"kind": type(model).__name__},
            "nominal": {
                "Fz": Fz0,
                "mu": mu0,
                "C_Falpha": float(stiff0["C_Falpha"][0]),
                "C_Malpha": float(stiff0["C_Malpha"][0]),
            },
            "samples": int(alpha.size),
            "nodes": {"n_fy": settings.n_fy, "n_mz": settings.n_mz,
                      "filled": int((table["count"] > 0).sum()), "domain": int(table["domain"].sum())},
        }
        if header["nominal"]["C_Falpha"] >= 0 or header["nominal"]["C_Malpha"] <= 0:
            raise ConfigError(
                f"look-up table: the tyre's stiffnesses at {Fz0:g} N are C_Falpha = {header['nominal']['C_Falpha']:g}, "
                f"C_Malpha = {header['nominal']['C_Malpha']:g}; the similarity method needs C_Falpha < 0 < C_Malpha (ISO-W)"
            )
        return cls(fy_axis, mz_axis, table, load_table, _jsonable(header), reliability=reliability,
                   source=f"lookup table of {header['tyre'].get('tir', header['tyre'].get('kind', 'a tyre'))}")

    # ------------------------------------------------------------------ estimates

    def lookup(self, Fy0: np.ndarray, Mz0: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
        """Bilinear look-up at nominal conditions: ``({"alpha", "mu", "slope_mz", "slope_fy"},
        inside)`` for
        arrays ``Fy0`` [N], ``Mz0`` [N m] of shape (n,); ``inside``: within the grid and the
        nearest node in the domain."""
        n_fy, n_mz = self.fy_axis.size, self.mz_axis.size
        u = (Fy0 - self._fy0) / self._dfy
        v = (Mz0 - self._mz0) / self._dmz
        inside = (u >= 0) & (u <= n_fy - 1) & (v >= 0) & (v <= n_mz - 1)
        u = np.clip(u, 0.0, n_fy - 1.0)
        v = np.clip(v, 0.0, n_mz - 1.0)
        i = np.minimum(np.floor(u).astype(np.intp), n_fy - 2)
        j = np.minimum(np.floor(v).astype(np.intp), n_mz - 2)
        tu = u - i
        tv = v - j
        k00 = i * n_mz + j
        k10 = k00 + n_mz
        w00 = (1.0 - tu) * (1.0 - tv)
        w10 = tu * (1.0 - tv)
        w01 = (1.0 - tu) * tv
        w11 = tu * tv
        values = {}
        for name, flat in self._flat.items():
            values[name] = w00 * flat[k00] + w10 * flat[k10] + w01 * flat[k00 + 1] + w11 * flat[k10 + 1]
        nearest = np.rint(u).astype(np.intp) * n_mz + np.rint(v).astype(np.intp)
        inside &= self._domain[nearest]
        return values, inside

    def raw_estimates(self, signals: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
        Fy, Mz, Fz = signals[0], signals[1], signals[2]
        lt = self.load_table
        loads = lt["loads"]
        valid = (Fz >= loads[0]) & (Fz <= loads[-1])
        Fz_c = np.clip(Fz, loads[0], loads[-1])
        ratio = np.interp(Fz_c, loads, lt["mu_ratio"])
        c_fa = np.interp(Fz_c, loads, lt["C_Falpha"])
        c_ma = np.interp(Fz_c, loads, lt["C_Malpha"])
        s = self.Fz0 / (ratio * Fz_c)
        k = s * (c_fa / self.C_Falpha0)
        Fy0 = s * Fy
        Mz0 = s * (self.C_Malpha0 / c_ma) * (c_fa / self.C_Falpha0) * Mz
        if self.settings.camber:
            from ga_nas.tyres import camber_equivalent_slip

            gamma = signals[3]
            stiff = {"C_Falpha": c_fa, "C_Malpha": c_ma,
                     "C_Fgamma": np.interp(Fz_c, loads, lt["C_Fgamma"]),
                     "C_Mgamma": np.interp(Fz_c, loads, lt["C_Mgamma"])}
            # delta = alpha_Feq - alpha_Meq at nominal conditions; the measured Mz0 belongs to
            # alpha_Meq, the table point to alpha_Feq: Mz0(alpha_Feq) = Mz0 + mean slope * delta
            # (Heun: the slope at alpha_Meq, whose Fy0 is Fy0 - dFy0/dalpha delta, and at the
            # predicted alpha_Feq)
            zero = np.zeros_like(gamma)
            shift_f, shift_m = camber_equivalent_slip(zero, gamma, stiff)
            delta = k * (shift_f - shift_m)
            first, _ = self.lookup(Fy0, Mz0)
            at_m, _ = self.lookup(Fy0 - first["slope_fy"] * delta, Mz0)
            predicted, _ = self.lookup(Fy0, Mz0 + at_m["slope_mz"] * delta)
            Mz0 = Mz0 + 0.5 * (at_m["slope_mz"] + predicted["slope_mz"]) * delta
            values, inside = self.lookup(Fy0, Mz0)
            alpha = camber_equivalent_slip(values["alpha"] / k, -gamma, stiff)[0]
        else:
            values, inside = self.lookup(Fy0, Mz0)
            alpha = values["alpha"] / k
        return {"alpha": alpha, "mu": values["mu"] * ratio, "valid": valid & inside}

    # ------------------------------------------------------------------ persistence

    def save(self, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
        """Write the table to ``path`` (``.npz``): arrays ``fy_axis``, ``mz_axis``, the table
        arrays (``alpha``, ``mu``, ``slope``, ``count``, ``domain``), the load table and
        ``header`` (UTF-8 JSON bytes). Atomic; refuses an existing file unless ``overwrite``."""
        from ga_nas.errors import OutputExistsError, option

        path = Path(path)
        if path.suffix != ".npz":
            raise ConfigError(f"{path}: a look-up table is saved as a .npz file")
        if path.exists() and not overwrite:
            raise OutputExistsError(f"{path}: exists; use {option('overwrite')} to replace it")
        arrays = {
            "fy_axis": self.fy_axis,
            "mz_axis": self.mz_axis,
            **{f"table_{k}": v for k, v in self.table.items()},
            **{f"load_{k}": v for k, v in self.load_table.items()},
            "header": np.frombuffer(json.dumps(self.header, allow_nan=False).encode("utf-8"), dtype=np.uint8),
        }
        with atomic_open(path, "wb", encoding=None) as fh:
            np.savez(fh, **arrays)
        return path

    @classmethod
    def load(
        cls, path: str | os.PathLike[str], *, reliability: ReliabilitySettings | None = None
    ) -> LookupTableEstimator:
        """Read a table written by :meth:`save`; :class:`ModelFileError` naming the file and the
        entry for anything missing or inconsistent (never unpickles)."""
        path = Path(path)
        if not path.is_file():
            raise ModelFileError(f"{path}: no such look-up table file")
        try:
            with np.load(path, allow_pickle=False) as npz:
                data = {k: npz[k] for k in npz.files}
        except (OSError, ValueError) as exc:
            raise ModelFileError(f"{path}: not a readable .npz look-up table ({exc})") from None
        if "header" not in data:
            raise ModelFileError(f"{path}: missing entry 'header' (not a ga-nas look-up table)")
        try:
            header = json.loads(data["header"].tobytes().decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ModelFileError(f"{path}: entry 'header' is not valid JSON ({exc})") from None
        if not isinstance(header, dict) or header.get("format") != TABLE_FORMAT:
            got = header.get("format") if isinstance(header, dict) else None
            raise ModelFileError(f"{path}: header.format is {got!r}; this ga-nas reads {TABLE_FORMAT!r}")
        for key in ("settings", "nominal"):
            if not isinstance(header.get(key), dict):
                raise ModelFileError(f"{path}: header.{key} missing or not an object")
        needed = ["fy_axis", "mz_axis", *(f"table_{k}" for k in _TABLE_ARRAYS), *(f"load_{k}" for k in _LOAD_ARRAYS)]
        missing = [k for k in needed if k not in data]
        if missing:
            raise ModelFileError(f"{path}: missing entr{'ies' if len(missing) > 1 else 'y'} {', '.join(missing)}")
        fy, mz = data["fy_axis"], data["mz_axis"]
        shape = (fy.size, mz.size)
        if fy.ndim != 1 or mz.ndim != 1 or fy.size < 2 or mz.size < 2:
            raise ModelFileError(f"{path}: fy_axis and mz_axis must be vectors of at least 2 nodes")
        for axis, name in ((fy, "fy_axis"), (mz, "mz_axis")):
            steps = np.diff(axis)
            if not (np.all(np.isfinite(axis)) and np.all(steps > 0) and np.allclose(steps, steps[0], rtol=1e-9)):
                raise ModelFileError(f"{path}: {name} must be finite, increasing and evenly spaced")
        for k in _TABLE_ARRAYS:
            arr = data[f"table_{k}"]
            if arr.shape != shape:
                raise ModelFileError(f"{path}: table_{k} has shape {arr.shape}, expected {shape}")
            if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
                raise ModelFileError(f"{path}: table_{k} holds non-finite values")
        loads = data["load_loads"]
        for k in _LOAD_ARRAYS:
            arr = data[f"load_{k}"]
            if arr.shape != loads.shape or loads.ndim != 1 or loads.size < 2 or not np.all(np.isfinite(arr)):
                raise ModelFileError(f"{path}: load_{k} must be a finite vector like load_loads {loads.shape}")
        if not np.all(np.diff(loads) > 0):
            raise ModelFileError(f"{path}: load_loads must be increasing")
        try:
            LookupSettings(**header["settings"])
            nominal = {k: float(header["nominal"][k]) for k in ("Fz", "C_Falpha", "C_Malpha")}
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{path}: header.settings or header.nominal is invalid ({exc})") from None
        if not (nominal["Fz"] > 0 and nominal["C_Falpha"] < 0 < nominal["C_Malpha"]):
            raise ModelFileError(f"{path}: header.nominal {nominal} must have Fz > 0 and C_Falpha < 0 < C_Malpha")
        table = {k: data[f"table_{k}"] for k in _TABLE_ARRAYS}
        load_table = {k: data[f"load_{k}"] for k in _LOAD_ARRAYS}
        return cls(fy, mz, table, load_table, header, reliability=reliability, source=str(path))

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "tyre": self.header.get("tyre"), "nominal": self.header.get("nominal"),
                "nodes": self.header.get("nodes")}


# --------------------------------------------------------------------------- filling


def _fill_table(
    Fy: np.ndarray, Mz: np.ndarray, channels: Mapping[str, np.ndarray], settings: LookupSettings
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Bin the samples onto the nearest nodes, fill gaps, extrapolate (see the module docstring)."""
    n_fy, n_mz = settings.n_fy, settings.n_mz
    if not (Fy.max() > Fy.min() and Mz.max() > Mz.min()):
        raise ConfigError("look-up table: the tyre's Fy and Mz do not vary over the inputs; widen alpha_max")
    fy_axis = np.linspace(Fy.min(), Fy.max(), n_fy)
    mz_axis = np.linspace(Mz.min(), Mz.max(), n_mz)
    i = np.rint((Fy - fy_axis[0]) / (fy_axis[1] - fy_axis[0])).astype(np.intp)
    j = np.rint((Mz - mz_axis[0]) / (mz_axis[1] - mz_axis[0])).astype(np.intp)
    flat = np.clip(i, 0, n_fy - 1) * n_mz + np.clip(j, 0, n_mz - 1)
    size = n_fy * n_mz
    count = np.bincount(flat, minlength=size).reshape(n_fy, n_mz)
    values = np.stack([
        np.bincount(flat, weights=w, minlength=size).reshape(n_fy, n_mz) for w in channels.values()
    ])
    filled = count > 0
    values[:, filled] /= count[filled]
    for _ in range(settings.gap_sweeps):
        values, filled, changed = _grow(values, filled, settings.gap_min_neighbours)
        if not changed:
            break
    domain = filled.copy()
    while not filled.all():
        values, filled, changed = _grow(values, filled, 1)
        if not changed:  # pragma: no cover - cannot happen with at least one filled node
            raise RuntimeError("look-up table: no node could be filled")
    table = {name: values[c] for c, name in enumerate(channels)}
    table.update(count=count.astype(np.int64), domain=domain)
    return fy_axis, mz_axis, table


def _grow(values: np.ndarray, filled: np.ndarray, min_neighbours: int) -> tuple[np.ndarray, np.ndarray, bool]:
    """Give every empty node with at least ``min_neighbours`` filled neighbours (of 8) their mean."""
    c, nx, ny = values.shape
    pv = np.zeros((c, nx + 2, ny + 2))
    pf = np.zeros((nx + 2, ny + 2))
    pv[:, 1:-1, 1:-1] = np.where(filled, values, 0.0)
    pf[1:-1, 1:-1] = filled
    total = np.zeros((c, nx, ny))
    n = np.zeros((nx, ny))
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di == 0 and dj == 0:
                continue
            total += pv[:, 1 + di : nx + 1 + di, 1 + dj : ny + 1 + dj]
            n += pf[1 + di : nx + 1 + di, 1 + dj : ny + 1 + dj]
    new = ~filled & (n >= min_neighbours)
    if not new.any():
        return values, filled, False
    values = values.copy()
    values[:, new] = total[:, new] / n[new]
    return values, filled | new, True


def _tyre_model(tyre: Any) -> Any:
    if isinstance(tyre, str | os.PathLike):
        from ga_nas.tyres import MagicFormula

        return MagicFormula.from_tir(tyre)
    if not (callable(getattr(tyre, "evaluate", None)) and callable(getattr(tyre, "stiffnesses", None))):
        raise ConfigError(f"look-up table: {tyre!r} is not a tyre model (needs evaluate and stiffnesses)")
    return tyre


def _default_nominal_load(model: Any) -> float:
    coefficients = getattr(model, "coefficients", None)
    if isinstance(coefficients, Mapping) and coefficients.get("FNOMIN"):
        return float(coefficients["FNOMIN"])
    return DEFAULT_NOMINAL_LOAD


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


__all__ = ["DEFAULT_NOMINAL_LOAD", "TABLE_FORMAT", "LookupTableEstimator"]
