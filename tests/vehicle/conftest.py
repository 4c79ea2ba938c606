"""Fixtures of the vehicle model tests (defined in vehicle_helpers, with the plain helpers)."""

from vehicle_helpers import car, symmetric_tvd3, tvd3  # noqa: F401
