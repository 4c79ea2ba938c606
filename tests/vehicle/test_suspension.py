"""The MacPherson suspension model (thesis Sec. 5.4.1): closed-form statics in the design position,
equilibrium, the contributions of Fig. 5.14, the six sensor signals, and bad specs."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from ga_nas.columns import COLUMNS
from ga_nas.config.vehicle import SUSPENSION_COLUMNS
from ga_nas.datasets.vehicle_data import make_manoeuvre_dataset
from ga_nas.errors import ConfigError
from ga_nas.vehicle.suspension import SuspensionGeometry, suspension_forces, suspension_signals

DEG = np.pi / 180


@pytest.fixture(scope="module")
def geometry(car):
    return SuspensionGeometry.of_vehicle(car)


def test_design_position_has_the_files_scrub_radius_trail_and_kingpin_inclination(geometry, car):
    p = car.suspension
    scrub, trail = geometry.pose(0.0, 0.0).ground_offsets()
    assert scrub[0] == pytest.approx(p.scrub_radius, abs=1e-12)
    assert trail[0] == pytest.approx(p.mechanical_trail, abs=1e-12)
    e = geometry.pose(0.0, 0.0).axis[0]
    assert np.arctan2(-e[1], e[2]) == pytest.approx(p.kingpin_inclination, abs=1e-12)
    assert np.arctan2(-e[0], e[2]) == pytest.approx(car.steering.caster, abs=1e-12)
    assert geometry.pose(0.0, 0.0).B[0] == pytest.approx(geometry.B0)


def test_scrub_radius_and_trail_vary_with_steer_and_wishbone_angle(geometry):
    theta = np.array([0.0, 0.0, 0.0, 10 * DEG, -20 * DEG])
    delta = np.array([0.0, 30 * DEG, -30 * DEG, 0.0, 0.0])
    scrub, trail = geometry.pose(theta, delta).ground_offsets()
    assert np.ptp(trail[:3]) > 0.02  # a few centimetres at +-30 deg of steer (king-pin inclination)
    assert np.ptp(scrub[[0, 3, 4]]) > 1e-4
    assert np.ptp(trail[[0, 3, 4]]) > 1e-4


def test_no_tyre_force_no_link_force(geometry):
    theta = np.array([0.0, 0.1, -0.2])
    delta = np.array([0.0, 0.5, -0.7])
    forces = suspension_forces(geometry, theta, delta, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert np.all(forces.link_force == 0)
    assert np.all(forces.ball_joint == 0) and np.all(forces.strut_mount == 0)


def test_aligning_moment_alone_is_held_by_the_steering_arm(geometry, car):
    """Design position: the link is lateral, its joint l_K behind the axis: F_L = -Mz / l_K."""
    Mz = np.array([50.0, -20.0])
    forces = suspension_forces(geometry, np.zeros(2), np.zeros(2), 0.0, 0.0, 0.0, Mz)
    assert forces.link_force == pytest.approx(-Mz / car.suspension.steering_arm_length, rel=1e-12)


def test_design_position_moments_about_the_steering_axis_in_closed_form(geometry, car):
    """About the axis through G = (n, -r_s, 0) with e = (-tan tau, -tan sigma, 1)/|.|:
    M_Fx = -r_s Fx e_z, M_Fy = -n Fy e_z, M_Fz = -Fz e_z (r_s tan tau + n tan sigma)."""
    p = car.suspension
    r_s, n = p.scrub_radius, p.mechanical_trail
    tan_tau, tan_sigma = np.tan(car.steering.caster), np.tan(p.kingpin_inclination)
    e_z = 1 / np.sqrt(1 + tan_tau**2 + tan_sigma**2)
    Fx, Fy, Fz = 1200.0, -2100.0, 3000.0
    m = suspension_forces(geometry, np.zeros(1), np.zeros(1), Fx, Fy, Fz, 0.0).moments
    assert m["Fx"][0] == pytest.approx(-r_s * Fx * e_z, rel=1e-12)
    assert m["Fy"][0] == pytest.approx(-n * Fy * e_z, rel=1e-12)
    assert m["Fz"][0] == pytest.approx(-Fz * e_z * (r_s * tan_tau + n * tan_sigma), rel=1e-12)


def test_joint_forces_balance_the_carrier_and_leave_the_wishbone_free(geometry):
    rng = np.random.default_rng(4)
    k = 200
    theta, delta = rng.uniform(-0.3, 0.15, k), rng.uniform(-0.7, 0.7, k)
    Fx, Fy, Fz, Mz = rng.normal(0, 1500, k), rng.normal(0, 3000, k), rng.uniform(1000, 6000, k), rng.normal(0, 80, k)
    forces = suspension_forces(geometry, theta, delta, Fx, Fy, Fz, Mz, rng.normal(0, 300, k))
    assert forces.residual.max() < 1e-7
    pose = geometry.pose(theta, delta)
    pivot_moment = (np.cross(pose.B - geometry.A, -forces.ball_joint) * geometry.pivot_axis).sum(axis=1)
    assert np.abs(pivot_moment).max() < 1e-8
    # the link holds the whole moment about the steering axis
    arm = (pose.axis * np.cross(pose.K - pose.B, pose.link)).sum(axis=1)
    assert forces.link_force == pytest.approx(-forces.steering_moment / arm, rel=1e-9, abs=1e-9)


def test_strut_carries_most_of_the_vertical_load(geometry):
    theta = np.linspace(-20, 10, 13) * DEG
    forces = suspension_forces(geometry, theta, np.zeros_like(theta), 0.0, 0.0, 3000.0, 0.0)
    strut = -forces.strut_mount[:, 2] / 3000.0
    wishbone = -forces.ball_joint[:, 2] / 3000.0
    assert np.all((strut > 0.9) & (strut < 1.1)), strut
    link = forces.link_force * geometry.pose(theta, np.zeros_like(theta)).link[:, 2] / 3000.0
    assert np.allclose(strut + wishbone - link, 1.0, rtol=0, atol=1e-12)
    assert np.abs(link).max() < 0.02
    assert np.abs(wishbone).max() > 0.01  # ... and the wishbone the rest, away from the level position


def test_contributions_to_the_moment_about_the_steering_axis_are_of_the_order_of_Mz(geometry, car, tvd3):
    """Fig. 5.14: delta -45..45 deg, theta -20..10 deg, Fx = Fy with a resultant Fz (mu_u = 1), Fz = 3 kN
    in the design position rising with the strut's spring, the left suspension locked for the bar."""
    delta, theta = np.meshgrid(np.linspace(-45, 45, 31) * DEG, np.linspace(-20, 10, 16) * DEG)
    delta, theta = delta.ravel(), theta.ravel()
    bar = car.suspension.anti_roll_bar
    bar_roll = bar.torsional_stiffness * (car.front.track / bar.arm_length) ** 2
    spring_rate = 2 * (car.front.roll_stiffness - bar_roll) / car.front.track**2
    Fz = 3000.0 + spring_rate * geometry.wheel_travel(theta)
    assert Fz.min() > 0 and np.all(np.diff(Fz.reshape(16, 31)[:, 0]) > 0)  # Fz rises with theta
    planar = Fz / np.sqrt(2)
    arb = geometry.anti_roll_force(theta, np.zeros_like(theta))
    m = suspension_forces(geometry, theta, delta, planar, planar, Fz, 0.0, arb).moments
    alpha = np.linspace(-0.3, 0.3, 301)
    mz_peak = np.abs(tvd3.evaluate(alpha, np.full_like(alpha, 3000.0))["Mz"]).max()
    for name in ("Fx", "Fy", "Fz", "anti_roll"):
        peak = np.abs(m[name]).max()
        assert 0.1 * mz_peak < peak < 10 * mz_peak, (name, peak, mz_peak)


