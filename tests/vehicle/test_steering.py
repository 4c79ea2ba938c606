"""Steering profiles: the documented shapes, the seeded random steering, the lane-change amplitude."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import TypeAdapter

from ga_nas.config.vehicle import Manoeuvre
from ga_nas.errors import ConfigError
from ga_nas.vehicle import lane_change_amplitude, steering_profile

parse = TypeAdapter(Manoeuvre).validate_python
BASE = {"speed": 20.0, "friction": 0.8, "lead_in": 1.0}


def test_slalom_starts_after_the_lead_in_with_a_half_swing():
    spec = parse({**BASE, "name": "s", "kind": "slalom", "amplitude": 0.04, "frequency": 0.5, "duration": 10})
    delta = steering_profile(spec)
    t = np.array([0.0, 0.99, 1.5, 2.5, 3.5, 4.0])  # tau = t - 1: 0, -, 0.5 (half swing), 1.5, 2.5, 3
    np.testing.assert_allclose(delta(t), [0, 0, 0.02, -0.04, 0.04, 0.0], atol=1e-12)
    # after the half swing the integral of the steer (the heading) oscillates about zero;
    # a full first swing would leave it a mean of amplitude / (2 pi f)
    t = np.linspace(1.0, 9.0, 80001)
    heading = np.cumsum(delta(t)) * (t[1] - t[0])
    later = t >= 2.0  # three full periods
    assert abs(heading[later][:-1].mean()) < 1e-3 * 0.04 / (2 * np.pi * 0.5)
    assert np.abs(heading).max() == pytest.approx(0.04 / (2 * np.pi * 0.5), rel=1e-3)


def test_sweep_frequency_rises_linearly():
    spec = parse({**BASE, "name": "w", "kind": "sweep", "amplitude": 0.03, "frequency_start": 0.2,
                  "frequency_end": 1.4, "duration": 13})
    t = np.linspace(1.0, 13.0, 240001)
    delta = steering_profile(spec)(t)
    crossings = t[1:][np.diff(np.signbit(delta)) != 0]
    f_local = 0.5 / np.diff(crossings)  # half periods
    tau_mid = 0.5 * (crossings[1:] + crossings[:-1]) - 1.0
    np.testing.assert_allclose(f_local[2:], 0.2 + 1.2 * tau_mid[2:] / 12.0, rtol=0.02)
    assert np.abs(delta).max() == pytest.approx(0.03, rel=1e-3)


def test_lane_changes_alternate_with_holds():
    spec = parse({**BASE, "name": "l", "kind": "lane_change", "amplitude": 0.02, "steer_period": 2.0,
                  "n_changes": 2, "hold": 1.0})
    delta = steering_profile(spec)
    np.testing.assert_allclose(delta(np.array([1.5, 2.5, 3.5, 4.5, 5.5, 7.0])), [0.02, -0.02, 0, -0.02, 0.02, 0],
                               atol=1e-12)
    assert spec.total_duration() == pytest.approx(1.0 + 2 * 2.0 + 1.0 + 2.0)


def test_lane_change_amplitude_for_an_offset():
    spec = parse({**BASE, "name": "l", "kind": "lane_change", "lateral_offset": 3.5, "steer_period": 2.5})
    gain = 0.12  # 1/(m rad)
    amplitude = lane_change_amplitude(spec, gain)
    assert amplitude == pytest.approx(2 * math.pi * 3.5 / (20.0**2 * gain * 2.5**2))
    # quasi-static path: curvature = gain * delta; the offset is reached with zero heading
    t = np.linspace(1.0, 3.5, 250001)
    dt = t[1] - t[0]
    heading = np.cumsum(gain * steering_profile(spec, curvature_gain=gain)(t) * 20.0) * dt
    offset = np.sum(20.0 * heading) * dt
    assert offset == pytest.approx(3.5, rel=1e-3) and abs(heading[-1]) < 1e-4
    with pytest.raises(ConfigError, match="lengthen steer_period"):
        lane_change_amplitude(spec.model_copy(update={"steer_period": 0.3}), gain)


def random_spec(**changes):
    return parse({**BASE, "name": "r", "kind": "random_steer", "rms": 0.02, "bandwidth": 1.0, "duration": 41,
                  **changes})


def test_random_steering_has_the_rms_and_bandwidth_asked_for():
    spec = random_spec()
    t = 1.0 + np.arange(0, 40.0, 0.01)
    delta = steering_profile(spec, seed=5)(t)
    assert np.sqrt(np.mean(delta**2)) == pytest.approx(0.02, rel=0.02)
    assert delta[0] == 0.0
    power = np.abs(np.fft.rfft(delta * np.hanning(len(delta)))) ** 2
    freq = np.fft.rfftfreq(len(delta), 0.01)
    assert power[freq > 1.05].sum() < 1e-5 * power.sum()
    assert power[freq < 0.8].sum() > 0.7 * power.sum()


def test_random_steering_is_reproducible_seeded_and_rate_independent():
    t = np.linspace(0, 41, 4101)
    same = steering_profile(random_spec(), seed=5)(t), steering_profile(random_spec(), seed=5)(t)
    np.testing.assert_array_equal(*same)
    other_seed = steering_profile(random_spec(), seed=6)(t)
    other_name = steering_profile(random_spec(name="r2"), seed=5)(t)
    own_seed = steering_profile(random_spec(seed=5), seed=5)(t)
    for other in (other_seed, other_name, own_seed):
        assert np.corrcoef(same[0], other)[0, 1] < 0.5
    # sampled at other times (another simulation rate), the same curve
    fine = np.linspace(0, 41, 41001)
    np.testing.assert_allclose(steering_profile(random_spec(), seed=5)(fine)[::10], same[0], atol=1e-15)


def test_constant_and_ramp_steer():
    circle = parse({**BASE, "name": "c", "kind": "constant_steer", "steer": -0.05, "ramp_time": 2.0, "duration": 9})
    np.testing.assert_allclose(steering_profile(circle)(np.array([0.5, 2.0, 3.0, 8.0])), [0, -0.025, -0.05, -0.05])
    ramp = parse({**BASE, "name": "r", "kind": "ramp_steer", "steer_rate": 0.01, "max_steer": 0.05, "duration": 20})
    np.testing.assert_allclose(steering_profile(ramp)(np.array([0.0, 3.0, 6.0, 19.0])), [0, 0.02, 0.05, 0.05])
