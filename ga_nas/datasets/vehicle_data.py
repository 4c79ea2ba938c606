"""Manoeuvre datasets: simulate a spec's manoeuvres and lay them out as a long table.

``make_manoeuvre_dataset(spec)`` loads the vehicle and its tyre, drives every manoeuvre
(batched RK4, :mod:`ga_nas.vehicle.simulate`), labels the splits, adds measurement
errors and returns ``(frame, sidecar)``; ``ga-nas dataset make`` writes them
(:func:`ga_nas.datasets.make.write_dataset`).

**Rows**: one per time step and wheel, manoeuvres in spec order, then time, then wheel
(FL, FR, RL, RR; only the spec's ``wheels``). **Columns**: ``t manoeuvre wheel``, the tyre
columns ``alpha kappa gamma Fz Fx Fy Mz mu mu_u trail friction`` (each wheel's ISO-W axes
as seen from the car, see :mod:`ga_nas.vehicle.tyres`; ``alpha`` is the relaxed slip
angle the tyre works with, ``friction`` its LMUY factor, ``mu`` the actual peak muy at the
wheel's load and camber), the vehicle signals ``speed yaw_rate ay steer`` (the same on the
four rows of a time step) and ``split``. Units: :mod:`ga_nas.columns`. With ``suspension: true``
the six suspension signals come before ``split`` (and ``wishbone_rate``, the time derivative of
``wishbone`` by central differences at the sample rate, one-sided at a manoeuvre's ends, with
``wishbone_rate: true``); with a ``labels`` section the exact labels ``<label>_exact`` follow them.

**Camber**: ``camber: roll`` (the default, the data of every run made before the option) gives
the front tyres Eqs. 5.8-5.9's camber; ``camber: kinematic`` the suspension kinematics' camber at
the wheel's wishbone angle and steer plus the body's roll (:mod:`ga_nas.vehicle.model`), so that
the tyre, the ``gamma`` column and the suspension signals are one mechanism. The default stays
``roll`` because a run records its data's digest and a resume regenerates the data from the
spec it recorded: a spec without the key must give the data it gave.

**Splits**: each manoeuvre's ``split`` (the thesis's test set, Sec. 5.4.5, is a slalom on
high and on low friction, a frequency sweep on low friction and lane changes between a high-
and a low-friction lane), then ``validation.fraction`` of each training manoeuvre's time, in
seeded blocks of ``validation.block`` seconds, becomes ``val``.

**Inexact labels** (``labels``, :mod:`ga_nas.datasets.labels`): after the measurement errors,
one offset per surface (the manoeuvre's road friction level nearest the road's mu under the
wheel) or per manoeuvre, on the rows kept: the offsets are named by the surface or manoeuvre (the
same whichever wheels are kept), the per-row noise is drawn over the rows kept.

**Measurement errors** (on the clean data, labels untouched unless named): ``noise`` and
``bias`` as in every dataset spec (:mod:`ga_nas.datasets.noise`; the vehicle signals get one
noise value per time step, shared by the four wheels' rows), then ``sensor_bias``, an offset
per manoeuvre and sensor. Streams (:mod:`ga_nas.streams`): noise
``derive(seed, NOISE)`` (wheel and vehicle signals each by column), sensor offsets
``derive(seed, SENSOR_BIAS, column, manoeuvre)``, validation blocks
``derive(seed, VALIDATION_BLOCKS, manoeuvre)``, random steering
``derive(seed, STEERING, manoeuvre)``. Errors are drawn for all four wheels before the
``wheels`` filter, so the FR rows are the same whichever wheels are kept.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ga_nas.columns import TYRE_COLUMNS, unit_of
from ga_nas.config.distributions import MAX_ROWS
from ga_nas.config.loading import validate
from ga_nas.config.vehicle import (
    SUSPENSION_COLUMNS,
    SUSPENSION_VEHICLE_SIGNALS,
    VEHICLE_SIGNALS,
    WHEELS,
    WISHBONE_RATE,
    LaneChange,
    ManoeuvreDatasetSpec,
)
from ga_nas.datasets.io import column_summary, fingerprint
from ga_nas.datasets.labels import apply_label_errors
from ga_nas.datasets.noise import apply_measurement_errors, resolve_measurement_errors
from ga_nas.datasets.sidecar import ManoeuvreDatasetSidecar, provenance
from ga_nas.datasets.splits import split_sizes
from ga_nas.errors import ConfigError, DataError, GaNasError
from ga_nas.streams import NOISE, derive, generator
from ga_nas.tyres import TyreRangeWarning
from ga_nas.vehicle.friction import compile_friction
from ga_nas.vehicle.linear import LinearSingleTrack
from ga_nas.vehicle.manoeuvres import (
    SENSOR_BIAS,
    VALIDATION_BLOCKS,
    lane_change_amplitude,
    steering_profile,
)
from ga_nas.vehicle.model import TwoTrackModel
from ga_nas.vehicle.parameters import VehicleParameters, load_vehicle
from ga_nas.vehicle.simulate import ManoeuvreInput, Trajectory, simulate
from ga_nas.vehicle.suspension import SuspensionGeometry, suspension_signals
from ga_nas.vehicle.tyres import load_tyre

#: The columns of a manoeuvre dataset, in order.
MANOEUVRE_COLUMNS: tuple[str, ...] = ("t", "manoeuvre", "wheel", *TYRE_COLUMNS, *VEHICLE_SIGNALS, "split")
_WHEEL_COLUMNS: tuple[str, ...] = TYRE_COLUMNS


def _prefixed(exc: GaNasError, prefix: str) -> GaNasError:
    new = type(exc)(f"{prefix}: {exc}")
    new.__cause__ = exc.__cause__
    return new


def build_model(spec: ManoeuvreDatasetSpec, *, base_dir: Path | None = None) -> TwoTrackModel:
    """The vehicle model of a spec: its vehicle file, that file's tyre, the spec's solver settings."""
    params = load_vehicle(spec.vehicle, base_dir=base_dir)
    residuals = spec.tyre.residuals if spec.tyre.residuals is not None else params.tyre.residuals
    utilisation = spec.tyre.utilisation if spec.tyre.utilisation is not None else params.tyre.utilisation
    tyre = load_tyre(params.tyre.file, residuals=residuals, utilisation=utilisation)
    return TwoTrackModel(params, tyre, load_iterations=spec.load_iterations, camber=spec.camber)


def make_manoeuvre_dataset(
    spec: ManoeuvreDatasetSpec | Mapping[str, Any],
    *,
    spec_path: str | Path | None = None,
) -> tuple[pd.DataFrame, ManoeuvreDatasetSidecar]:
    """Simulate the manoeuvres of ``spec`` and return ``(frame, sidecar)``; nothing is written.

    ``spec``: a validated spec or its mapping (validated here). ``spec_path``: the spec file,
    if any; a relative vehicle file resolves against its folder and messages name it.
    """
    source = str(spec_path) if spec_path is not None else "manoeuvre spec"
    if not isinstance(spec, ManoeuvreDatasetSpec):
        spec = validate(ManoeuvreDatasetSpec, spec, source)
    base_dir = Path(spec_path).resolve().parent if spec_path is not None else None
    n_rows = sum(spec.n_samples) * len(spec.wheels)
    if n_rows > MAX_ROWS:
        raise ConfigError(f"{source}: the manoeuvres ask for {n_rows:,} rows; at most {MAX_ROWS:,} are allowed")

    try:
        model = build_model(spec, base_dir=base_dir)
    except GaNasError as exc:
        raise _prefixed(exc, f"{source}: vehicle") from exc
    linear = LinearSingleTrack.from_model(model, aligning=True)
    run = _simulate(spec, model, linear, source)

    clean, vehicle = _long_frame(spec, run.trajectories)
    if spec.suspension:
        try:
            geometry = SuspensionGeometry.of_vehicle(model.params)
            _add_suspension_signals(model, geometry, run.trajectories, clean, vehicle, spec)
        except GaNasError as exc:
            raise _prefixed(exc, source) from exc
    labels = _split_labels(spec, run.trajectories)
    frame, errors, sensor_offsets = _measured(spec, clean, vehicle, labels, source)
    frame, label_errors = apply_label_errors(
        frame, spec.labels, spec.seed, surface=_surfaces(spec, frame, model.mu_reference), source=source
    )

    records = _manoeuvre_records(spec, run.trajectories, labels, run.amplitudes, len(spec.wheels))
    describe = getattr(model.tyre, "describe", None)
    tyre_description = dict(describe()) if callable(describe) else {"kind": type(model.tyre).__name__}
    sidecar = ManoeuvreDatasetSidecar(
        **provenance(spec, spec_path),
        spec=spec.model_dump(mode="json"),
        vehicle=_vehicle_record(model, linear),
        tyre=tyre_description,
        tir_sha256=tyre_description.get("sha256"),
        simulation={
            "integrator": "rk4, fixed step",
            "rate_hz": spec.rate,
            "step_s": 1.0 / (spec.rate * spec.substeps),
            "load_iterations": spec.load_iterations,
            "max_load_transfer_residual_N": max(r["max_load_transfer_residual_N"] for r in records),
            "max_drive_force_residual_N": max(r["max_drive_force_residual_N"] for r in records),
            "tyre_range_warning": run.range_warnings[0] if run.range_warnings else None,
        },
        rows=len(frame),
        wheels=list(spec.wheels),
        splits=split_sizes(frame["split"]),
        manoeuvres=records,
        measurement_errors={name: e.as_dict() for name, e in errors.items()},
        sensor_bias=sensor_offsets,
        columns=column_summary(frame),
        fingerprint=fingerprint(frame),
        extra={"label_errors": label_errors} if label_errors else {},
    )
    return frame, sidecar


@dataclass(frozen=True)
class _Simulated:
    """The trajectories of a spec's manoeuvres, each lane change's steering amplitude (``None``
    for other kinds) and the tyre-range warnings the simulation gave."""

    trajectories: list[Trajectory]
    amplitudes: list[float | None]
    range_warnings: list[str]


def _simulate(spec: ManoeuvreDatasetSpec, model: TwoTrackModel, linear: LinearSingleTrack, source: str) -> _Simulated:
    """Drive every manoeuvre of ``spec`` (one batch); non-finite results are refused."""
    inputs, amplitudes = [], []
    for i, m in enumerate(spec.manoeuvres):
        gain = linear.curvature_gain(m.speed)
        try:
            profile = steering_profile(m, curvature_gain=gain, seed=spec.seed)
            amplitudes.append(lane_change_amplitude(m, gain) if isinstance(m, LaneChange) else None)
        except GaNasError as exc:
            raise _prefixed(exc, f"{source}: manoeuvres.{i}") from exc
        inputs.append(ManoeuvreInput(m.speed, profile, compile_friction(m.friction), m.total_duration()))

    # The simulation sums up the tyre's clipped inputs in one warning; it goes into the sidecar.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TyreRangeWarning)
        try:
            trajectories = simulate(model, inputs, rate=spec.rate, substeps=spec.substeps)
        except GaNasError as exc:
            raise _prefixed(exc, source) from exc
    range_warnings = [str(w.message) for w in caught if issubclass(w.category, TyreRangeWarning)]
    for w in caught:  # still shown: the sidecar records it, the user should see it
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    for traj, m in zip(trajectories, spec.manoeuvres, strict=True):
        _check_finite(traj, f"{source}: manoeuvre {m.name!r}")
    return _Simulated(trajectories, amplitudes, range_warnings)


def _measured(
    spec: ManoeuvreDatasetSpec, clean: pd.DataFrame, vehicle: pd.DataFrame, labels: np.ndarray, source: str
) -> tuple[pd.DataFrame, dict[str, Any], dict[str, Any]]:
    """The dataset's rows: the clean four-wheel table with the measurement errors (vehicle
    signals once per time step), the sensor offsets and the labels, cut to the spec's wheels
    and columns; with the errors and the offsets applied."""
    errors = resolve_measurement_errors(clean, spec.noise, spec.bias, source=source)
    noise_seed = derive(spec.seed, NOISE)
    vehicle_sensors = (*VEHICLE_SIGNALS, *SUSPENSION_VEHICLE_SIGNALS)
    wheel_errors = {c: e for c, e in errors.items() if c not in vehicle_sensors}
    vehicle_errors = {c: e for c, e in errors.items() if c in vehicle_sensors}
    frame = apply_measurement_errors(clean, wheel_errors, noise_seed)
    if vehicle_errors:
        noisy = apply_measurement_errors(vehicle, vehicle_errors, noise_seed)
        for column in vehicle_errors:
            frame[column] = np.repeat(noisy[column].to_numpy(), len(WHEELS))
    sensor_offsets = _add_sensor_bias(spec, frame, spec.n_samples)
    if spec.suspension:
        frame["wishbone_other"] = _other_front_wheel(frame["wishbone"].to_numpy())
    frame["split"] = pd.Series(np.repeat(labels, len(WHEELS)), dtype=object)

    keep = frame["wheel"].isin(spec.wheels).to_numpy()
    frame = frame.loc[keep].reset_index(drop=True)
    return frame[list(manoeuvre_columns(spec.suspension, wishbone_rate=spec.wishbone_rate))], errors, sensor_offsets


# --------------------------------------------------------------------------- layout


def _long_frame(spec: ManoeuvreDatasetSpec, trajectories: Sequence[Trajectory]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The clean table with all four wheels, and the vehicle signals once per time step."""
    n_w = len(WHEELS)
    columns: dict[str, Any] = {
        "t": np.concatenate([np.repeat(tr.t, n_w) for tr in trajectories]),
        "manoeuvre": np.concatenate(
            [np.full(tr.n_samples * n_w, m.name, dtype=object) for tr, m in zip(trajectories, spec.manoeuvres, strict=True)]
        ),
        "wheel": np.concatenate([np.tile(np.array(WHEELS, dtype=object), tr.n_samples) for tr in trajectories]),
    }
    for name in _WHEEL_COLUMNS:
        columns[name] = np.concatenate([tr.wheel[name].ravel() for tr in trajectories])
    vehicle = pd.DataFrame({name: np.concatenate([tr.vehicle[name] for tr in trajectories]) for name in VEHICLE_SIGNALS})
    for name in VEHICLE_SIGNALS:
        columns[name] = np.repeat(vehicle[name].to_numpy(), n_w)
    return pd.DataFrame(columns), vehicle


