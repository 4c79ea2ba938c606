"""The two-track model: its linear limit is Eq. 6.5, the balances hold, the tyres saturate as they should."""

from __future__ import annotations

import numpy as np
import pytest
from brush import BrushTyre as OffsetBrush
from brush import SmoothTyre
from vehicle_helpers import no_camber_change, ramp_to, run, variant

from ga_nas.config.vehicle import LaneChange, LaneFriction
from ga_nas.errors import ConfigError
from ga_nas.tyres import BrushTyre
from ga_nas.vehicle import (
    LinearSingleTrack,
    TwoTrackModel,
    compile_friction,
    evaluate_wheels,
    lane_change_amplitude,
    steering_profile,
)
from ga_nas.vehicle.model import STATE_NAMES

SPEEDS = (10.0, 20.0, 30.0)
STEER = 0.003  # rad: about 0.1 to 0.6 m/s^2, the linear range


class WithoutAligningMoment:
    """A tyre whose aligning moment is zero, like the tyres of Eq. 6.5."""

    def __init__(self, tyre):
        self.tyre = tyre
        self.coefficients = tyre.coefficients

    def evaluate(self, alpha, Fz, **kwargs):
        out = dict(self.tyre.evaluate(alpha, Fz, **kwargs))
        out["Mz"] = np.zeros_like(out["Mz"])
        return out


def steady_yaw_rates(model, speeds=SPEEDS, steer=STEER, duration=8.0):
    """Final yaw rate of +steer and -steer at each speed; checks that the motion has settled."""
    cases = [(V, ramp_to(s), 0.8, duration) for V in speeds for s in (steer, -steer)]
    out = run(model, cases)
    for tr in out:
        assert abs(tr.vehicle["yaw_acceleration"][-1]) < 1e-7 and abs(tr.vehicle["roll_rate"][-1]) < 1e-7
    r = np.array([tr.vehicle["yaw_rate"][-1] for tr in out]).reshape(len(speeds), 2)
    return r, out


@pytest.fixture(scope="module")
def linear_limit(car, symmetric_tvd3):
    """The model's linear limit: the TVD3 without its offsets, camber only static (see the docstring
    of test_steady_yaw_rate_is_eq_6_5): with and without the aligning moment."""
    params = no_camber_change(car)
    with_mz = TwoTrackModel(params, symmetric_tvd3)
    without_mz = TwoTrackModel(params, WithoutAligningMoment(symmetric_tvd3))
    return with_mz, steady_yaw_rates(with_mz)[0], without_mz, steady_yaw_rates(without_mz)[0]


def test_steady_yaw_rate_is_eq_6_5_at_small_steer(linear_limit):
    """Eq. 6.5 with the axle cornering stiffnesses of the same tyres at the static loads.

    Set up so that the two-track model's linear limit is what is compared: the tyre without
    its offsets (ply steer, conicity, residual torque, which load transfer turns into a side
    force that Eq. 6.5 has not got) and without camber from roll and steering (a camber thrust
    Eq. 6.5 has not got either). Left in: the roll degree of freedom, load transfer, the exact
    slip kinematics with the track widths, relaxation, the drive force and combined slip; their
    effects vanish or are of second order at small steer. With the tyres' aligning moments the
    reference is Eq. 6.5 with the aligning stiffnesses added to the yaw equation; with a tyre
    whose Mz is zero it is Eq. 6.5 itself. Both agree within 0.5 % (the brief asked for 2 %).
    """
    with_mz, r_with, without_mz, r_without = linear_limit
    reference_with = LinearSingleTrack.from_model(with_mz, aligning=True)
    reference = LinearSingleTrack.from_model(without_mz)
    assert reference.CM_f == 0 and reference_with.CM_f > 0
    for i, V in enumerate(SPEEDS):
        for j, steer in enumerate((STEER, -STEER)):
            assert r_with[i, j] == pytest.approx(reference_with.steady_state(V, steer)[1], rel=5e-3)
            assert r_without[i, j] == pytest.approx(reference.steady_state(V, steer)[1], rel=5e-3)


def test_the_aligning_moment_reduces_the_yaw_gain_as_the_extended_eq_6_5_says(linear_limit):
    with_mz, r_with, _, r_without = linear_limit
    ratio_model = r_with[:, 0] / r_without[:, 0]
    lin_with = LinearSingleTrack.from_model(with_mz, aligning=True)
    lin = LinearSingleTrack.from_model(with_mz)
    ratio_linear = np.array([lin_with.yaw_rate_gain(V) / lin.yaw_rate_gain(V) for V in SPEEDS])
    assert np.all(ratio_model < 1)
    np.testing.assert_allclose(ratio_model, ratio_linear, rtol=5e-3)


