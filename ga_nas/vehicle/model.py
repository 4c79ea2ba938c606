r"""The three-degree-of-freedom two-track vehicle model of thesis Sec. 5.2.1 (Eqs. 5.1-5.11).

Degrees of freedom: the lateral velocity ``Vy`` of the origin, the yaw rate ``r`` and the
roll angle ``phi`` of the body (sprung mass) about the roll axis. The forward speed ``Vx`` is
held constant (the driven wheels supply what that takes). The position ``X, Y`` and heading
``psi`` are integrated too, so that a friction map of the road can be sampled under each
wheel, and each wheel's slip angle passes a first-order relaxation filter (Eq. 5.7).

**Axes and signs.** ISO 8855 vehicle axes (x forward, y left, z up), where the thesis uses
SAE axes (y right, z down): the equations below are Eqs. 5.2-5.11 with y, z, r and phi of
opposite sign, which leaves their form unchanged. A positive steer turns left; in a left
turn ``ay > 0``, ``r > 0`` and the body rolls to the right, ``phi > 0``. The origin lies on
the roll axis under the centre of gravity, at a from the front axle; as in the thesis the
sprung and unsprung centres of gravity are taken at the same x.

**Equations of motion (5.2)**, with ``ay = dVy/dt + Vx r`` the lateral acceleration,
``I_x`` the body's roll inertia about the roll axis, ``C = C_f + C_r`` and ``K = K_f + K_r``::

    m ay - m_b h_c phi''                  = sum_i Y_i
    I_zz r'                               = sum_i (x_i Y_i - y_i X_i) + sum_i Mz_i
    I_x phi'' + K phi' + (C - m_b g h_c) phi = m_b h_c ay

``X_i, Y_i`` are wheel i's tyre forces in vehicle axes, ``X = Fx cos(delta) - Fy sin(delta)``,
``Y = Fx sin(delta) + Fy cos(delta)`` (Eq. 5.4 without the small-angle step), at the contact
point (x_i, y_i) = (a or -b, +-d/2). The first and third lines are solved together for ay
and phi''.

**Slip angles (5.6)** in the exact form with the track-width terms: the contact point
moves with ``u_i = Vx - r y_i``, ``v_i = Vy + r x_i``, and ``alpha_i = atan2(v_i, u_i) - delta_i``
(ISO-W: a wheel sliding to the left has alpha > 0 and Fy < 0). At small angles this is
Eq. 5.6, ``(Vy + a r)/V - delta`` at the front. The wheel steer ``delta_i`` is the road-wheel
angle of the manoeuvre (front wheels, equal left and right as in the thesis), plus static
toe and roll steer.

**Relaxation (5.7)**: ``(l_rel(Fz_i) / V_i) dalpha'_i/dt + alpha'_i = alpha_i``, with V_i the
contact point's speed and ``l_rel = l_ref (Fz / F_ref) ** p``; the tyre sees alpha'_i.

**Camber (5.8-5.9)** to the road, ISO-W (positive: the top of the wheel leans right)::

    gamma_i = -s_i gamma_static + eps_axle phi - sin(caster) sin(delta)   (the last at the front)

s_i = +1 left, -1 right; ``eps_axle`` is the roll camber coefficient (thesis: gamma = gamma_b
+ phi with the camber to the body gamma_b = (eps - 1) phi); positive caster leans both steered
wheels towards the inside of the turn. With ``camber="kinematic"`` the front wheels' camber is
instead that of the suspension kinematics (:meth:`ga_nas.vehicle.suspension.SuspensionGeometry.camber`)
at the wheel's wishbone angle theta_i and the steer delta, plus the body's roll::

    gamma_i = s_i camber(theta_i, s_i delta, static_camber) + phi
    theta_i = theta_from_travel(-s_i (d_f / 2) phi - (Fz_i - Fz_static) / k_tyre)

the same theta_i as the ``wishbone`` signal (:func:`ga_nas.vehicle.suspension.suspension_signals`),
from the loads of each pass of the load iteration below (so the camber is that at the loads
the tyre forces are computed with). The rear wheels keep Eqs. 5.8-5.9.

**Loads (5.10-5.11)**: the static axle loads b m g / L and a m g / L, shared equally, plus the
load transfer of each axle from the moments about its roll centre (Fz_left = Fz_s/2 + dFz,
Fz_right = Fz_s/2 - dFz)::

    d_f dFz_f = -C_f phi - K_f phi' + m_a,f (h_r,f - r_e,f)(ay + a r') - h_r,f Y_f
    d_r dFz_r = -C_r phi - K_r phi' + m_a,r (h_r,r - r_e,r)(ay - b r') - h_r,r Y_r

(the thesis writes K for the stiffness and C for the damping in 5.11, the other way round
in 5.2; here C is stiffness and K damping throughout). The loads add up to m g at every
instant; a wheel that would carry a negative load lifts off (it is given Fz = 1 N, the
model is no longer valid) and the sample is flagged.

**Drive**: the driven wheels deliver the force that holds the speed,
``sum_i X_i = F_roll + F_aero - m r Vy`` (the longitudinal equation with dVx/dt = 0;
rolling resistance f_r m g and drag 1/2 rho c_d A V^2 act on the body), shared equally
between them as by an open differential; each runs at the longitudinal slip kappa that
gives its share. The tyres see combined slip, so the drive force takes its part of the
friction. The thesis's Fx = 0 (Eq. 5.3) is the limit of no driving resistance.

**The algebraic loop.** Loads depend on the lateral forces and accelerations, which depend
on the loads; the drive slip depends on the forces too. At each RK4 stage these unknowns are
updated by ``load_iterations`` fixed-point passes (one tyre evaluation each), warm-started
from the previous stage's values (and converged at the start). The loop gain is small (about
h_r/d times the load sensitivity of the axle's side force, ~0.1) and the unknowns change
little from one stage to the next, so one pass (the default) leaves residuals below a newton
in the load transfer and of a few newtons in the drive force; they are returned with every
stage. The lag of one stage adds an error of first order in the step to RK4's fourth-order
one: at 100 Hz about 0.2 N in the loads and 4e-5 rad/s in the yaw rate of a brisk slalom;
three passes make it negligible.

**Road friction.** The road's mu (a friction map sampled at each contact point) becomes the
tyre's friction scale ``mu_road / mu_ref``, where mu_ref is the tyre's own peak muy at the
reference load (``tyre.friction_reference_load``, default the tyre's FNOMIN) with scale 1:
at that load the tyre's peak muy then equals the road's mu; at other loads it follows the
tyre's load dependence, which the ``mu`` label reports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ga_nas.errors import ConfigError, DataError
from ga_nas.vehicle.friction import FrictionField
from ga_nas.vehicle.parameters import VehicleParameters
from ga_nas.vehicle.suspension import SuspensionGeometry
from ga_nas.vehicle.tyres import SIDE, SteadyStateTyre, evaluate_wheels, nominal_load

#: Indices into the state vector.
VY, YAW_RATE, ROLL, ROLL_RATE, POS_X, POS_Y, HEADING = range(7)
SLIP = slice(7, 11)
N_STATE = 11
STATE_NAMES: tuple[str, ...] = (
    "Vy", "yaw_rate", "roll", "roll_rate", "X", "Y", "heading",
    "alpha_FL", "alpha_FR", "alpha_RL", "alpha_RR",
)
#: The load [N] a lifted wheel is given (tyre models need Fz > 0); such samples are flagged.
LIFT_OFF_LOAD = 1.0
#: Indices into the algebraic unknowns solved at every stage.
#: (front and rear load transfer [N], then the longitudinal slip of each wheel, zero where undriven)
DFZ_FRONT, DFZ_REAR = 0, 1
WHEEL_SLIP = slice(2, 6)
N_ALGEBRAIC = 6


@dataclass(frozen=True)
class StageOutput:
    """What one evaluation of the model computes besides the derivatives; arrays (n, 4) or (n,)."""

    Fz: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    gamma: np.ndarray
    kappa: np.ndarray
    friction: np.ndarray
    mu_road: np.ndarray
    ay: np.ndarray
    yaw_acceleration: np.ndarray
    load_residual: np.ndarray
    drive_residual: np.ndarray
    lift_off: np.ndarray


class _WheelInputs(NamedTuple):
    """The per-wheel inputs of a stage's tyre forces (:meth:`TwoTrackModel._wheel_inputs`)."""

    cos_d: np.ndarray
    sin_d: np.ndarray
    alpha_kinematic: np.ndarray
    contact_speed: np.ndarray
    gamma: np.ndarray
    cos_psi: np.ndarray
    sin_psi: np.ndarray
    mu_road: np.ndarray
    friction: np.ndarray
    steer: np.ndarray