def manoeuvre_columns(suspension: bool = False, *, wishbone_rate: bool = False) -> tuple[str, ...]:
    """The columns of a manoeuvre dataset, in order (with the suspension signals, and
    ``wishbone_rate`` if asked for, before ``split``; the exact labels of a ``labels`` section
    come after them, :mod:`ga_nas.datasets.labels`)."""
    if not suspension:
        return MANOEUVRE_COLUMNS
    return (*MANOEUVRE_COLUMNS[:-1], *suspension_columns(wishbone_rate), MANOEUVRE_COLUMNS[-1])


def suspension_columns(wishbone_rate: bool = False) -> tuple[str, ...]:
    """The suspension signals of a spec: :data:`SUSPENSION_COLUMNS`, and ``wishbone_rate`` if asked for."""
    return (*SUSPENSION_COLUMNS, WISHBONE_RATE) if wishbone_rate else SUSPENSION_COLUMNS


def _surfaces(spec: ManoeuvreDatasetSpec, frame: pd.DataFrame, mu_reference: float) -> np.ndarray:
    """The road friction level of every row: the level of its manoeuvre's road nearest to the
    road's mu under the wheel (``friction`` times the tyre's reference mu; in a transition
    between two surfaces, the nearer)."""
    out = np.empty(len(frame))
    road = frame["friction"].to_numpy(dtype=np.float64) * mu_reference
    names = frame["manoeuvre"].to_numpy()
    for m in spec.manoeuvres:
        rows = names == m.name
        levels = np.asarray(compile_friction(m.friction).levels, dtype=np.float64)
        out[rows] = levels[np.abs(road[rows, None] - levels[None, :]).argmin(axis=1)]
    return out