@pytest.fixture(scope="module")
def full_car_small_steer(car, tvd3):
    model = TwoTrackModel(car, tvd3)
    return model, steady_yaw_rates(model, speeds=(20.0,))[0]


def test_the_mirrored_tyres_make_the_car_symmetric(full_car_small_steer, car, tvd3):
    """With the TVD3's offsets and camber: the response to -delta mirrors that to +delta, and a
    car driving straight stays straight (the offsets of left and right cancel)."""
    _, r = full_car_small_steer
    assert r[0, 1] == pytest.approx(-r[0, 0], rel=1e-9)
    (straight,) = run(TwoTrackModel(car, tvd3), [(25.0, lambda t: 0 * np.asarray(t), 0.8, 3.0)])
    assert np.abs(straight.vehicle["yaw_rate"]).max() < 1e-12
    assert np.abs(straight.vehicle["Y"]).max() < 1e-9
    assert abs(straight.wheel["Fy"][-1].sum()) < 1e-9  # the offsets cancel per axle
    assert abs(straight.wheel["Fy"][-1, 0]) > 30  # though each tyre pulls


def test_camber_from_roll_adds_understeer(full_car_small_steer, car, tvd3):
    _, r_full = full_car_small_steer
    r_upright = steady_yaw_rates(TwoTrackModel(no_camber_change(car), tvd3), speeds=(20.0,))[0]
    assert r_full[0, 0] < 0.97 * r_upright[0, 0]


def test_right_wheels_see_the_mirrored_tyre(tvd3):
    alpha = np.array([[0.03, 0.03, -0.02, -0.02]])
    gamma = np.array([[0.01, 0.01, -0.02, -0.02]])
    Fz = np.array([[3000.0, 4500.0, 2000.0, 2500.0]])
    kappa = np.array([[0.01, 0.01, 0.0, 0.0]])
    friction = np.array([[1.0, 0.5, 1.0, 0.5]])
    out = evaluate_wheels(tvd3, alpha, Fz, gamma, kappa, friction, full=True)
    for i, side in enumerate((1, -1, 1, -1)):
        direct = tvd3.evaluate(side * alpha[0, i], Fz[0, i], gamma=side * gamma[0, i], kappa=kappa[0, i],
                               friction=friction[0, i])
        assert out["Fy"][0, i] == pytest.approx(side * direct["Fy"])
        assert out["Mz"][0, i] == pytest.approx(side * direct["Mz"])
        assert out["Fx"][0, i] == pytest.approx(direct["Fx"])
        assert out["mu_u"][0, i] == pytest.approx(side * direct["mu_u"])
        assert out["mu"][0, i] == pytest.approx(direct["mu"])


# --------------------------------------------------------------------------- large motions


@pytest.fixture(scope="module")
def hard_driving(car, tvd3):
    """Steer ramps into saturation on mu 0.4 and 0.8, and a slalom on a mu-split road."""
    model = TwoTrackModel(car, tvd3)
    split = compile_friction(LaneFriction(kind="lanes", boundaries=[0.0], mu=[0.4, 0.8]))
    cases = [
        (20.0, ramp_to(0.12, 6.0), 0.4, 6.0),
        (20.0, ramp_to(-0.12, 6.0), 0.8, 6.0),
        (20.0, lambda t: 0.03 * np.sin(2 * np.pi * 0.5 * np.asarray(t)), split, 6.0),
    ]
    return model, run(model, cases)


def test_the_wheel_loads_add_up_to_the_weight_at_every_step(hard_driving):
    model, trajectories = hard_driving
    for tr in trajectories:
        assert not tr.lift_off.any()
        np.testing.assert_allclose(tr.wheel["Fz"].sum(axis=1), model.m * model.g, rtol=1e-12)


def test_side_forces_stay_within_the_friction_at_every_step(hard_driving):
    _, trajectories = hard_driving
    for tr in trajectories:
        limit = tr.wheel["mu"] * tr.wheel["Fz"]
        assert np.all(np.abs(tr.wheel["Fy"]) <= limit)
        assert np.all(np.abs(tr.wheel["Fy"].sum(axis=1)) <= limit.sum(axis=1))
    # and the steer ramps do reach the limit
    assert np.abs(trajectories[0].wheel["mu_u"][:, :2]).max() > 0.98
    assert np.abs(trajectories[1].vehicle["ay"]).max() > 0.85 * 0.8 * 9.81