class _Loads(NamedTuple):
    """The loads and forces a stage's load iteration ends with (:meth:`TwoTrackModel._solve_loads`)."""

    Fz_raw: np.ndarray
    Fz: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    ay: np.ndarray
    yaw_acc: np.ndarray
    dfz: np.ndarray
    kappa: np.ndarray
    kappa_used: np.ndarray
    load_residual: np.ndarray
    drive_residual: np.ndarray
    gamma: np.ndarray


@dataclass(frozen=True)
class SteerTerms:
    """Steering-dependent parts of a stage, shape (..., 4) per wheel (see :meth:`TwoTrackModel.steer_terms`)."""

    steer: np.ndarray
    delta: np.ndarray
    cos_delta: np.ndarray
    sin_delta: np.ndarray
    gamma: np.ndarray

    def __getitem__(self, index) -> SteerTerms:
        return SteerTerms(self.steer[index], self.delta[index], self.cos_delta[index], self.sin_delta[index],
                          self.gamma[index])


class TwoTrackModel:
    """The vehicle model: parameters, one tyre model for all wheels, and the derivative function.

    Args:
        params: the vehicle.
        tyre: any :class:`~ga_nas.vehicle.tyres.SteadyStateTyre` (a left-hand tyre; mirrored on the right).
        load_iterations: fixed-point passes per stage for the loads and the drive slip.
        camber: ``roll`` (Eqs. 5.8-5.9) or ``kinematic`` (the front wheels' camber from the
            suspension kinematics; the vehicle needs a suspension section), see the module docstring.
    """

    def __init__(
        self, params: VehicleParameters, tyre: SteadyStateTyre, *, load_iterations: int = 1, camber: str = "roll"
    ):
        if load_iterations < 1:
            raise ConfigError(f"load_iterations must be at least 1, got {load_iterations}")
        if camber not in ("roll", "kinematic"):
            raise ConfigError(f"camber must be roll or kinematic, got {camber!r}")
        self.camber = camber
        self.geometry = SuspensionGeometry.of_vehicle(params) if camber == "kinematic" else None
        self.params = params
        self.tyre = tyre
        self.load_iterations = int(load_iterations)
        p = params
        self.m = p.mass
        self.g = p.gravity
        self.m_b = p.body.mass
        self.h_c = p.body.cg_height_above_roll_axis
        self.I_x = p.body.roll_inertia + self.m_b * self.h_c**2  # about the roll axis (Eq. 5.2)
        self.I_z = p.yaw_inertia
        self.a = p.cg_to_front_axle
        self.b = p.cg_to_rear_axle
        f, r = p.front, p.rear
        self.roll_stiffness = f.roll_stiffness + r.roll_stiffness
        self.roll_damping = f.roll_damping + r.roll_damping
        self.roll_moment_gravity = self.m_b * self.g * self.h_c
        self.m_eff = self.m - (self.m_b * self.h_c) ** 2 / self.I_x
        self.x_w = np.array([self.a, self.a, -self.b, -self.b])
        self.y_w = np.array([f.track, -f.track, r.track, -r.track]) / 2
        self.side = SIDE.copy()
        self.steered = np.array([1.0, 1.0, 0.0, 0.0])
        self.driven = self.steered.copy() if p.drive.axle == "front" else 1.0 - self.steered
        load_f, load_r = p.static_axle_loads()
        self.Fz_static = np.array([load_f, load_f, load_r, load_r]) / 2
        self.gamma_static = -self.side * np.array([f.static_camber, f.static_camber, r.static_camber, r.static_camber])
        self.roll_camber = np.array([f.roll_camber, f.roll_camber, r.roll_camber, r.roll_camber])
        self.roll_steer = np.array([f.roll_steer, f.roll_steer, r.roll_steer, r.roll_steer])
        self.toe = -self.side * np.array([f.static_toe, f.static_toe, r.static_toe, r.static_toe])
        self.sin_caster = float(np.sin(p.steering.caster))
        # Load transfer coefficients (Eq. 5.11), per axle.
        self.lt_stiff = np.array([f.roll_stiffness / f.track, r.roll_stiffness / r.track])
        self.lt_damp = np.array([f.roll_damping / f.track, r.roll_damping / r.track])
        self.lt_unsprung = np.array([
            f.unsprung_mass * (f.roll_centre_height - f.wheel_centre_height) / f.track,
            r.unsprung_mass * (r.roll_centre_height - r.wheel_centre_height) / r.track,
        ])
        self.lt_force = np.array([f.roll_centre_height / f.track, r.roll_centre_height / r.track])
        t = p.tyre
        self.relax_length = t.relaxation_length
        self.relax_load = t.relaxation_reference_load
        self.relax_exponent = t.relaxation_load_exponent
        self.rolling_resistance = p.resistance.rolling * self.m * self.g
        self.drag_coefficient = 0.5 * p.resistance.air_density * p.resistance.drag_area
        # The load at which the tyre's peak muy is the road's mu: given, else the tyre's FNOMIN,
        # else (a tyre without one, whose mu hardly depends on load) the mean static wheel load.
        self.friction_reference_load = (
            t.friction_reference_load or nominal_load(tyre) or float(self.Fz_static.mean())
        )
        self.mu_reference = self._peak_mu(self.friction_reference_load)
        self.drive_slip_stiffness = self._drive_slip_stiffness()
        # Reciprocals and index helpers for the stage, which runs four times per step.
        self.has_roll_steer = bool(np.any(self.roll_steer != 0))
        self.roll_spring = self.roll_stiffness - self.roll_moment_gravity
        self.coupling = self.m_b * self.h_c / self.I_x
        self.inv_m_eff = 1.0 / self.m_eff
        self.inv_I_x = 1.0 / self.I_x
        self.inv_I_z = 1.0 / self.I_z
        self.inv_mu_reference = 1.0 / self.mu_reference
        self.n_driven = float(self.driven.sum())
        self.driven_gain = self.driven / self.drive_slip_stiffness
        self._axle_of_wheel = np.array([0, 0, 1, 1])
        self._axle_sum = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
        self._axle_lever = np.array([self.a, -self.b])

    # ------------------------------------------------------------------ tyre-derived constants

    def _peak_mu(self, load: float) -> float:
        """The tyre's peak muy at ``load`` [N] with friction scale 1, camber 0 and no slip."""
        out = self.tyre.evaluate(np.zeros(1), np.full(1, load), gamma=np.zeros(1), kappa=np.zeros(1),
                                 friction=np.ones(1))
        mu = float(np.asarray(out["mu"]).ravel()[0])
        if not np.isfinite(mu) or mu <= 0:
            raise DataError(f"tyre: peak friction coefficient at {load:g} N is {mu!r}; expected a positive number")
        half = self.tyre.evaluate(np.zeros(1), np.full(1, load), gamma=np.zeros(1), kappa=np.zeros(1),
                                  friction=np.full(1, 0.5))
        if not np.isclose(float(np.asarray(half["mu"]).ravel()[0]), 0.5 * mu, rtol=1e-6):
            raise DataError("tyre: mu is not proportional to the friction scale; the road's mu cannot be mapped to it")
        return mu

    def _drive_slip_stiffness(self) -> float:
        """dFx/dkappa of a driven wheel at its static load [N] (the drive-slip solver's gain)."""
        h = 1e-3
        kappa = np.array([[h] * 4, [-h] * 4])
        zeros = np.zeros_like(kappa)
        out = evaluate_wheels(
            self.tyre, zeros, np.broadcast_to(self.Fz_static, kappa.shape).copy(),
            np.broadcast_to(self.gamma_static, kappa.shape).copy(), kappa, np.ones_like(kappa),
        )
        stiffness = float(((out["Fx"][0] - out["Fx"][1]) * self.driven).sum() / (2 * h) / self.driven.sum())
        if not np.isfinite(stiffness) or stiffness <= 0:
            raise DataError(f"tyre: longitudinal slip stiffness at the static loads is {stiffness!r}; expected > 0")
        return stiffness

    def friction_scale(self, mu_road: np.ndarray) -> np.ndarray:
        """The tyre's friction scale (LMUY) for a road mu: peak muy at the reference load = mu_road."""
        return np.asarray(mu_road, float) / self.mu_reference

    def road_load(self, speed: np.ndarray) -> np.ndarray:
        """Rolling resistance plus aerodynamic drag at ``speed`` [m/s] -> [N]."""
        speed = np.asarray(speed, float)
        return self.rolling_resistance + self.drag_coefficient * speed**2

    def initial_state(self, speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Straight running at ``speed`` (n,): the state (n, 11) and the algebraic unknowns (n, 6)."""
        speed = np.asarray(speed, float)
        n = speed.shape[0]
        state = np.zeros((n, N_STATE))
        u = speed[:, None] * np.ones(4)
        state[:, SLIP] = np.arctan2(np.zeros_like(u), u) - self.toe  # static toe only
        z = np.zeros((n, N_ALGEBRAIC))
        z[:, WHEEL_SLIP] = (self.road_load(speed) / self.n_driven / self.drive_slip_stiffness)[:, None] * self.driven
        return state, z

    # ------------------------------------------------------------------ the model

    def relaxation_length(self, Fz: np.ndarray) -> np.ndarray:
        """l_rel(Fz) [m]; loads below 5 % of the reference load count as 5 %."""
        if self.relax_exponent == 0:
            return np.full(np.shape(Fz), self.relax_length)
        ratio = np.maximum(Fz * (1.0 / self.relax_load), 0.05)
        if self.relax_exponent == 0.5:
            return self.relax_length * np.sqrt(ratio)
        return self.relax_length * ratio**self.relax_exponent

    def steer_terms(self, steer: np.ndarray) -> SteerTerms:
        """The parts of a stage that depend on the steering only; ``steer`` of any shape (...)."""
        steer = np.asarray(steer, float)[..., None]
        delta = steer * self.steered + self.toe
        gamma = self.gamma_static - self.sin_caster * np.sin(steer) * self.steered
        return SteerTerms(steer=steer[..., 0], delta=delta, cos_delta=np.cos(delta), sin_delta=np.sin(delta),
                          gamma=gamma)

    def stage(
        self,
        state: np.ndarray,
        speed: np.ndarray,
        steer: np.ndarray | SteerTerms,
        friction_field: FrictionField,
        guess: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, StageOutput]:
        """One evaluation of the model for a batch of n vehicles.

        Args:
            state: (n, 11), see :data:`STATE_NAMES` [m/s, rad/s, rad, rad/s, m, m, rad, rad x 4].
            speed: (n,) forward speed Vx [m/s].
            steer: (n,) road-wheel steering angle of the front wheels [rad], or its
                :meth:`steer_terms` (precomputed for speed).
            friction_field: the road of each vehicle.
            guess: (n, 6) starting values of the front and rear load transfer [N] and of each
                wheel's longitudinal slip [-].

        Returns:
            the time derivative of the state (n, 11), the next guess (n, 6), and the stage's outputs.
        """
        terms = steer if isinstance(steer, SteerTerms) else self.steer_terms(steer)
        wheels = self._wheel_inputs(state, speed, terms, friction_field)
        roll_terms = self.roll_damping * state[:, ROLL_RATE] + self.roll_spring * state[:, ROLL]
        loads = self._solve_loads(state, speed, wheels, roll_terms, guess)
        deriv = self._derivative(state, speed, wheels, loads, roll_terms)
        next_guess = np.empty_like(guess)
        next_guess[:, :2] = loads.dfz
        next_guess[:, WHEEL_SLIP] = loads.kappa
        output = StageOutput(
            Fz=loads.Fz, Fx=loads.Fx, Fy=loads.Fy, Mz=loads.Mz, gamma=loads.gamma, kappa=loads.kappa_used,
            friction=wheels.friction, mu_road=wheels.mu_road, ay=loads.ay, yaw_acceleration=loads.yaw_acc,
            load_residual=loads.load_residual, drive_residual=loads.drive_residual,
            lift_off=loads.Fz_raw.min(axis=1) < LIFT_OFF_LOAD,
        )
        return deriv, next_guess, output

    def _wheel_inputs(
        self, state: np.ndarray, Vx: np.ndarray, terms: SteerTerms, friction_field: FrictionField
    ) -> _WheelInputs:
        """Each wheel's steering angle, kinematic slip angle, contact speed, camber and road
        friction for a stage (arrays (n, 4)); the heading's cosine and sine (n,)."""
        r = state[:, YAW_RATE]
        rc = r[:, None]
        phic = state[:, ROLL][:, None]
        if self.has_roll_steer:
            delta = terms.delta + self.roll_steer * phic
            cos_d, sin_d = np.cos(delta), np.sin(delta)
        else:
            delta, cos_d, sin_d = terms.delta, terms.cos_delta, terms.sin_delta
        u = Vx[:, None] - rc * self.y_w
        v = state[:, VY][:, None] + rc * self.x_w
        alpha_kinematic = np.arctan2(v, u) - delta
        contact_speed = np.hypot(u, v)
        gamma = terms.gamma + self.roll_camber * phic
        cos_psi = np.cos(state[:, HEADING])
        sin_psi = np.sin(state[:, HEADING])
        if friction_field.uniform:
            mu_road = friction_field.base_per_wheel
        else:
            cp, sp = cos_psi[:, None], sin_psi[:, None]
            X_contact = state[:, POS_X, None] + self.x_w * cp - self.y_w * sp
            Y_contact = state[:, POS_Y, None] + self.x_w * sp + self.y_w * cp
            mu_road = friction_field(X_contact, Y_contact)
        friction = mu_road * self.inv_mu_reference
        return _WheelInputs(cos_d, sin_d, alpha_kinematic, contact_speed, gamma, cos_psi, sin_psi, mu_road, friction,
                            terms.steer)

    def kinematic_camber(self, roll: np.ndarray, steer: np.ndarray, Fz: np.ndarray, gamma: np.ndarray) -> np.ndarray:
        """``gamma`` (n, 4) with the front wheels' camber from the suspension kinematics at the
        roll ``roll`` (n,), the steer ``steer`` (n,) and the loads ``Fz`` (n, 4) (module docstring)."""
        geometry = self.geometry
        p = geometry.params
        side = self.side[:2]
        roll = np.asarray(roll, float)[:, None]
        travel = -side * (self.params.front.track / 2) * roll - (Fz[:, :2] - self.Fz_static[:2]) / p.tyre_vertical_stiffness
        theta = geometry.theta_from_travel(travel)
        delta = np.asarray(steer, float)[:, None] * side
        out = gamma.copy()
        out[:, :2] = side * geometry.camber(theta, delta, self.params.front.static_camber) + roll
        return out

    def _solve_loads(
        self, state: np.ndarray, Vx: np.ndarray, wheels: _WheelInputs, roll_terms: np.ndarray, guess: np.ndarray
    ) -> _Loads:
        """The fixed-point iteration on the load transfer and the driven wheels' slip (see the
        module docstring), from ``guess``; the tyre forces of its last pass."""
        Vy, r = state[:, VY], state[:, YAW_RATE]
        phi_rate = state[:, ROLL_RATE]
        cos_d, sin_d = wheels.cos_d, wheels.sin_d
        elastic = -(self.lt_stiff * state[:, ROLL][:, None] + self.lt_damp * phi_rate[:, None])  # (n, 2): front, rear
        needed_x = self.rolling_resistance + self.drag_coefficient * Vx * Vx - self.m * r * Vy
        lateral_free = self.coupling * roll_terms

        dfz = guess[:, :2]
        kappa = guess[:, WHEEL_SLIP]
        gamma = wheels.gamma
        for _ in range(self.load_iterations):
            Fz_raw = self.Fz_static + self.side * dfz[:, self._axle_of_wheel]
            Fz = np.maximum(Fz_raw, LIFT_OFF_LOAD)
            if self.geometry is not None:
                gamma = self.kinematic_camber(state[:, ROLL], wheels.steer, Fz, wheels.gamma)
            forces = evaluate_wheels(self.tyre, state[:, SLIP], Fz, gamma, kappa, wheels.friction)
            Fx, Fy, Mz = forces["Fx"], forces["Fy"], forces["Mz"]
            X = Fx * cos_d - Fy * sin_d
            Y = Fx * sin_d + Fy * cos_d
            sum_x = X.sum(axis=1)
            ay = (Y.sum(axis=1) - lateral_free) * self.inv_m_eff
            yaw_acc = ((self.x_w * Y - self.y_w * X).sum(axis=1) + Mz.sum(axis=1)) * self.inv_I_z
            axle_y = Y @ self._axle_sum
            axle_acc = ay[:, None] + yaw_acc[:, None] * self._axle_lever
            dfz_new = elastic + self.lt_unsprung * axle_acc - self.lt_force * axle_y
            # Open differential: the driven wheels share the drive force equally.
            driven_x = Fx * cos_d * self.driven
            wheel_drive = (needed_x - sum_x + driven_x.sum(axis=1)) / (cos_d * self.driven).sum(axis=1)
            drive_residual = needed_x - sum_x
            load_residual = dfz_new - dfz
            kappa_used = kappa
            dfz = dfz_new
            kappa = kappa + (wheel_drive[:, None] - Fx) * self.driven_gain
        return _Loads(Fz_raw, Fz, Fx, Fy, Mz, ay, yaw_acc, dfz, kappa, kappa_used, load_residual, drive_residual, gamma)

    def _derivative(
        self, state: np.ndarray, Vx: np.ndarray, wheels: _WheelInputs, loads: _Loads, roll_terms: np.ndarray
    ) -> np.ndarray:
        """The time derivative of the state (n, 11)."""
        Vy, r = state[:, VY], state[:, YAW_RATE]
        cos_psi, sin_psi = wheels.cos_psi, wheels.sin_psi
        deriv = np.empty_like(state)
        deriv[:, VY] = loads.ay - Vx * r
        deriv[:, YAW_RATE] = loads.yaw_acc
        deriv[:, ROLL] = state[:, ROLL_RATE]
        deriv[:, ROLL_RATE] = (self.m_b * self.h_c * loads.ay - roll_terms) * self.inv_I_x
        deriv[:, POS_X] = Vx * cos_psi - Vy * sin_psi
        deriv[:, POS_Y] = Vx * sin_psi + Vy * cos_psi
        deriv[:, HEADING] = r
        deriv[:, SLIP] = (
            wheels.contact_speed / self.relaxation_length(loads.Fz) * (wheels.alpha_kinematic - state[:, SLIP])
        )
        return deriv
