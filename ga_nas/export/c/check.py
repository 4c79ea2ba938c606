"""The generated C against the Python estimator: compile, run a driver on a data file, compare
with :meth:`ga_nas.estimator.FrictionEstimator.stream` sample by sample.

Each series of the data (``manoeuvre``/``wheel``, as ``ga-nas estimate`` takes them) starts a
fresh state in C and a fresh stream in Python. Reported: the largest absolute difference of
``alpha_hat, mu_u_hat, mu_hat, mu_filtered``; of the network outputs, absolute and relative to
the output's largest magnitude on the data; the samples whose ``reliable`` or ``accepted`` flag
differs, and how many of those sit at a threshold (the test's quantity, computed from either
side's network outputs, falls on different sides of it); with labels (``mu``, ``split``) the
mean ``|mu_filtered - mu|`` of both per split. The targets (:data:`TARGETS`) per precision:

- ``double``: outputs within 1e-12, every flag equal;
- ``float``: network outputs within 1e-5 relative, every differing flag at a threshold;
- ``q15``/``q31``: network outputs within the stated bounds where the inputs are inside the
  saturation range, and the test error of the filtered mu within 0.002 of Python's.
"""

from __future__ import annotations

import subprocess
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.errors import DataError
from ga_nas.export.c.compile import DRIVER_FIELDS, compile_c, driver_source
from ga_nas.export.c.emit import GeneratedC
from ga_nas.export.c.plan import EstimatorPlan

ESTIMATES: tuple[str, ...] = ("alpha_hat", "mu_u_hat", "mu_hat", "mu_filtered")
FLAGS: tuple[str, ...] = ("reliable", "accepted")
#: The targets of issue 21.
TARGETS: dict[str, float] = {"double_abs": 1e-12, "float_rel": 1e-5, "fixed_test_error": 0.002}


@dataclass(frozen=True)
class CheckReport:
    """What :func:`check_generated` found (see the module docstring)."""

    data: str
    rows: int
    series: int
    precision: str
    command: tuple[str, ...]
    max_abs: dict[str, float]
    net_max_abs: dict[str, float]
    net_max_rel: dict[str, float]
    flag_mismatches: dict[str, int]
    flags_at_threshold: dict[str, int]
    filtered_error: dict[str, dict[str, float]] = field(default_factory=dict)
    net_bounds: dict[str, float] = field(default_factory=dict)
    rows_outside_range: int = 0
    c_seconds: float = 0.0
    python_seconds: float = 0.0

    @property
    def verdicts(self) -> list[tuple[str, bool]]:
        """``(what, met)`` for each target of the precision."""
        if self.precision == "double":
            worst = max(self.max_abs.values())
            return [(f"estimates within {TARGETS['double_abs']:g} (largest {worst:.3g})", worst <= TARGETS["double_abs"]),
                    (f"flags equal ({sum(self.flag_mismatches.values())} differ)", not any(self.flag_mismatches.values()))]
        if self.precision == "float":
            worst = max(self.net_max_rel.values())
            odd = sum(self.flag_mismatches.values()) - sum(self.flags_at_threshold.values())
            return [(f"network outputs within {TARGETS['float_rel']:g} relative (largest {worst:.3g})",
                     worst <= TARGETS["float_rel"]),
                    (f"every differing flag at a threshold ({odd} not)", odd == 0)]
        out = [(f"network outputs within the stated bounds ({self.rows_outside_range} rows outside the input range "
                "not counted)", all(self.net_max_abs[k] <= self.net_bounds[k] for k in self.net_bounds))]
        test = self.filtered_error.get("test")
        if test is not None:
            delta = abs(test["c"] - test["python"])
            out.append((f"test error of mu_filtered within {TARGETS['fixed_test_error']:g} of Python's "
                        f"(difference {delta:.3g})", delta <= TARGETS["fixed_test_error"]))
        return out

    @property
    def passed(self) -> bool:
        return all(ok for _, ok in self.verdicts)

    def to_dict(self) -> dict[str, Any]:
        return {
            "data": self.data, "rows": self.rows, "series": self.series, "precision": self.precision,
            "command": list(self.command), "max_abs": self.max_abs, "net_max_abs": self.net_max_abs,
            "net_max_rel": self.net_max_rel, "flag_mismatches": self.flag_mismatches,
            "flags_at_threshold": self.flags_at_threshold, "filtered_error": self.filtered_error,
            "net_bounds": self.net_bounds, "rows_outside_range": self.rows_outside_range,
            "c_seconds": self.c_seconds, "python_seconds": self.python_seconds,
            "verdicts": [{"target": what, "met": ok} for what, ok in self.verdicts], "passed": self.passed,
        }


