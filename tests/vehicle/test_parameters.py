"""The vehicle file: the built-in car is complete, documented and validated; bad files are refused."""

from __future__ import annotations

import re

import pytest
import yaml

from ga_nas.errors import ConfigError
from ga_nas.vehicle import TwoTrackModel, builtin_vehicles, load_vehicle
from ga_nas.vehicle.parameters import VEHICLE_DIR, VehicleParameters

BUILTIN = VEHICLE_DIR / "midsize_fwd.yaml"


def test_the_builtin_car_is_a_mid_size_saloon(car):
    assert "midsize_fwd" in builtin_vehicles()
    assert 1200 <= car.mass <= 1300
    assert 2.4 <= car.wheelbase <= 2.6
    assert all(1.40 <= track <= 1.50 for track in (car.front.track, car.rear.track))
    assert car.drive.axle == "front" and car.tyre.file == "builtin:tvd3"
    front, rear = car.static_axle_loads()
    assert front + rear == pytest.approx(car.mass * car.gravity)
    assert front / (front + rear) == pytest.approx(car.cg_to_rear_axle / car.wheelbase)  # Eq. 5.10


def test_every_value_in_the_file_has_a_unit_or_meaning_comment():
    for number, line in enumerate(BUILTIN.read_text(encoding="utf-8").splitlines(), 1):
        code = line.split("#", 1)[0]
        if re.match(r"^\s*[a-z_]+:\s*\S", code) and not code.strip().endswith(">-"):
            assert "#" in line, f"line {number} has no comment: {line!r}"


def test_the_derived_numbers_in_the_file_header_are_the_models(car, tvd3):
    header = BUILTIN.read_text(encoding="utf-8")
    model = TwoTrackModel(car, tvd3)
    assert f"{model.Fz_static[0]:.0f} N front, {model.Fz_static[2]:.0f} N rear" in header
    gradient = car.body.mass * car.gravity * car.body.cg_height_above_roll_axis / (
        car.front.roll_stiffness + car.rear.roll_stiffness - model.roll_moment_gravity
    )
    assert f"{gradient * car.gravity / car.gravity:.3f} rad/g" in header
    assert f"total mass m = 1080 + 80 + 90 = {car.mass:.0f} kg" in header


def write(tmp_path, change):
    data = yaml.safe_load(BUILTIN.read_text(encoding="utf-8"))
    change(data)
    path = tmp_path / "car.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_an_unknown_key_is_refused_with_file_and_key(tmp_path):
    path = write(tmp_path, lambda d: d["front"].update(roll_stifness=1.0))
    with pytest.raises(ConfigError, match=r"car\.yaml: front\.roll_stifness: unknown key"):
        load_vehicle(path)


def test_a_negative_mass_is_refused(tmp_path):
    path = write(tmp_path, lambda d: d["body"].update(mass=-5))
    with pytest.raises(ConfigError, match=r"body\.mass: .*greater than 0.*\(got -5\)"):
        load_vehicle(path)


def test_a_body_that_would_fall_over_is_refused(tmp_path):
    path = write(tmp_path, lambda d: (d["front"].update(roll_stiffness=100.0), d["rear"].update(roll_stiffness=100.0)))
    with pytest.raises(ConfigError, match="falls over"):
        load_vehicle(path)


def test_a_relative_tyre_path_resolves_against_the_vehicle_file(tmp_path):
    path = write(tmp_path, lambda d: d["tyre"].update(file="tyres/my.tir"))
    params = load_vehicle(path.name, base_dir=tmp_path)
    assert params.tyre.file == str((tmp_path / "tyres" / "my.tir").resolve())


def test_unknown_builtin_and_missing_file_are_named():
    with pytest.raises(ConfigError, match=r"builtin:nope.*built-in: builtin:midsize_fwd"):
        load_vehicle("builtin:nope")
    with pytest.raises(ConfigError, match="no such file"):
        load_vehicle("no/such/car.yaml")


def test_parameters_are_frozen(car):
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        car.gravity = 1.0
    assert isinstance(car, VehicleParameters)
