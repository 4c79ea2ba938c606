"""The tyre's camber from the suspension kinematics (``camber: kinematic``, issue 19 point 6):
the geometry's camber against the pose's carrier (oracle) and in closed form, the simulated
tyre's camber against the kinematic camber at the sampled wishbone angle and steer, the
wishbone rate signal, and the default (``roll``) that keeps the data of older runs."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from vehicle_helpers import run

from ga_nas.config.vehicle import ManoeuvreDatasetSpec
from ga_nas.datasets.vehicle_data import make_manoeuvre_dataset
from ga_nas.errors import ConfigError
from ga_nas.vehicle.model import TwoTrackModel
from ga_nas.vehicle.suspension import SuspensionGeometry, suspension_signals

DEG = np.pi / 180
SIDE = np.array([1.0, -1.0])  # FL, FR


@pytest.fixture(scope="module")
def geometry(car):
    return SuspensionGeometry.of_vehicle(car)


def test_camber_is_that_of_the_poses_spin_axis(geometry):
    rng = np.random.default_rng(1)
    theta, delta = rng.uniform(-0.3, 0.3, 50), rng.uniform(-0.5, 0.5, 50)
    pose = geometry.pose(theta, delta)
    assert geometry.camber(theta, delta) == pytest.approx(np.arcsin(pose.carrier_y[:, 2]), abs=1e-14)
    # a static camber g0 = -static tilts the spin axis in the carrier: cos g0 y_c + sin g0 z_c
    static = -0.02
    carrier_z = np.cross(pose.carrier_x, pose.carrier_y)
    spin = np.cos(-static) * pose.carrier_y + np.sin(-static) * carrier_z
    assert geometry.camber(theta, delta, static) == pytest.approx(np.arcsin(spin[:, 2]), abs=1e-14)


def test_camber_in_closed_form_in_the_design_position(geometry, car):
    assert geometry.camber(0.0, 0.0) == pytest.approx(0.0, abs=1e-15)
    assert geometry.camber(0.0, 0.0, -0.0087) == pytest.approx(0.0087, abs=1e-15)  # ISO-W: top inboard
    # d gamma / d delta = e0_x (the spin axis y turns about e0: d y / d delta = e0 x y, whose z is e0_x)
    tc, tk = np.tan(car.steering.caster), np.tan(car.suspension.kingpin_inclination)
    h = 1e-6
    slope = (geometry.camber(0.0, h) - geometry.camber(0.0, -h)) / (2 * h)
    assert slope == pytest.approx(-tc / np.sqrt(1 + tc**2 + tk**2), rel=1e-8)


def test_camber_at_minus_20_degrees_of_wishbone_sway(geometry):
    """The figure issue 19 quotes: -3.8 deg at theta = -20 deg (the wheel down, top outboard)."""
    assert geometry.camber(-20 * DEG, 0.0) / DEG == pytest.approx(-3.82, abs=0.005)


def test_the_simulated_tyres_camber_is_the_kinematic_camber_at_the_sampled_theta_and_delta(car, tvd3, geometry):
    model = TwoTrackModel(car, tvd3, camber="kinematic")
    slalom = (20.0, lambda t: 0.05 * np.sin(2 * np.pi * 0.6 * np.asarray(t)), 0.8, 3.0)
    (tr,) = run(model, [slalom])
    front = [0, 1]
    theta = suspension_signals(
        geometry, car, float(model.Fz_static[0]), steer=tr.vehicle["steer"], roll=tr.vehicle["roll"],
        **{k: tr.wheel[k][:, front] for k in ("Fx", "Fy", "Fz", "Mz")},
    )["wishbone"]
    roll = tr.vehicle["roll"][:, None]
    expected = SIDE * geometry.camber(theta, SIDE * tr.vehicle["steer"][:, None], car.front.static_camber) + roll
    assert np.ptp(theta) > 0.01 and np.ptp(expected) > 0.005
    assert tr.wheel["gamma"][:, front] == pytest.approx(expected, abs=1e-12)
    # the rear wheels keep Eqs. 5.8-5.9 (static camber plus the rear axle's roll camber)
    rear = -np.array([1.0, -1.0]) * car.rear.static_camber + car.rear.roll_camber * roll
    assert tr.wheel["gamma"][:, 2:] == pytest.approx(rear, abs=1e-15)
    # and it is not the roll camber
    (by_roll,) = run(TwoTrackModel(car, tvd3), [slalom])
    assert np.abs(by_roll.wheel["gamma"][:, front] - tr.wheel["gamma"][:, front]).max() > 1e-3


SPEC = {
    "kind": "manoeuvres", "name": "camber", "seed": 4, "rate": 50, "wheels": ["FL", "FR"], "suspension": True,
    "manoeuvres": [{"name": "slalom", "kind": "slalom", "speed": 20, "friction": 0.8, "amplitude": 0.05,
                    "frequency": 0.6, "lead_in": 0.5, "duration": 3}],
}


def _body_roll(frame, geometry, car):
    """gamma - s camber(wishbone, s steer): the body's roll if the tyre has the kinematic camber."""
    side = np.where(frame["wheel"] == "FL", 1.0, -1.0)
    kin = side * geometry.camber(frame["wishbone"].to_numpy(), side * frame["steer"].to_numpy(),
                                 car.front.static_camber)
    rest = frame["gamma"].to_numpy() - kin
    return rest[frame["wheel"] == "FL"], rest[frame["wheel"] == "FR"]