def check_generated(
    generated: GeneratedC, plan: EstimatorPlan, estimator: Any, data: str | Path, *, filter: Any,
    frame: pd.DataFrame | None = None,
) -> CheckReport:
    """Compile ``generated``, run it on the data file ``data`` (or ``frame``, named ``data``),
    and compare with ``estimator.stream(filter=filter)`` (see the module docstring)."""
    from ga_nas.datasets.io import read_dataset
    from ga_nas.estimator.base import series_codes

    signal_names = [s.name for s in plan.signals]
    if frame is None:
        frame = read_dataset(data, columns=list(estimator.required_columns)).frame
    frame = frame.reset_index(drop=True)
    codes = series_codes(frame, "auto", str(data))
    codes = np.zeros(len(frame), dtype=np.intp) if codes is None else codes
    order = np.argsort(codes, kind="stable")
    ordered = frame.iloc[order].reset_index(drop=True)
    starts = np.r_[True, codes[order][1:] != codes[order][:-1]] if len(frame) else np.zeros(0, dtype=bool)
    inputs = np.column_stack([_signal(ordered, n) for n in signal_names])
    t0 = time.perf_counter()
    python = _python_stream(estimator, filter, ordered, starts, str(data))
    python_seconds = time.perf_counter() - t0
    with tempfile.TemporaryDirectory(prefix="ga-nas-c-check-") as tmp:
        c_out, command, c_seconds = _run_driver(generated, Path(tmp), np.column_stack([starts, inputs]))
    status = c_out[:, 0]
    if np.any(status != 0):
        row = int(np.flatnonzero(status != 0)[0])
        raise DataError(f"{data}: the C estimator refused sample {int(order[row])} with status {int(status[row])}, "
                        "which the Python estimator took")
    c = {name: c_out[:, i] for i, name in enumerate(DRIVER_FIELDS)}
    n_net = c_out.shape[1] - len(DRIVER_FIELDS)
    c_net = c_out[:, len(DRIVER_FIELDS):]
    net_names = [o for net in plan.networks for o in net.outputs]
    assert n_net == len(net_names)
    derived = python["_derived"]
    py_net = estimator.forward_pass.forward([derived[n] if n in derived else _signal(ordered, n)
                                             for n in estimator.inputs])
    return _report(plan, generated, data, ordered, starts, python, c, py_net, c_net, net_names, command,
                   c_seconds, python_seconds)


def _signal(frame: pd.DataFrame, name: str) -> np.ndarray:
    if name not in frame.columns:
        if name == "Fx":
            return np.zeros(len(frame))
        raise DataError(f"data: missing column {name!r}")
    return frame[name].to_numpy(dtype=np.float64)


def _python_stream(estimator: Any, filter: Any, frame: pd.DataFrame, starts: np.ndarray, data: str) -> dict[str, Any]:
    from ga_nas.columns import DERIVED, derive

    columns = list(dict.fromkeys([*estimator.required_columns, *(["Fx"] if "Fx" in frame.columns else [])]))
    records = frame[columns].to_dict("records")
    stream = estimator.stream(filter=filter)
    estimates = []
    for start, sample in zip(starts, records, strict=True):
        if start:
            stream.reset()
        estimates.append(stream.update(sample))
    table = np.array(estimates, dtype=np.float64).reshape(len(records), -1)
    fields = type(estimates[0])._fields if estimates else ()
    out = {name: table[:, fields.index(name)] if estimates else np.zeros(0) for name in (*ESTIMATES, *FLAGS)}
    derived = {n: derive(n, frame) for n in estimator.inputs if n in DERIVED}
    return {**out, "_derived": derived}