def test_signals_of_a_mirrored_manoeuvre_are_mirrored(geometry, car):
    rng = np.random.default_rng(1)
    n = 50
    steer, roll = rng.normal(0, 0.05, n), rng.normal(0, 0.03, n)
    Fx = rng.normal(200, 50, (n, 2))
    Fy, Fz, Mz = rng.normal(0, 2000, (n, 2)), rng.uniform(2500, 5000, (n, 2)), rng.normal(0, 40, (n, 2))
    a = suspension_signals(geometry, car, 3800.0, steer=steer, roll=roll, Fx=Fx, Fy=Fy, Fz=Fz, Mz=Mz)
    b = suspension_signals(geometry, car, 3800.0, steer=-steer, roll=-roll, Fx=Fx[:, ::-1], Fy=-Fy[:, ::-1],
                           Fz=Fz[:, ::-1], Mz=-Mz[:, ::-1])
    for name in ("wishbone", "wishbone_other", "kingpin_Fx", "link_force"):
        assert b[name] == pytest.approx(a[name][:, ::-1], rel=1e-9, abs=1e-9), name
    assert b["kingpin_Fy"] == pytest.approx(-a["kingpin_Fy"][:, ::-1], rel=1e-9, abs=1e-9)
    assert b["steer_wheel"] == pytest.approx(-a["steer_wheel"], rel=1e-9, abs=1e-12)


def test_steering_wheel_angle_is_the_ratio_times_the_road_wheel_angle_without_compliance(car):
    stiff = car.model_copy(update={"suspension": car.suspension.model_copy(update={"steering_compliance": 0.0})})
    g = SuspensionGeometry.of_vehicle(stiff)
    steer = np.linspace(-0.05, 0.05, 7)
    ones = np.ones((7, 2))
    out = suspension_signals(g, stiff, 3800.0, steer=steer, roll=np.zeros(7), Fx=0 * ones, Fy=1000 * ones,
                             Fz=3800 * ones, Mz=30 * ones)
    assert out["steer_wheel"][:, 0] == pytest.approx(car.suspension.steering_ratio * steer, rel=1e-14, abs=1e-15)
    assert np.all(out["wishbone"] == 0)  # no roll, static load: the design position