def _add_suspension_signals(
    model: TwoTrackModel,
    geometry: SuspensionGeometry,
    trajectories: Sequence[Trajectory],
    clean: pd.DataFrame,
    vehicle: pd.DataFrame,
    spec: ManoeuvreDatasetSpec,
) -> None:
    """The clean suspension signals into the four-wheel table (NaN on the rear rows, which are
    dropped: the spec's wheels are front wheels) and ``steer_wheel`` into the vehicle table."""
    n_w = len(WHEELS)
    per_wheel = {name: [] for name in suspension_columns(spec.wishbone_rate) if name not in ("steer_wheel", "wishbone_other")}
    steer_wheel = []
    front = [WHEELS.index("FL"), WHEELS.index("FR")]
    for tr, m in zip(trajectories, spec.manoeuvres, strict=True):
        try:
            signals = suspension_signals(
                geometry, model.params, float(model.Fz_static[front[0]]),
                steer=tr.vehicle["steer"], roll=tr.vehicle["roll"],
                **{k: tr.wheel[k][:, front] for k in ("Fx", "Fy", "Fz", "Mz")},
            )
        except GaNasError as exc:
            raise _prefixed(exc, f"manoeuvre {m.name!r}") from exc
        if spec.wishbone_rate:
            signals[WISHBONE_RATE] = np.gradient(signals["wishbone"], tr.t, axis=0)
        for name, parts in per_wheel.items():
            full = np.full((tr.n_samples, n_w), np.nan)
            full[:, front] = signals[name]
            parts.append(full.ravel())
        steer_wheel.append(signals["steer_wheel"][:, 0])
    for name, parts in per_wheel.items():
        clean[name] = np.concatenate(parts)
    vehicle["steer_wheel"] = np.concatenate(steer_wheel)
    clean["steer_wheel"] = np.repeat(vehicle["steer_wheel"].to_numpy(), n_w)


