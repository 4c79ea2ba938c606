"""Fixtures of the vehicle model tests: the built-in car, its TVD3 tyre, variants of both."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

from ga_nas.vehicle import (
    ManoeuvreInput,
    TwoTrackModel,
    VehicleParameters,
    compile_friction,
    load_tyre,
    load_vehicle,
    simulate,
)
from ga_nas.vehicle.friction import CompiledFriction

sys.path.insert(0, str(Path(__file__).parent))

TIR = Path(__file__).resolve().parents[2] / "ga_nas" / "data" / "tyres" / "pacejka2012_tvd3_reference_205_60R15_MF61.tir"
#: The TVD3 coefficients that make its curves asymmetric at zero slip (ply steer, conicity,
#: residual torque, rolling-resistance shifts of Fx): zeroed for the "symmetric" tyre.
OFFSETS = ("PHY1", "PHY2", "PVY1", "PVY2", "PHX1", "PHX2", "PVX1", "PVX2", "QHZ1", "QHZ2", "QDZ6", "QDZ7", "SSZ1")


@pytest.fixture(scope="session")
def car() -> VehicleParameters:
    return load_vehicle("builtin:midsize_fwd")


@pytest.fixture(scope="session")
def tvd3():
    return load_tyre("builtin:tvd3")


@pytest.fixture(scope="session")
def symmetric_tvd3(tmp_path_factory):
    """TVD3 without its offsets: Fy, Mz and Fx are odd in alpha (kappa) at zero camber."""
    text = TIR.read_text(encoding="utf-8")
    for name in OFFSETS:
        text, count = re.subn(rf"^({name}\s*=\s*)\S+", r"\g<1>0", text, flags=re.M)
        assert count == 1, name
    path = tmp_path_factory.mktemp("tyres") / "tvd3_symmetric.tir"
    path.write_text(text, encoding="utf-8")
    return load_tyre(path)


def variant(params: VehicleParameters, **changes) -> VehicleParameters:
    """A copy of ``params`` with ``section__key=value`` changes, validated again."""
    data = params.model_dump()
    for dotted, value in changes.items():
        node = data
        *path, key = dotted.split("__")
        for part in path:
            node = node[part]
        node[key] = value
    return VehicleParameters.model_validate(data)


def no_camber_change(params: VehicleParameters) -> VehicleParameters:
    """Static camber only: no camber from roll, none from steering through the caster."""
    return variant(params, front__roll_camber=0.0, rear__roll_camber=0.0, steering__caster=0.0)


def run(model: TwoTrackModel, manoeuvres, *, rate: float = 100.0, substeps: int = 1):
    """Simulate ``(speed, steer(t), friction, duration)`` tuples; friction a number or a compiled map."""
    inputs = [
        ManoeuvreInput(
            speed, steer, friction if isinstance(friction, CompiledFriction) else compile_friction_number(friction),
            duration,
        )
        for speed, steer, friction, duration in manoeuvres
    ]
    return simulate(model, inputs, rate=rate, substeps=substeps)


def compile_friction_number(mu: float) -> CompiledFriction:
    from ga_nas.config.vehicle import UniformFriction

    return compile_friction(UniformFriction(mu=mu))


def ramp_to(steer: float, ramp: float = 1.0):
    return lambda t: steer * np.clip(np.asarray(t) / ramp, 0.0, 1.0)