def test_the_road_friction_is_sampled_under_each_wheel(hard_driving):
    model, trajectories = hard_driving
    tr = trajectories[2]
    psi = tr.vehicle["heading"][:, None]
    Y_contact = tr.vehicle["Y"][:, None] + model.x_w * np.sin(psi) + model.y_w * np.cos(psi)
    expected = compile_friction(LaneFriction(kind="lanes", boundaries=[0.0], mu=[0.4, 0.8]))(
        np.zeros_like(Y_contact), Y_contact
    )
    np.testing.assert_allclose(tr.wheel["mu_road"], expected, atol=1e-12)
    np.testing.assert_allclose(tr.wheel["friction"], tr.wheel["mu_road"] / model.mu_reference)
    assert set(np.round(tr.wheel["mu_road"][0], 6)) == {0.4, 0.8}  # a mu-split: left high, right low
    # the right-hand (low) wheels use more of their friction
    assert np.abs(tr.wheel["mu_u"][:, 1]).max() > 1.3 * np.abs(tr.wheel["mu_u"][:, 0]).max()


def test_road_mu_is_the_tyres_peak_muy_at_the_reference_load(car, tvd3):
    model = TwoTrackModel(car, tvd3)
    assert model.friction_reference_load == 4000.0  # the TVD3's FNOMIN
    for mu_road in (0.4, 0.8, 1.1):
        out = tvd3.evaluate(0.0, 4000.0, friction=model.friction_scale(mu_road))
        assert float(out["mu"]) == pytest.approx(mu_road, rel=1e-12)


def test_load_transfer_is_eq_5_11_at_every_step(hard_driving, car):
    """Eq. 5.11 recomputed from the recorded roll, roll rate, accelerations and side forces."""
    model, trajectories = hard_driving
    for tr in trajectories:
        steer = tr.vehicle["steer"][:, None] * model.steered
        Y = tr.wheel["Fx"] * np.sin(steer) + tr.wheel["Fy"] * np.cos(steer)
        for params, lever, wheels in (
            (car.front, car.cg_to_front_axle, [0, 1]), (car.rear, -car.cg_to_rear_axle, [2, 3])
        ):
            transfer = (
                -params.roll_stiffness * tr.vehicle["roll"]
                - params.roll_damping * tr.vehicle["roll_rate"]
                + params.unsprung_mass * (params.roll_centre_height - params.wheel_centre_height)
                * (tr.vehicle["ay"] + lever * tr.vehicle["yaw_acceleration"])
                - params.roll_centre_height * Y[:, wheels].sum(axis=1)
            ) / params.track
            left, right = tr.wheel["Fz"][:, wheels[0]], tr.wheel["Fz"][:, wheels[1]]
            # within the residual of the one fixed-point pass per stage
            np.testing.assert_allclose((left - right) / 2, transfer, atol=2.0)
            assert np.abs(transfer).max() > 300


def test_a_steady_circle_balances(car, tvd3):
    model = TwoTrackModel(car, tvd3, load_iterations=3)
    (tr,) = run(model, [(15.0, ramp_to(0.05, 1.0), 0.8, 5.0)])
    V, r, ay, phi = 15.0, tr.vehicle["yaw_rate"][-1], tr.vehicle["ay"][-1], tr.vehicle["roll"][-1]
    assert ay == pytest.approx(V * r, rel=1e-6)  # dVy/dt = 0
    steer = tr.vehicle["steer"][-1] * model.steered
    Y = tr.wheel["Fx"][-1] * np.sin(steer) + tr.wheel["Fy"][-1] * np.cos(steer)
    assert Y.sum() == pytest.approx(model.m * ay, rel=1e-6)
    roll_gradient = car.body.mass * car.body.cg_height_above_roll_axis / (model.roll_stiffness - model.roll_moment_gravity)
    assert phi == pytest.approx(roll_gradient * ay, rel=1e-6)
    # the drive force holds the speed: rolling resistance, drag and the steering drag
    X = tr.wheel["Fx"][-1] * np.cos(steer) - tr.wheel["Fy"][-1] * np.sin(steer)
    needed = model.road_load(np.array([V]))[0] - model.m * r * tr.vehicle["Vy"][-1]
    assert X.sum() == pytest.approx(needed, abs=0.01)
    assert tr.wheel["Fx"][-1, 0] == pytest.approx(tr.wheel["Fx"][-1, 1], abs=0.01)  # open differential


def test_relaxation_is_a_first_order_lag_with_time_constant_l_over_v(car, tvd3):
    model = TwoTrackModel(car, tvd3)
    V = np.array([20.0])
    state, guess = model.initial_state(V)
    state[0, STATE_NAMES.index("Vy")] = 0.3
    deriv, _, out = model.stage(state, V, np.zeros(1), _uniform(0.8), guess)
    u = V[0] - 0.0 * model.y_w
    kinematic = np.arctan2(0.3, u)
    length = car.tyre.relaxation_length * (out.Fz[0] / car.tyre.relaxation_reference_load) ** 0.5
    np.testing.assert_allclose(deriv[0, 7:], np.hypot(u, 0.3) / length * kinematic, rtol=1e-12)
    assert model.relaxation_length(np.array([4000.0]))[0] == pytest.approx(0.6)