def _other_front_wheel(wishbone: np.ndarray) -> np.ndarray:
    """In the four-wheel layout: the FR value on the FL rows and the FL value on the FR rows
    (NaN on the rear rows); the other wheel's sensor, with its measurement errors."""
    table = wishbone.reshape(-1, len(WHEELS))
    out = np.full_like(table, np.nan)
    fl, fr = WHEELS.index("FL"), WHEELS.index("FR")
    out[:, fl], out[:, fr] = table[:, fr], table[:, fl]
    return out.ravel()


def _split_labels(spec: ManoeuvreDatasetSpec, trajectories: Sequence[Trajectory]) -> np.ndarray:
    """One label per time step of every manoeuvre (the wheels of a time step share it)."""
    parts = []
    fraction, block = spec.validation.fraction, spec.validation.block
    for tr, m in zip(trajectories, spec.manoeuvres, strict=True):
        labels = np.full(tr.n_samples, m.split, dtype=object)
        if m.split == "train" and fraction > 0:
            block_of = np.minimum((tr.t / block).astype(int), max(int(math.ceil(tr.t[-1] / block)) - 1, 0))
            n_blocks = int(block_of.max()) + 1
            n_val = int(round(fraction * n_blocks))
            if n_val:
                chosen = generator(derive(spec.seed, VALIDATION_BLOCKS, m.name)).choice(n_blocks, n_val, replace=False)
                labels[np.isin(block_of, chosen)] = "val"
        parts.append(labels)
    return np.concatenate(parts)


