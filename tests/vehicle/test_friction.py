"""Friction maps: each kind gives the documented mu, edges ramp over the transition length."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.config.vehicle import LaneFriction, PatchFriction, SegmentFriction, UniformFriction
from ga_nas.vehicle import FrictionField, compile_friction


def test_uniform():
    mu = compile_friction(UniformFriction(mu=0.4))
    assert np.all(mu(np.array([-1e3, 0, 1e3]), np.array([5, 0, -5])) == 0.4)
    assert mu.levels == (0.4,)


def test_lanes_change_with_lateral_position_and_ramp_at_the_edges():
    mu = compile_friction(LaneFriction(kind="lanes", boundaries=[0.0, 3.5], mu=[0.4, 0.8, 0.2], transition=0.5))
    Y = np.array([-10.0, -0.25, 0.0, 0.25, 1.0, 3.5, 10.0])
    np.testing.assert_allclose(mu(np.zeros_like(Y), Y), [0.4, 0.4, 0.6, 0.8, 0.8, 0.5, 0.2])
    assert mu.levels == (0.2, 0.4, 0.8)
    # along the road nothing changes
    np.testing.assert_allclose(mu(np.array([-500.0, 0.0, 500.0]), np.full(3, 1.0)), 0.8)


def test_segments_change_with_distance_and_a_hard_edge_without_transition():
    mu = compile_friction(SegmentFriction(kind="segments", boundaries=[100.0], mu=[0.8, 0.3], transition=0.0))
    np.testing.assert_allclose(mu(np.array([99.999, 100.0, 300.0]), np.zeros(3)), [0.8, 0.3, 0.3])


def test_a_later_patch_covers_an_earlier_one():
    spec = PatchFriction(
        kind="patches", base=0.9, transition=0.0,
        patches=[{"x": [0, 10], "y": [-5, 5], "mu": 0.5}, {"x": [5, 20], "y": [0, 1], "mu": 0.1}],
    )
    mu = compile_friction(spec)
    X = np.array([-1.0, 2.0, 6.0, 6.0, 15.0, 15.0])
    Y = np.array([0.0, 0.0, 0.5, -1.0, 0.5, 2.0])
    np.testing.assert_allclose(mu(X, Y), [0.9, 0.5, 0.1, 0.5, 0.1, 0.9])


def test_a_field_evaluates_each_manoeuvre_on_its_own_map():
    maps = [
        compile_friction(UniformFriction(mu=0.3)),
        compile_friction(LaneFriction(kind="lanes", boundaries=[0.0], mu=[0.4, 0.8], transition=0.0)),
    ]
    field = FrictionField(maps)
    X = np.zeros((2, 4))
    Y = np.array([[0.7, -0.7, 0.7, -0.7]] * 2)
    np.testing.assert_allclose(field(X, Y), [[0.3] * 4, [0.8, 0.4, 0.8, 0.4]])


def test_patch_bounds_must_be_ordered():
    with pytest.raises(ValueError, match="lower bound"):
        PatchFriction(kind="patches", base=0.8, patches=[{"x": [5, 1], "mu": 0.4}])
    with pytest.raises(ValueError, match="one value more"):
        LaneFriction(kind="lanes", boundaries=[0.0, 1.0], mu=[0.4, 0.8])