def _uniform(mu):
    from ga_nas.vehicle import FrictionField
    from ga_nas.vehicle.friction import CompiledFriction

    return FrictionField([CompiledFriction(mu)])


# --------------------------------------------------------------------------- lane change


def test_a_lane_change_saturates_the_front_tyres_on_low_friction_only(car, tvd3):
    model = TwoTrackModel(car, tvd3)
    spec = LaneChange(name="lc", kind="lane_change", speed=20.0, friction=0.8, lateral_offset=3.5, steer_period=2.0)
    gain = LinearSingleTrack.from_model(model, aligning=True).curvature_gain(20.0)
    steer = steering_profile(spec, curvature_gain=gain)
    high, low = run(model, [(20.0, steer, 0.8, 5.0), (20.0, steer, 0.4, 5.0)])
    def saturation(tr):  # the share of the friction circle used, drive force included
        w = tr.wheel
        return (np.hypot(w["Fx"], w["Fy"]) / (w["mu"] * w["Fz"]))[:, :2].max()

    front_high, front_low = saturation(high), saturation(low)
    assert front_low > 0.95
    assert front_high < 0.8
    # on high friction the car does change lanes (about 3.5 m, quasi-static design)
    assert high.vehicle["Y"][-1] == pytest.approx(3.5, rel=0.25)
    assert lane_change_amplitude(spec, gain) == pytest.approx(np.abs(high.vehicle["steer"]).max(), rel=1e-3)


# --------------------------------------------------------------------------- numerics


def test_rk4_is_fourth_order_with_a_smooth_tyre_and_the_loop_converged(car):
    """The integrator alone: a smooth tyre (the Magic Formula has sign switches at zero slip),
    a constant relaxation length (to allow long steps), ten fixed-point passes per stage."""
    params = variant(car, tyre__relaxation_load_exponent=0.0)
    model = TwoTrackModel(params, SmoothTyre(), load_iterations=10)
    steer = lambda t: 0.03 * np.sin(np.pi * np.asarray(t) / 2.0) ** 2  # noqa: E731 - smooth from t = 0
    finals = {}
    for substeps in (1, 2, 4, 16):
        (tr,) = run(model, [(20.0, steer, 0.8, 2.0)], rate=20, substeps=substeps)
        finals[substeps] = np.array([tr.vehicle["yaw_rate"][-1], tr.vehicle["Vy"][-1], tr.wheel["Fz"][-1, 0]])
    e1, e2, e4 = (np.abs(finals[k] - finals[16]) for k in (1, 2, 4))
    assert np.all((e1 / e2 > 12) & (e1 / e2 < 32))
    assert np.all((e2 / e4 > 12) & (e2 / e4 < 32))


def test_a_manoeuvre_does_not_depend_on_its_batch(car, tvd3):
    model = TwoTrackModel(car, tvd3)
    case = (20.0, lambda t: 0.03 * np.sin(2 * np.pi * 0.5 * np.asarray(t)), 0.4, 3.0)
    (alone,) = run(model, [case])
    together = run(model, [(25.0, ramp_to(0.05), 0.8, 4.0), case, (15.0, ramp_to(-0.02), 0.6, 1.0)])
    np.testing.assert_allclose(together[1].wheel["Fy"], alone.wheel["Fy"], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(together[1].vehicle["yaw_rate"], alone.vehicle["yaw_rate"], rtol=1e-12, atol=1e-15)
    assert together[2].n_samples == 101 and together[0].n_samples == 401


def test_a_step_too_long_for_the_relaxation_is_refused(car, tvd3):
    model = TwoTrackModel(car, tvd3)
    with pytest.raises(ConfigError, match=r"rate 20 Hz.*too long for the tyre relaxation.*raise the rate to \d+ Hz"):
        run(model, [(30.0, ramp_to(0.01), 0.8, 1.0)], rate=20)
    with pytest.raises(ConfigError, match="rate must be > 0"):
        run(model, [(30.0, ramp_to(0.01), 0.8, 1.0)], rate=0)


@pytest.mark.parametrize("tyre", [OffsetBrush(offset=0.01, camber_stiffness=-0.9), BrushTyre.from_stiffness(
    cornering_stiffness=60000.0, half_length=0.07, Fz_nominal=4000.0)], ids=["offset_brush", "brush"])
def test_any_tyre_with_evaluate_will_do(car, tyre):
    model = TwoTrackModel(car, tyre)
    (tr,) = run(model, [(20.0, lambda t: 0.03 * np.sin(2 * np.pi * 0.5 * np.asarray(t)), 0.4, 4.0)])
    assert np.isfinite(tr.wheel["Fy"]).all() and np.abs(tr.wheel["mu_u"]).max() > 0.5
    # a brush tyre's mu is its friction input, whatever the load: the road's mu at every wheel
    np.testing.assert_allclose(tr.wheel["mu"], 0.4, rtol=1e-12)
