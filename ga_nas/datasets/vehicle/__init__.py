"""The two-track vehicle model (thesis Sec. 5.2.1) and the manoeuvre datasets (Sec. 5.4).

- :func:`load_vehicle` / :class:`VehicleParameters`: a documented vehicle file
  (``builtin:midsize_fwd``: ``ga_nas/data/vehicles/midsize_fwd.yaml``).
- :class:`TwoTrackModel`: lateral velocity, yaw rate and roll, load transfer, camber from
  roll, tyre relaxation, a Magic Formula tyre per wheel, friction per wheel.
- :func:`simulate`: batched fixed-step RK4 of open-loop manoeuvres on friction maps.
- :class:`LinearSingleTrack`: the linear single-track model (Eq. 6.5).
- :func:`make_manoeuvre_dataset`: a manoeuvre spec (``configs/datasets/manoeuvres.yaml``) ->
  ``(frame, sidecar)`` in the long format (one row per time step and wheel);
  :func:`wide_view` pivots it to one row per time step.
"""

from ga_nas.datasets.vehicle.dataset import MANOEUVRE_COLUMNS, build_model, make_manoeuvre_dataset, wide_view
from ga_nas.datasets.vehicle.friction import CompiledFriction, FrictionField, compile_friction
from ga_nas.datasets.vehicle.linear import LinearSingleTrack
from ga_nas.datasets.vehicle.manoeuvres import lane_change_amplitude, steering_profile
from ga_nas.datasets.vehicle.model import STATE_NAMES, TwoTrackModel
from ga_nas.datasets.vehicle.parameters import VehicleParameters, builtin_vehicles, load_vehicle
from ga_nas.datasets.vehicle.simulate import ManoeuvreInput, Trajectory, simulate
from ga_nas.datasets.vehicle.tyres import SteadyStateTyre, evaluate_wheels, load_tyre

__all__ = [
    "MANOEUVRE_COLUMNS",
    "STATE_NAMES",
    "CompiledFriction",
    "FrictionField",
    "LinearSingleTrack",
    "ManoeuvreInput",
    "SteadyStateTyre",
    "Trajectory",
    "TwoTrackModel",
    "VehicleParameters",
    "build_model",
    "builtin_vehicles",
    "compile_friction",
    "evaluate_wheels",
    "lane_change_amplitude",
    "load_tyre",
    "load_vehicle",
    "make_manoeuvre_dataset",
    "simulate",
    "steering_profile",
    "wide_view",
]
