"""Open-loop steering inputs: the road-wheel steering angle delta(t) of each manoeuvre kind.

Every profile is zero during the lead-in (straight running) and is a plain function of time,
so the RK4 integrator can sample it at its half steps. Positive steer turns left.

- ``slalom``: ``A sin(2 pi f tau)``, tau = t - lead_in, the first half period at half the
  amplitude: a full first swing would leave the car with a mean heading of ``G V A / (2 pi f)``
  (G the curvature gain) and it would drift off sideways; with the half swing the heading
  oscillates about zero, as a driver's would.
- ``sweep``: ``A sin(2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)))``, the frequency rising linearly
  from f0 to f1 over the steering time T, the first half period at half amplitude likewise.
- ``lane_change``: per change one full sine period ``+-A sin(2 pi tau / T)``, alternating in
  direction, with ``hold`` seconds of straight running in between (ISO 3888-1 in spirit:
  3.5 m offset over a ~30 m transition, ~25 m in the other lane). An amplitude for a wanted
  lateral offset comes from the quasi-static response of the linear single-track model:
  with the curvature gain G = r / (V delta), heading psi = V G int(delta) and the offset
  ``Y(T) = V^2 G A T^2 / (2 pi)``, so ``A = 2 pi offset / (V^2 G T^2)``.
- ``random_steer``: Gaussian white noise, low-pass filtered in the frequency domain (flat up to
  80 % of the bandwidth, a cosine taper to zero at it), faded in over one period of the
  bandwidth and scaled to the wanted rms. It is generated on a fixed grid (20 samples per
  period of the bandwidth, at least 50 Hz) and interpolated, so the same seed gives the same
  steering at any simulation rate.
- ``constant_steer``: a smooth (cubic) ramp to a constant steer: a steady-state circle.
- ``ramp_steer``: the steer grows at a constant rate (quasi-static circles), optionally
  capped at ``max_steer``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ga_nas.config.vehicle import (
    ConstantSteer,
    LaneChange,
    Manoeuvre,
    RampSteer,
    RandomSteer,
    Slalom,
    Sweep,
)
from ga_nas.errors import ConfigError
from ga_nas.streams import derive

SteeringProfile = Callable[[np.ndarray], np.ndarray]

#: First elements of the spawn keys of the manoeuvre datasets' streams (after those of
#: :mod:`ga_nas.streams`): random steering, sensor offsets, validation blocks.
STEERING, SENSOR_BIAS, VALIDATION_BLOCKS = 10, 11, 12


def lane_change_amplitude(spec: LaneChange, curvature_gain: float | None) -> float:
    """The peak steer [rad] of a lane change: given, or from ``lateral_offset`` and the curvature gain
    r / (V delta) [1/(m rad)] of the vehicle at the manoeuvre's speed."""
    if spec.amplitude is not None:
        return float(spec.amplitude)
    if curvature_gain is None or not curvature_gain > 0:
        raise ConfigError(
            f"manoeuvre {spec.name!r}: lateral_offset needs a vehicle with a positive curvature gain "
            f"(got {curvature_gain!r}); give amplitude instead"
        )
    amplitude = 2 * math.pi * spec.lateral_offset / (spec.speed**2 * curvature_gain * spec.steer_period**2)
    if amplitude > 0.6:
        raise ConfigError(
            f"manoeuvre {spec.name!r}: a lateral_offset of {spec.lateral_offset} m in {spec.steer_period} s at "
            f"{spec.speed} m/s needs {amplitude:.3f} rad of steer (at most 0.6); lengthen steer_period"
        )
    return amplitude