def test_a_kinematic_camber_dataset_has_the_kinematic_camber_on_both_front_wheels(geometry, car):
    frame, sidecar = make_manoeuvre_dataset({**copy.deepcopy(SPEC), "camber": "kinematic"})
    left, right = _body_roll(frame, geometry, car)
    assert left == pytest.approx(right, abs=1e-12)  # the same body roll under both wheels
    assert np.ptp(left) > 1e-3
    assert sidecar.spec["camber"] == "kinematic"
    roll_frame, roll_sidecar = make_manoeuvre_dataset(copy.deepcopy(SPEC))
    left, right = _body_roll(roll_frame, geometry, car)
    assert np.abs(left - right).max() > 1e-3  # the roll camber is not the kinematic camber
    assert "camber" not in roll_sidecar.spec and "wishbone_rate" not in roll_sidecar.spec  # as older sidecars


def test_the_default_camber_is_the_roll_camber_of_the_runs_made_before_the_option():
    spec = ManoeuvreDatasetSpec.model_validate(SPEC)
    assert spec.camber == "roll" and spec.wishbone_rate is False
    assert "camber" not in spec.model_dump(mode="json")
    assert ManoeuvreDatasetSpec.model_validate({**SPEC, "camber": "kinematic"}).model_dump(mode="json")["camber"] == "kinematic"


def test_wishbone_rate_is_the_time_derivative_of_the_wishbone_angle():
    frame, _ = make_manoeuvre_dataset({**copy.deepcopy(SPEC), "wishbone_rate": True})
    assert list(frame.columns)[-3:] == ["link_force", "wishbone_rate", "split"]
    for wheel in ("FL", "FR"):
        rows = frame[frame["wheel"] == wheel]
        t, theta, rate = (rows[c].to_numpy() for c in ("t", "wishbone", "wishbone_rate"))
        assert rate[1:-1] == pytest.approx((theta[2:] - theta[:-2]) / (t[2:] - t[:-2]), abs=1e-12)
        assert np.abs(rate).max() > 0.01  # rad/s in a 0.6 Hz slalom
    plain, _ = make_manoeuvre_dataset(copy.deepcopy(SPEC))
    assert "wishbone_rate" not in plain.columns
    noisy, _ = make_manoeuvre_dataset({**copy.deepcopy(SPEC), "wishbone_rate": True,
                                       "noise": {"wishbone_rate": {"std": 0.01}}})
    assert 0.005 < np.std(noisy["wishbone_rate"] - frame["wishbone_rate"]) < 0.02


@pytest.mark.parametrize(("change", "message"), [
    ({"wishbone_rate": True, "suspension": False, "wheels": ["FR"]}, "wishbone_rate: true is a suspension signal"),
    ({"noise": {"wishbone_rate": {"std": 0.01}}}, "set wishbone_rate: true"),
    ({"camber": "bump"}, "camber"),
])
def test_bad_camber_and_wishbone_rate_settings_are_refused(change, message):
    with pytest.raises(ConfigError, match=message):
        make_manoeuvre_dataset({**copy.deepcopy(SPEC), **change})


def test_kinematic_camber_needs_a_suspension_section(car, tvd3):
    with pytest.raises(ConfigError, match="suspension"):
        TwoTrackModel(car.model_copy(update={"suspension": None}), tvd3, camber="kinematic")
    with pytest.raises(ConfigError, match="camber must be roll or kinematic"):
        TwoTrackModel(car, tvd3, camber="body")