def _run_driver(generated: GeneratedC, folder: Path, rows: np.ndarray) -> tuple[np.ndarray, list[str], float]:
    for file, text in generated.files.items():
        (folder / file).write_bytes(text)
    (folder / "driver.c").write_text(driver_source(generated.name), encoding="ascii")
    exe = folder / "driver"
    command = compile_c([folder / f"{generated.name}.c", folder / "driver.c"], exe)
    samples, estimates = folder / "samples.bin", folder / "estimates.bin"
    np.ascontiguousarray(rows, dtype="<f8").tofile(samples)
    t0 = time.perf_counter()
    result = subprocess.run([str(exe), str(samples), str(estimates)], capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - t0
    if result.returncode != 0:  # pragma: no cover - the driver only fails on I/O
        raise DataError(f"the check driver failed: {result.stderr.strip()}")
    flat = np.fromfile(estimates, dtype="<f8")
    width = flat.size // max(len(rows), 1)
    shown = [Path(c).name if (i == 0 or c.startswith(str(folder))) else c for i, c in enumerate(command)]
    return flat.reshape(len(rows), width), shown, seconds


def _report(
    plan: EstimatorPlan, generated: GeneratedC, data: Any, frame: pd.DataFrame, starts: np.ndarray,
    python: Mapping[str, Any], c: Mapping[str, np.ndarray], py_net: np.ndarray, c_net: np.ndarray,
    net_names: list[str], command: list[str], c_seconds: float, python_seconds: float,
) -> CheckReport:
    max_abs = {name: _max(np.abs(c[name] - python[name])) for name in ESTIMATES}
    net_abs = np.abs(c_net - py_net)
    scale = np.maximum(np.abs(py_net).max(axis=0), np.ptp(py_net, axis=0)) if len(py_net) else np.ones(len(net_names))
    scale = np.where(scale > 0, scale, 1.0)
    mismatch = {name: c[name].astype(bool) != python[name].astype(bool) for name in FLAGS}
    at_threshold = _at_threshold(plan, frame, py_net, c_net, python, c, mismatch)
    report = dict(
        data=str(data), rows=len(frame), series=int(starts.sum()), precision=generated.precision.name,
        command=tuple(command), max_abs=max_abs,
        net_max_abs={n: _max(net_abs[:, j]) for j, n in enumerate(net_names)},
        net_max_rel={n: _max(net_abs[:, j] / scale[j]) for j, n in enumerate(net_names)},
        flag_mismatches={n: int(m.sum()) for n, m in mismatch.items()},
        flags_at_threshold={n: int((mismatch[n] & at_threshold[n]).sum()) for n in FLAGS},
        filtered_error=_filtered_error(frame, python, c), c_seconds=c_seconds, python_seconds=python_seconds,
    )
    if generated.fixed:
        inside = np.ones(len(frame), dtype=bool)
        bounds: dict[str, float] = {}
        for net, quantised in zip(plan.networks, generated.fixed, strict=True):
            for name, (lo, hi) in zip(net.inputs, quantised.input_limits, strict=True):
                x = python["_derived"][name] if name in python["_derived"] else frame[name].to_numpy()
                inside &= (x >= lo) & (x <= hi)
            bounds.update(zip(net.outputs, quantised.output_bounds, strict=True))
        report["net_bounds"] = bounds
        report["rows_outside_range"] = int((~inside).sum())
        report["net_max_abs"] = {n: _max(net_abs[inside, j]) for j, n in enumerate(net_names)}
    return CheckReport(**report)


def _max(values: np.ndarray) -> float:
    return float(np.max(values)) if values.size else 0.0


def _at_threshold(
    plan: EstimatorPlan, frame: pd.DataFrame, py_net: np.ndarray, c_net: np.ndarray, python: Mapping[str, Any],
    c: Mapping[str, np.ndarray], mismatch: Mapping[str, np.ndarray],
) -> dict[str, np.ndarray]:
    """Rows where a test's outcome differs between the quantities computed (in float64) from
    Python's and from C's network outputs: a flag that differs there differs by rounding."""
    names = [o for net in plan.networks for o in net.outputs]
    values = {n: (frame[n].to_numpy() if n in frame.columns else np.zeros(len(frame))) for n in ("Fx", "Fy", "Fz")}
    sides = []
    for net_out in (py_net, c_net):
        q = quantities(plan, {**values, **{n: net_out[:, j] for j, n in enumerate(names)}})
        sides.append(np.column_stack([_passes(q[t.quantity], t.op, t.threshold) for t in plan.friction.tests]))
    reliable_cross = np.any(sides[0] != sides[1], axis=1)
    accepted_cross = reliable_cross | mismatch["reliable"]
    if plan.filter is not None:
        threshold = plan.filter.threshold
        accepted_cross |= (np.abs(python["mu_u_hat"]) > threshold) != (np.abs(c["mu_u_hat"]) > threshold)
    return {"reliable": reliable_cross, "accepted": accepted_cross}


def _passes(value: np.ndarray, op: str, threshold: float) -> np.ndarray:
    return value >= threshold if op == ">=" else value <= threshold


def quantities(plan: EstimatorPlan, values: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The tests' quantities (:data:`~ga_nas.export.c.plan.QUANTITIES`) from named values, in
    float64 numpy, as the generated code defines them."""
    f = plan.friction
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        n = len(values[f.alpha])
        if f.force and f.load is not None and f.sign_of is not None:
            load = values[f.load]
            force_ratio = np.sqrt(sum(values[c] * values[c] for c in f.force)) / np.maximum(load, f.min_load)
            sign = np.where(values[f.sign_of] < 0, -1.0, 1.0)
        else:
            load, force_ratio, sign = np.zeros(n), np.zeros(n), np.ones(n)
        if f.mu is not None:
            mu = values[f.mu]
        else:
            abs_mu_u = np.abs(values[f.mu_u])  # type: ignore[index]
            mu = np.where(abs_mu_u > 0, force_ratio / np.where(abs_mu_u > 0, abs_mu_u, 1.0), np.inf)
        if f.mu_u is not None:
            abs_mu_u = np.abs(values[f.mu_u])
        else:
            usable = np.isfinite(mu) & (mu > 0)
            abs_mu_u = np.where(usable, np.abs(sign * force_ratio / np.where(usable, mu, 1.0)), 0.0)
    return {"alpha": values[f.alpha], "mu": mu, "abs_mu_u": abs_mu_u, "force_ratio": force_ratio,
            "load": load}


def _filtered_error(frame: pd.DataFrame, python: Mapping[str, Any], c: Mapping[str, np.ndarray]) -> dict[str, dict[str, float]]:
    """Mean |mu_filtered - mu| of both, per split (and over all rows), where the data has ``mu``."""
    if "mu" not in frame.columns:
        return {}
    truth = frame["mu"].to_numpy(dtype=np.float64)
    groups = {"all": np.ones(len(frame), dtype=bool)}
    if "split" in frame.columns:
        for split in ("train", "val", "test"):
            rows = (frame["split"] == split).to_numpy()
            if rows.any():
                groups[split] = rows
    return {
        name: {"python": float(np.mean(np.abs(python["mu_filtered"][rows] - truth[rows]))),
               "c": float(np.mean(np.abs(c["mu_filtered"][rows] - truth[rows]))), "rows": int(rows.sum())}
        for name, rows in groups.items()
    }


__all__ = ["ESTIMATES", "FLAGS", "TARGETS", "CheckReport", "check_generated", "quantities"]
