"""The two-track vehicle model of thesis Sec. 5.2.1: the car that drives the manoeuvres of Sec. 5.4.

- :func:`load_vehicle` / :class:`VehicleParameters`: a documented vehicle file
  (``builtin:midsize_fwd``: ``ga_nas/data/vehicles/midsize_fwd.yaml``).
- :class:`TwoTrackModel`: lateral velocity, yaw rate and roll, load transfer, camber from
  roll, tyre relaxation, a Magic Formula tyre per wheel, friction per wheel.
- :func:`simulate`: batched fixed-step RK4 of open-loop manoeuvres on friction maps.
- :class:`LinearSingleTrack`: the linear single-track model (Eq. 6.5).
- :mod:`~ga_nas.vehicle.suspension`: the McPherson strut's kinematics and statics (the car's
  suspension signals).

The data sets of manoeuvres are made from it by :mod:`ga_nas.datasets.vehicle_data`.
"""

from ga_nas.vehicle.friction import CompiledFriction, FrictionField, compile_friction
from ga_nas.vehicle.linear import LinearSingleTrack
from ga_nas.vehicle.manoeuvres import lane_change_amplitude, steering_profile
from ga_nas.vehicle.model import STATE_NAMES, TwoTrackModel
from ga_nas.vehicle.parameters import VehicleParameters, builtin_vehicles, load_vehicle
from ga_nas.vehicle.simulate import ManoeuvreInput, Trajectory, simulate
from ga_nas.vehicle.tyres import SteadyStateTyre, evaluate_wheels, load_tyre

__all__ = [
    "STATE_NAMES",
    "CompiledFriction",
    "FrictionField",
    "LinearSingleTrack",
    "ManoeuvreInput",
    "SteadyStateTyre",
    "Trajectory",
    "TwoTrackModel",
    "VehicleParameters",
    "builtin_vehicles",
    "compile_friction",
    "evaluate_wheels",
    "lane_change_amplitude",
    "load_tyre",
    "load_vehicle",
    "simulate",
    "steering_profile",
]
