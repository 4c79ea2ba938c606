"""Sampling designs: exact grids and sweeps, distributions that hold what they promise, seeds."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.config import validate
from ga_nas.config.dataset import GridPart, RandomPart, SweepPart
from ga_nas.config.distributions import Distribution, Values
from ga_nas.datasets.sampling import (
    axis_values,
    draw,
    grid_points,
    operating_points,
    random_points,
    sweep_angles,
    sweep_points,
)
from ga_nas.streams import derive, name_key


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


def dist(value) -> Distribution:
    return Distribution.model_validate(value)


# --------------------------------------------------------------------------- distributions


def test_uniform_lies_in_the_half_open_interval_and_has_the_right_moments():
    x = draw(dist({"uniform": [0.0, 0.25]}), 40_000, rng(1))
    assert x.min() > 0.0 and x.max() <= 0.25
    # mean 0.125, std 0.25/sqrt(12); the mean's standard error is ~3.6e-4
    assert abs(x.mean() - 0.125) < 2e-3
    assert abs(x.std() - 0.25 / np.sqrt(12)) < 2e-3


def test_uniform_never_draws_its_lower_end_even_for_a_tiny_interval():
    x = draw(dist({"uniform": [1.0, np.nextafter(1.0, 2.0)]}), 1000, rng(2))
    assert np.all(x == np.nextafter(1.0, 2.0))


def test_loguniform_is_uniform_in_the_logarithm():
    x = draw(dist({"loguniform": [1e-3, 1e1]}), 40_000, rng(3))
    assert x.min() > 1e-3 and x.max() <= 10.0
    logs = np.log10(x)
    assert abs(logs.mean() - (-1.0)) < 0.03  # uniform on (-3, 1]
    assert abs(np.mean(logs < -2) - 0.25) < 0.01


def test_normal_and_truncated_normal():
    x = draw(dist({"normal": {"mean": 4000, "std": 500}}), 40_000, rng(4))
    assert abs(x.mean() - 4000) < 15 and abs(x.std() - 500) < 10
    t = draw(dist({"normal": {"mean": 4000, "std": 500, "min": 3500, "max": 6000}}), 20_000, rng(4))
    assert t.min() >= 3500 and t.max() <= 6000
    assert t.mean() > 4000  # the cut removes the low side only


def test_choice_and_constant():
    x = draw(dist({"choice": [2000, 4000, 6000]}), 3000, rng(5))
    values, counts = np.unique(x, return_counts=True)
    assert values.tolist() == [2000.0, 4000.0, 6000.0]
    assert counts.min() > 900
    assert np.all(draw(dist(4000), 7, rng()) == 4000.0)


@settings(max_examples=40, deadline=None)
@given(
    low=st.floats(-10, 10),
    width=st.floats(1e-6, 10),
    n=st.integers(1, 200),
    seed=st.integers(0, 2**32),
)
def test_uniform_bounds_for_any_interval_and_seed(low, width, n, seed):
    high = low + width
    if not low < high:
        return
    x = draw(dist({"uniform": [low, high]}), n, rng(seed))
    assert x.shape == (n,)
    assert np.all(x > low) and np.all(x <= high)


# --------------------------------------------------------------------------- grids and sweeps


def test_axis_values():
    assert axis_values(Values.model_validate(3)).tolist() == [3.0]
    assert axis_values(Values.model_validate([1, 5, 2])).tolist() == [1.0, 5.0, 2.0]
    assert axis_values(Values.model_validate({"linspace": [0, 1, 5]})).tolist() == [0, 0.25, 0.5, 0.75, 1.0]


def test_grid_holds_every_requested_combination_exactly_once():
    part = validate(
        GridPart,
        {
            "kind": "grid",
            "alpha": {"linspace": [0.01, 0.25, 7]},
            "Fz": [2000, 4000, 6000],
            "friction": [0.3, 1.0],
            "gamma": [0.0, 0.02],
        },
    )
    points = grid_points(part)
    assert len(points) == part.n_rows == 7 * 3 * 2 * 2
    rows = list(zip(points.alpha, points.kappa, points.gamma, points.Fz, points.friction, strict=True))
    expected = set(itertools.product(np.linspace(0.01, 0.25, 7), [0.0], [0.0, 0.02], [2000.0, 4000.0, 6000.0], [0.3, 1.0]))
    assert set(rows) == expected and len(set(rows)) == len(rows)
    # alpha runs fastest, friction slowest
    assert points.alpha[:7].tolist() == np.linspace(0.01, 0.25, 7).tolist()
    assert np.all(points.friction[: len(points) // 2] == 0.3)


def test_sweep_angles():
    one_way = sweep_angles(-0.2, 0.2, 5, "one_way")
    assert np.array_equal(one_way, np.linspace(-0.2, 0.2, 5))
    assert np.allclose(one_way, [-0.2, -0.1, 0.0, 0.1, 0.2], rtol=0, atol=1e-15)
    there_and_back = sweep_angles(-0.2, 0.2, 5, "there_and_back")
    assert np.array_equal(there_and_back, np.concatenate([one_way, one_way[-2::-1]]))
    assert len(there_and_back) == 9 and there_and_back[4] == 0.2 and there_and_back[-1] == -0.2
    with pytest.raises(ValueError, match="direction"):
        sweep_angles(0, 1, 3, "sideways")


@pytest.mark.parametrize(("direction", "per_sweep"), [("one_way", 51), ("there_and_back", 101)])
def test_sweeps_at_every_load_and_friction_level(direction, per_sweep):
    part = validate(
        SweepPart,
        {"kind": "sweep", "alpha": [-0.25, 0.25], "n": 51, "direction": direction,
         "Fz": [2000, 4000, 6000], "friction": [1.0, 0.3]},
    )
    points = sweep_points(part)
    assert len(points) == part.n_rows == per_sweep * 6
    sweep = sweep_angles(-0.25, 0.25, 51, direction)
    for k, (friction, Fz) in enumerate(itertools.product([1.0, 0.3], [2000.0, 4000.0, 6000.0])):
        block = slice(k * per_sweep, (k + 1) * per_sweep)
        assert np.all(points.friction[block] == friction) and np.all(points.Fz[block] == Fz)
        assert np.array_equal(points.alpha[block], sweep)
    assert np.all(points.kappa == 0) and np.all(points.gamma == 0)


def test_sweep_load_variation_is_a_slow_sinusoid_about_each_set_value():
    part = validate(
        SweepPart,
        {"kind": "sweep", "alpha": [-0.2, 0.2], "n": 41, "Fz": [2000, 6000], "friction": [1.0],
         "load_variation": 0.15, "load_cycles": 2},
    )
    points = sweep_points(part)
    m = part.points_per_sweep
    for k, Fz in enumerate([2000.0, 6000.0]):
        load = points.Fz[k * m:(k + 1) * m]
        expect = Fz * (1 + 0.15 * np.sin(2 * np.pi * 2 * np.arange(m) / m))
        assert np.allclose(load, expect, rtol=1e-15)
        assert load.min() >= 0.85 * Fz - 1e-9 and load.max() <= 1.15 * Fz + 1e-9
    assert np.array_equal(points.alpha, sweep_points(part.model_copy(update={"load_variation": 0.0})).alpha)


# --------------------------------------------------------------------------- seeds


def random_part(**changes) -> RandomPart:
    data = {
        "kind": "random",
        "n": 500,
        "alpha": {"uniform": [0, 0.25]},
        "Fz": {"uniform": [2000, 6000]},
        "friction": {"uniform": [0.1, 1.2]},
        **changes,
    }
    return validate(RandomPart, data)


def test_random_points_are_reproducible_from_the_seed():
    part = random_part()
    a = random_points(part, derive(11, 0, "train"))
    b = random_points(part, derive(11, 0, "train"))
    c = random_points(part, derive(12, 0, "train"))
    for name in ("alpha", "Fz", "friction"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
        assert not np.array_equal(getattr(a, name), getattr(c, name))
    assert np.all(a.gamma == 0) and np.all(a.kappa == 0)


def test_each_variable_has_its_own_stream():
    seed = derive(11, 0, "train")
    a = random_points(random_part(), seed)
    b = random_points(random_part(Fz={"normal": {"mean": 4000, "std": 300, "min": 1000}}), seed)
    assert np.array_equal(a.alpha, b.alpha) and np.array_equal(a.friction, b.friction)
    assert not np.array_equal(a.Fz, b.Fz)
    # the variables do not share draws either
    assert not np.allclose((a.alpha - 0) / 0.25, (a.friction - 0.1) / 1.1)


def test_operating_points_dispatch_and_read_only_arrays():
    part = random_part(n=5)
    points = operating_points(part, derive(0))
    assert len(points) == 5 and set(points.as_dict()) == {"alpha", "kappa", "gamma", "Fz", "friction"}
    with pytest.raises(ValueError):
        points.alpha[0] = 1.0


def test_stream_keys():
    assert name_key("train") == name_key("train") != name_key("test")
    assert derive(5, 1, "Fy").spawn_key == (1, name_key("Fy"))
    assert derive(derive(5, 1), 2).spawn_key == (1, 2)
    with pytest.raises(TypeError):
        derive(-1)