def steering_profile(
    spec: Manoeuvre,
    *,
    curvature_gain: float | None = None,
    seed: int = 0,
) -> SteeringProfile:
    """delta(t) [rad] for one manoeuvre spec.

    Args:
        spec: the manoeuvre.
        curvature_gain: steady-state r / (V delta) of the vehicle at the manoeuvre's speed
            [1/(m rad)]; needed by a lane change given by ``lateral_offset``.
        seed: the spec's seed; a random steer without a seed of its own draws from the stream
            ``derive(seed, STEERING, name)`` (:mod:`ga_nas.streams`).
    """
    t0 = spec.lead_in
    if isinstance(spec, Slalom):
        A, f = spec.amplitude, spec.frequency

        def slalom(t: np.ndarray) -> np.ndarray:
            tau = np.maximum(np.asarray(t, float) - t0, 0.0)
            return np.where(tau < 0.5 / f, 0.5, 1.0) * A * np.sin(2 * np.pi * f * tau)

        return slalom
    if isinstance(spec, Sweep):
        A, f0, f1, T = spec.amplitude, spec.frequency_start, spec.frequency_end, spec.steering_time()

        def sweep(t: np.ndarray) -> np.ndarray:
            tau = np.clip(np.asarray(t, float) - t0, 0.0, T)
            cycles = f0 * tau + (f1 - f0) * tau**2 / (2 * T)
            out = np.where(cycles < 0.5, 0.5, 1.0) * A * np.sin(2 * np.pi * cycles)
            return np.where(np.asarray(t, float) - t0 > T, 0.0, out)

        return sweep
    if isinstance(spec, LaneChange):
        A = lane_change_amplitude(spec, curvature_gain)
        T, hold, n = spec.steer_period, spec.hold, spec.n_changes
        first = 1.0 if spec.direction == "left" else -1.0

        def lane_change(t: np.ndarray) -> np.ndarray:
            tau = np.asarray(t, float) - t0
            out = np.zeros_like(tau)
            for k in range(n):
                start = k * (T + hold)
                inside = (tau >= start) & (tau <= start + T)
                sign = first * (1.0 if k % 2 == 0 else -1.0)
                out = np.where(inside, sign * A * np.sin(2 * np.pi * (tau - start) / T), out)
            return out

        return lane_change
    if isinstance(spec, RandomSteer):
        return _random_steer(spec, seed)
    if isinstance(spec, ConstantSteer):
        steer, ramp = spec.steer, spec.ramp_time

        def constant(t: np.ndarray) -> np.ndarray:
            tau = np.asarray(t, float) - t0
            if ramp == 0:
                return np.where(tau >= 0, steer, 0.0)
            x = np.clip(tau / ramp, 0.0, 1.0)
            return steer * x * x * (3 - 2 * x)

        return constant
    if isinstance(spec, RampSteer):
        rate, cap = spec.steer_rate, spec.max_steer

        def ramp_steer(t: np.ndarray) -> np.ndarray:
            out = rate * np.maximum(np.asarray(t, float) - t0, 0.0)
            return out if cap is None else np.clip(out, -cap, cap)

        return ramp_steer
    raise TypeError(f"not a manoeuvre spec: {spec!r}")  # pragma: no cover - the union is closed


def _random_steer(spec: RandomSteer, seed: int) -> SteeringProfile:
    if spec.seed is not None:
        sequence = np.random.SeedSequence(spec.seed)
    else:
        sequence = derive(seed, STEERING, spec.name)
    rng = np.random.default_rng(sequence)
    bandwidth = spec.bandwidth
    grid_rate = max(50.0, 20.0 * bandwidth)
    T = spec.steering_time()
    n = int(math.ceil(T * grid_rate)) + 1
    tau = np.arange(n) / grid_rate
    spectrum = np.fft.rfft(rng.standard_normal(n))
    freq = np.fft.rfftfreq(n, d=1.0 / grid_rate)
    knee = 0.8 * bandwidth
    gain = np.where(freq <= knee, 1.0, np.where(freq >= bandwidth, 0.0,
                    0.5 * (1 + np.cos(np.pi * (freq - knee) / (bandwidth - knee)))))
    gain[0] = 0.0  # no mean steer: the car would drift off in circles
    signal = np.fft.irfft(spectrum * gain, n)
    fade = min(1.0 / bandwidth, T / 2)
    envelope = np.sin(0.5 * np.pi * np.clip(tau / fade, 0.0, 1.0)) ** 2
    signal *= envelope
    rms = float(np.sqrt(np.mean(signal**2)))
    if rms == 0:  # pragma: no cover - only for a degenerate, sample-less window
        raise ConfigError(f"manoeuvre {spec.name!r}: the random steering is empty; lengthen duration")
    signal *= spec.rms / rms
    t0 = spec.lead_in

    def random_steer(t: np.ndarray) -> np.ndarray:
        return np.interp(np.asarray(t, float) - t0, tau, signal, left=0.0, right=signal[-1])

    return random_steer