SPEC = {
    "kind": "manoeuvres",
    "name": "suspension_tiny",
    "seed": 5,
    "rate": 50,
    "wheels": ["FL", "FR"],
    "suspension": True,
    "manoeuvres": [
        {"name": "slalom_high", "kind": "slalom", "split": "test", "speed": 20, "friction": 0.8,
         "amplitude": 0.035, "frequency": 0.5, "lead_in": 0.5, "duration": 4},
        {"name": "random_low", "kind": "random_steer", "speed": 15, "friction": 0.4, "rms": 0.03,
         "bandwidth": 1.0, "lead_in": 0.5, "duration": 4},
    ],
    "validation": {"fraction": 0.25, "block": 1.0},
    "noise": {"wishbone": {"std": 0.001}, "steer_wheel": {"std": 0.004}, "link_force": {"std": 10}},
    "sensor_bias": {"kingpin_Fy": {"std": 20}},
}


@pytest.fixture(scope="module")
def suspension_data():
    return make_manoeuvre_dataset(copy.deepcopy(SPEC))


@pytest.fixture(scope="module")
def clean_suspension_data():
    return make_manoeuvre_dataset({**copy.deepcopy(SPEC), "noise": {}, "sensor_bias": {}})


def test_the_six_columns_are_present_finite_and_in_si_units(suspension_data):
    frame, meta = suspension_data
    assert list(frame.columns[-7:]) == [*SUSPENSION_COLUMNS, "split"]
    for name in SUSPENSION_COLUMNS:
        assert np.isfinite(frame[name].to_numpy()).all(), name
        assert meta["columns"][name]["unit"] == COLUMNS[name].unit
    assert {COLUMNS[c].unit for c in ("steer_wheel", "wishbone", "wishbone_other")} == {"rad"}
    assert {COLUMNS[c].unit for c in ("kingpin_Fx", "kingpin_Fy", "link_force")} == {"N"}
    # radians, not degrees: a 0.035 rad slalom at a ratio of 18 turns the steering wheel by ~0.6 rad
    slalom = frame[frame["manoeuvre"] == "slalom_high"]
    assert 0.5 < slalom["steer_wheel"].abs().max() < 0.9
    assert 0.005 < frame["wishbone"].abs().max() < 0.35
    # newtons, not kilonewtons: the ball joint carries a side force of the order of the tyre's
    assert 200 < frame["kingpin_Fy"].abs().max() < 20000
    assert frame["link_force"].abs().max() > 50


def test_wishbone_other_is_the_other_wheels_sensor(suspension_data):
    frame, _ = suspension_data
    fl, fr = frame[frame["wheel"] == "FL"], frame[frame["wheel"] == "FR"]
    assert np.array_equal(fl["wishbone_other"].to_numpy(), fr["wishbone"].to_numpy())
    assert np.array_equal(fr["wishbone_other"].to_numpy(), fl["wishbone"].to_numpy())
    assert np.array_equal(fl["steer_wheel"].to_numpy(), fr["steer_wheel"].to_numpy())


def test_suspension_travel_is_strongly_correlated_to_the_vertical_load(clean_suspension_data):
    frame, _ = clean_suspension_data
    fr = frame[frame["wheel"] == "FR"]
    X = np.column_stack([fr["wishbone"], fr["wishbone_other"], np.ones(len(fr))])
    coef, *_ = np.linalg.lstsq(X, fr["Fz"].to_numpy(), rcond=None)
    residual = fr["Fz"].to_numpy() - X @ coef
    assert 1 - residual.var() / fr["Fz"].var() > 0.85


def test_noise_goes_on_the_suspension_sensors_only(suspension_data, clean_suspension_data):
    noisy, meta = suspension_data
    clean, _ = clean_suspension_data
    assert np.array_equal(noisy["Fz"].to_numpy(), clean["Fz"].to_numpy())
    assert np.array_equal(noisy["kingpin_Fx"].to_numpy(), clean["kingpin_Fx"].to_numpy())
    diff = (noisy["wishbone"] - clean["wishbone"]).to_numpy()
    assert 0.0007 < diff.std() < 0.0013
    assert set(meta["sensor_bias"]) == {"kingpin_Fy"}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"wheels": ["FR", "RR"]}, "wheels must be FL and/or FR"),
        ({"suspension": False}, "noise on link_force, steer_wheel, wishbone: a suspension signal"),
        ({"noise": {"wishbone_other": {"std": 0.001}}}, "give them under noise.wishbone"),
    ],
)
def test_bad_suspension_specs_are_refused(change, message):
    from ga_nas.config.loading import validate
    from ga_nas.config.vehicle import ManoeuvreDatasetSpec

    spec = {**copy.deepcopy(SPEC), **change}
    with pytest.raises(ConfigError, match=message):
        validate(ManoeuvreDatasetSpec, spec, source="spec")


def test_a_vehicle_without_a_suspension_section_is_refused(car, tmp_path):
    import yaml

    doc = car.model_dump(mode="json", exclude={"suspension"})
    path = tmp_path / "car.yaml"
    path.write_text(yaml.safe_dump(doc))
    spec = {**copy.deepcopy(SPEC), "vehicle": str(path), "noise": {}, "sensor_bias": {}}
    with pytest.raises(ConfigError, match="has no 'suspension' section"):
        make_manoeuvre_dataset(spec)