def _add_sensor_bias(spec: ManoeuvreDatasetSpec, frame: pd.DataFrame, n_samples: Sequence[int]) -> dict[str, Any]:
    """Add the per-manoeuvre sensor offsets to ``frame`` (four-wheel layout); returns what was added."""
    n_w = len(WHEELS)
    applied: dict[str, Any] = {}
    starts = np.cumsum([0, *n_samples]) * n_w
    for column, setting in sorted(spec.sensor_bias.items()):
        if setting.std == 0:
            continue
        values = frame[column].to_numpy(dtype=np.float64, copy=True)
        record: dict[str, Any] = {}
        for m, start, stop in zip(spec.manoeuvres, starts[:-1], starts[1:], strict=True):
            rng = generator(derive(spec.seed, SENSOR_BIAS, column, m.name))
            if column in VEHICLE_SIGNALS or column in SUSPENSION_VEHICLE_SIGNALS:
                offset = float(rng.normal(0.0, setting.std))
                values[start:stop] += offset
                record[m.name] = offset
            else:
                offsets = rng.normal(0.0, setting.std, n_w)
                values[start:stop] += np.tile(offsets, (stop - start) // n_w)
                record[m.name] = dict(zip(WHEELS, map(float, offsets), strict=True))
        frame[column] = values
        applied[column] = {"std": setting.std, "unit": unit_of(column), "offsets": record}
    return applied


def _check_finite(traj: Trajectory, where: str) -> None:
    for name, values in (*traj.wheel.items(), *traj.vehicle.items()):
        bad = ~np.isfinite(values)
        if bad.any():
            index = np.argwhere(bad)[0]
            raise DataError(
                f"{where}: the simulation gave non-finite {name} values from t = {traj.t[index[0]]:g} s on; "
                "the vehicle left the model's range (a smaller step, a gentler manoeuvre)"
            )


# --------------------------------------------------------------------------- records


def _manoeuvre_records(
    spec: ManoeuvreDatasetSpec,
    trajectories: Sequence[Trajectory],
    labels: np.ndarray,
    amplitudes: Sequence[float | None],
    n_wheels: int,
) -> list[dict[str, Any]]:
    records = []
    start = 0
    for tr, m, amplitude in zip(trajectories, spec.manoeuvres, amplitudes, strict=True):
        own = labels[start:start + tr.n_samples]
        start += tr.n_samples
        peak_utilisation = np.abs(tr.wheel["mu_u"]).max(axis=0)
        record = {
            "name": m.name,
            "kind": m.kind,
            "split": m.split,
            "speed_m_s": m.speed,
            "duration_s": float(tr.t[-1]),
            "samples": tr.n_samples,
            "rows": tr.n_samples * n_wheels,
            "splits": {k: v * n_wheels for k, v in split_sizes(own).items()},
            "road_mu": list(compile_friction(m.friction).levels),
            "peak_abs_mu_u": dict(zip(WHEELS, map(float, peak_utilisation), strict=True)),
            "peak_abs_ay_m_s2": float(np.abs(tr.vehicle["ay"]).max()),
            "peak_abs_yaw_rate_rad_s": float(np.abs(tr.vehicle["yaw_rate"]).max()),
            "peak_abs_steer_rad": float(np.abs(tr.vehicle["steer"]).max()),
            "final_position_m": [float(tr.vehicle["X"][-1]), float(tr.vehicle["Y"][-1])],
            "lift_off_samples": int(tr.lift_off.sum()),
            "max_load_transfer_residual_N": float(
                max(np.abs(tr.vehicle["load_residual_front"]).max(), np.abs(tr.vehicle["load_residual_rear"]).max())
            ),
            "max_drive_force_residual_N": float(np.abs(tr.vehicle["drive_residual"]).max()),
        }
        if amplitude is not None:
            record["steer_amplitude_rad"] = amplitude
        records.append(record)
    return records


def _vehicle_record(model: TwoTrackModel, linear: LinearSingleTrack) -> dict[str, Any]:
    params: VehicleParameters = model.params
    load_f, load_r = params.static_axle_loads()
    return {
        "parameters": params.model_dump(mode="json"),
        "mass_kg": model.m,
        "static_wheel_loads_N": {"front": load_f / 2, "rear": load_r / 2},
        "axle_cornering_stiffness_N_rad": {"front": linear.C_f, "rear": linear.C_r},
        "understeer_gradient_rad_m_s2": linear.understeer_gradient(),
        "friction_reference_load_N": model.friction_reference_load,
        "tyre_peak_mu_at_reference_load": model.mu_reference,
    }


# --------------------------------------------------------------------------- views


def wide_view(frame: pd.DataFrame, *, wheels: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per (manoeuvre, t) with the wheel columns prefixed (``FR_Fy``, ``FL_mu``, ...)
    and the vehicle signals and ``split`` once; ``wheels`` selects which (default: all present)."""
    present = [w for w in WHEELS if w in set(frame["wheel"])]
    chosen = present if wheels is None else list(wheels)
    missing = [w for w in chosen if w not in present]
    if missing:
        raise DataError(f"wide_view: no rows for wheel(s) {', '.join(missing)}; the frame has {', '.join(present)}")
    keys = ["manoeuvre", "t"]
    first = frame[frame["wheel"] == chosen[0]]
    shared = [c for c in ("t", "manoeuvre", *VEHICLE_SIGNALS, *SUSPENSION_VEHICLE_SIGNALS, "split")
              if c in frame.columns]
    out = first[shared].reset_index(drop=True)
    wheel_columns = [c for c in frame.columns if c not in set(shared) | {"wheel"}]
    for w in chosen:
        rows = frame[frame["wheel"] == w].reset_index(drop=True)
        if len(rows) != len(out) or not (rows[keys].to_numpy() == out[keys].to_numpy()).all():
            raise DataError(f"wide_view: the rows of wheel {w} do not line up with those of {chosen[0]}")
        for c in wheel_columns:
            out[f"{w}_{c}"] = rows[c].to_numpy()
    return out
