r"""A kinematic and static model of the MacPherson front suspension: what the car's suspension
sensors measure (thesis Sec. 5.4.1, Figs. 5.9-5.14).

The thesis's car does not measure the tyre forces. It measures, at the right front wheel, the
steering-wheel angle, the sway angle of the lower arm (wishbone) at both front wheels, two
force components at the gauged lower ball joint (king-pin) and the axial force in the steering
link. This module computes those signals from the tyre forces of the two-track model, with the
simplifications the thesis's own Matlab model makes: stiff links and joints, no masses, the tyre
forces acting at the centre of the contact patch, no pneumatic trail in the geometry (the tyre's
aligning moment Mz is a free moment about the vertical).

**Geometry** (:class:`SuspensionGeometry`), vehicle axes of the *left* wheel (x forward, y to
the left = outboard, z up) with the origin at the centre of the contact patch in the design
position; the right wheel is the mirror image (y -> -y). The steering axis runs from the upper
strut mount U (on the body) to the lower ball joint B (on the wishbone); in the design position
it meets the road at ``(mechanical_trail, -scrub_radius, 0)`` with the direction
``(-tan(caster), -tan(kingpin_inclination), 1)`` (top rearwards and inboard). The wishbone
sways by theta about a pivot axis along x on the subframe (theta > 0: the wheel moves up, the
strut compresses). The wheel carrier is a rigid body fixed to the ball joint; as theta changes
the steering axis turns to pass through U and the new B (the carrier turns with it by the
smallest rotation), then the carrier turns by the steering angle delta about that axis. So the
scrub radius and the mechanical trail change with delta and theta, as the thesis notes.
The steering link runs from the knuckle point K (carrier) to the rack, whose end moves
sideways only, so that the link keeps its length (no bump steer).

**Statics** (:func:`suspension_forces`). On the carrier act: the tyre force
``F = Fx h + Fy (z x h) + Fz z`` at the contact point C (the lowest point of the wheel, h the
wheel's heading: horizontal, square to its spin axis) and the free moment ``Mz z``; the anti-roll bar's drop-link
force (vertical) at its joint P on the strut; the ball joint's force F_B at B; the strut's force
F_U at U (its component along the strut is the spring and damper force, the rest the strut's
side load); and the link force F_L along the link (tension positive). Seven unknowns: the six
equations of the carrier and the wishbone's moment about its pivot axis (a massless arm with a
ball joint at its end carries no moment about that axis) -- solved per sample. F_B and F_U act
on the steering axis, so the moment about it,
``M_a = e . ((C - B) x F + Mz z + (P - B) x F_arb)``, is held by the link alone:
``F_L = -M_a / (e . ((K - B) x l))``.

**Signals** (:func:`suspension_signals`, for a trajectory of the two-track model):

- ``wishbone`` [rad]: theta of the wheel, from the suspension travel. The three-degree-of-freedom
  model has roll but no heave or pitch, so the travel (compression) of wheel i is
  ``-s_i (d_f / 2) phi - (Fz_i - Fz_static) / k_tyre`` (s_i = +1 left, -1 right: the body rolls
  about its roll axis; a heavier-loaded tyre is pressed in and lowers the wheel). theta is the
  wishbone angle at which the wheel centre has that travel.
- ``wishbone_other`` [rad]: the other front wheel's theta (the thesis measures both, for the
  anti-roll bar).
- ``kingpin_Fx``, ``kingpin_Fy`` [N]: the force of the wishbone on the ball joint, in the
  carrier's x and y axes (the gauged ball and shaft are fixed to the carrier).
- ``link_force`` [N]: the axial force in the steering link, tension positive.
- ``steer_wheel`` [rad]: the steering-wheel angle, ``ratio (delta - c (M_a,FL + M_a,FR))`` with
  ``M_a`` the moment about each steering axis in the vehicle's z sense (the road wheels lag the
  steering wheel by the compliance c of the steering system).

The anti-roll bar twists by ``(dz_P,self - dz_P,other) / arm`` (dz_P the vertical travel of
the drop-link joint) and pushes the more compressed side down with ``k_t twist / arm``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ga_nas.config.vehicle import SUSPENSION_COLUMNS
from ga_nas.errors import ConfigError
from ga_nas.vehicle.parameters import SuspensionParameters, VehicleParameters

#: The wishbone angles [rad] the travel is looked up over.
_THETA_TABLE = np.linspace(-0.6, 0.6, 2401)
_Z = np.array([0.0, 0.0, 1.0])


def _normalise(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rodrigues(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) about unit ``axis`` (n, 3) by ``angle`` (n,)."""
    k = axis
    kx = np.zeros(k.shape[:-1] + (3, 3))
    kx[..., 0, 1], kx[..., 0, 2] = -k[..., 2], k[..., 1]
    kx[..., 1, 0], kx[..., 1, 2] = k[..., 2], -k[..., 0]
    kx[..., 2, 0], kx[..., 2, 1] = -k[..., 1], k[..., 0]
    s = np.sin(angle)[..., None, None]
    c = np.cos(angle)[..., None, None]
    eye = np.broadcast_to(np.eye(3), kx.shape)
    return eye + s * kx + (1 - c) * (kx @ kx)


def _align(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotations (n, 3, 3) taking unit vector ``a`` (3,) to unit vectors ``b`` (n, 3)."""
    axis = np.cross(a, b)
    sin = np.linalg.norm(axis, axis=-1)
    cos = b @ a
    safe = np.where(sin > 1e-15, sin, 1.0)
    return _rodrigues(axis / safe[..., None], np.arctan2(sin, cos))


@dataclass(frozen=True)
class Pose:
    """The suspension at n (theta, delta): points (n, 3) and unit vectors (n, 3), left-wheel axes."""

    B: np.ndarray        # lower ball joint
    U: np.ndarray        # upper strut mount (fixed)
    axis: np.ndarray     # steering axis, B -> U
    C: np.ndarray        # contact point
    W: np.ndarray        # wheel centre
    K: np.ndarray        # steering link's outer joint
    link: np.ndarray     # steering link direction, K -> rack
    P: np.ndarray        # anti-roll bar drop link's joint
    heading: np.ndarray  # wheel heading in the road plane
    carrier_x: np.ndarray
    carrier_y: np.ndarray

    def ground_offsets(self) -> tuple[np.ndarray, np.ndarray]:
        """(scrub radius, mechanical trail) [m] in the road plane, in the wheel's heading axes:
        where the steering axis meets z = C_z, inboard of and ahead of the contact point."""
        t = (self.C[:, 2] - self.B[:, 2]) / self.axis[:, 2]
        G = self.B + t[:, None] * self.axis
        d = G - self.C
        lateral = np.stack([-self.heading[:, 1], self.heading[:, 0], np.zeros(len(d))], axis=1)
        return -(d * lateral).sum(axis=1), (d * self.heading).sum(axis=1)


class SuspensionGeometry:
    """The left front suspension of a vehicle (see the module docstring); the right is its mirror.

    Args:
        params: the suspension section of the vehicle file.
        caster: caster angle [rad] (the vehicle's ``steering.caster``).
        wheel_radius: loaded radius, height of the wheel centre [m].
    """

    def __init__(self, params: SuspensionParameters, *, caster: float, wheel_radius: float):
        self.params = params
        p = params
        e0 = _normalise(np.array([-np.tan(caster), -np.tan(p.kingpin_inclination), 1.0]))
        G0 = np.array([p.mechanical_trail, -p.scrub_radius, 0.0])

        def on_axis(height: float) -> np.ndarray:
            return G0 + e0 * (height / e0[2])

        self.e0 = e0
        self.B0 = on_axis(p.ball_joint_height)
        self.U0 = on_axis(p.strut_mount_height)
        self.theta0 = p.wishbone_inclination
        self.L_w = p.wishbone_length
        self.A = self.B0 - self.L_w * np.array([0.0, np.cos(self.theta0), np.sin(self.theta0)])
        self.pivot_axis = np.array([1.0, 0.0, 0.0])
        self.K0 = on_axis(p.steering_arm_height) + np.array([-p.steering_arm_length, 0.0, 0.0])
        self.rack_x, self.rack_z = self.K0[0], self.K0[2]
        self.tie_rod = p.tie_rod_length
        arb = p.anti_roll_bar
        self.P0 = on_axis(arb.link_height) + np.array([arb.link_offset, 0.0, 0.0])
        self.arb_rate = arb.torsional_stiffness / arb.arm_length**2  # N/m of drop-link travel difference
        self.W0 = np.array([0.0, 0.0, wheel_radius])
        self.radius = wheel_radius
        self.C0 = np.zeros(3)
        if self.K0[1] - self.tie_rod <= self.A[1] - 1.0:
            raise ConfigError("suspension: tie_rod_length reaches past the car's centre line")
        # wheel-centre and drop-link travel against theta (monotonic), for the inverse look-up
        table = self.pose(_THETA_TABLE, np.zeros_like(_THETA_TABLE))
        self._wheel_travel = table.W[:, 2] - self.W0[2]
        self._link_travel = table.P[:, 2] - self.P0[2]
        if np.any(np.diff(self._wheel_travel) <= 0):
            raise ConfigError("suspension: the wheel travel does not rise with the wishbone angle over +-0.6 rad")

    @classmethod
    def of_vehicle(cls, vehicle: VehicleParameters) -> SuspensionGeometry:
        if vehicle.suspension is None:
            raise ConfigError(
                f"vehicle {vehicle.name!r}: has no 'suspension' section; the suspension signals need one "
                "(see ga_nas/data/vehicles/midsize_fwd.yaml)"
            )
        return cls(vehicle.suspension, caster=vehicle.steering.caster, wheel_radius=vehicle.front.wheel_centre_height)

    # ------------------------------------------------------------------ kinematics

    def pose(self, theta: np.ndarray, delta: np.ndarray) -> Pose:
        """The suspension at wishbone angles ``theta`` and steering angles ``delta`` (n,) [rad]."""
        theta = np.atleast_1d(np.asarray(theta, float))
        delta = np.atleast_1d(np.asarray(delta, float))
        theta, delta = np.broadcast_arrays(theta, delta)
        ang = self.theta0 + theta
        B = self.A + self.L_w * np.stack([np.zeros_like(ang), np.cos(ang), np.sin(ang)], axis=-1)
        axis = _normalise(self.U0 - B)
        R = _rodrigues(axis, delta) @ _align(self.e0, axis)

        def carried(p0: np.ndarray) -> np.ndarray:
            return B + np.einsum("nij,j->ni", R, p0 - self.B0)

        W = carried(self.W0)
        spin = R[:, :, 1]
        down = -(_Z - (spin @ _Z)[:, None] * spin)
        C = W + self.radius * _normalise(down)
        # the heading: horizontal and square to the spin axis (the wheel rolls about its spin axis)
        heading = _normalise(np.stack([spin[:, 1], -spin[:, 0], np.zeros(len(spin))], axis=-1))
        K = carried(self.K0)
        dx, dz = self.rack_x - K[:, 0], self.rack_z - K[:, 2]
        rack_y = K[:, 1] - np.sqrt(np.maximum(self.tie_rod**2 - dx**2 - dz**2, 0.0))
        link = _normalise(np.stack([dx, rack_y - K[:, 1], dz], axis=-1))
        return Pose(B=B, U=np.broadcast_to(self.U0, B.shape).copy(), axis=axis, C=C, W=W, K=K, link=link,
                    P=carried(self.P0), heading=heading, carrier_x=R[:, :, 0], carrier_y=R[:, :, 1])

    def camber(self, theta: np.ndarray, delta: np.ndarray, static_camber: float = 0.0) -> np.ndarray:
        """The left wheel's camber to the road [rad], ISO-W (positive: the top of the wheel leans
        to the right, inboard), at wishbone angles ``theta`` and steering angles ``delta``.

        ``static_camber`` (automotive sign, negative: top inboard) tilts the spin axis in the
        carrier, ``(0, cos g0, sin g0)`` with ``g0 = -static_camber`` in the design position; the
        carrier then turns as in :meth:`pose` (to the steering axis through U and the new B, then
        by delta about it), and the camber is ``asin`` of the spin axis's vertical component.
        The two rotations are applied to the one vector (Rodrigues), as :meth:`pose` applies
        them to the carrier's axes. The right wheel: ``-camber(theta, -delta)``, the mirror image.
        """
        theta = np.asarray(theta, float)
        delta = np.asarray(delta, float)
        ang = self.theta0 + theta
        B = np.stack([np.broadcast_to(self.A[0], ang.shape), self.A[1] + self.L_w * np.cos(ang),
                      self.A[2] + self.L_w * np.sin(ang)], axis=-1)
        axis = _normalise(self.U0 - B)
        g0 = -float(static_camber)
        v = np.array([0.0, np.cos(g0), np.sin(g0)])
        # the smallest rotation e0 -> axis: v cos + k x v + k (k . v) / (1 + cos), k = e0 x axis
        k = np.cross(self.e0, axis)
        cos = axis @ self.e0
        v1 = cos[..., None] * v + np.cross(k, v) + k * ((k @ v) / (1.0 + cos))[..., None]
        c, s = np.cos(delta)[..., None], np.sin(delta)[..., None]
        along = (axis * v1).sum(axis=-1, keepdims=True)
        v2 = v1 * c + np.cross(axis, v1) * s + axis * along * (1.0 - c)
        return np.arcsin(np.clip(v2[..., 2], -1.0, 1.0))

    def theta_from_travel(self, travel: np.ndarray) -> np.ndarray:
        """The wishbone angle [rad] at which the wheel centre has risen by ``travel`` [m]."""
        travel = np.asarray(travel, float)
        lo, hi = self._wheel_travel[0], self._wheel_travel[-1]
        if travel.size and (travel.min() < lo or travel.max() > hi):
            raise ConfigError(
                f"suspension: a wheel travel of {travel.min() if travel.min() < lo else travel.max():.3g} m is "
                f"outside the suspension's range [{lo:.3g}, {hi:.3g}] m"
            )
        return np.interp(travel, self._wheel_travel, _THETA_TABLE)

    def wheel_travel(self, theta: np.ndarray) -> np.ndarray:
        """Rise of the wheel centre [m] at wishbone angle ``theta`` (straight ahead)."""
        return np.interp(np.asarray(theta, float), _THETA_TABLE, self._wheel_travel)

    def link_travel(self, theta: np.ndarray) -> np.ndarray:
        """Rise of the anti-roll bar's drop-link joint [m] at wishbone angle ``theta``."""
        return np.interp(np.asarray(theta, float), _THETA_TABLE, self._link_travel)

    def anti_roll_force(self, theta: np.ndarray, theta_other: np.ndarray) -> np.ndarray:
        """Vertical force of the anti-roll bar's drop link on this strut [N] (up positive)."""
        return -self.arb_rate * (self.link_travel(theta) - self.link_travel(theta_other))


@dataclass(frozen=True)
class SuspensionForces:
    """The statics of n samples (left-wheel axes; arrays (n,) or (n, 3))."""

    ball_joint: np.ndarray       # force of the wishbone on the carrier at B [N]
    strut_mount: np.ndarray      # force of the body on the strut at U [N]
    link_force: np.ndarray       # steering link, tension positive [N]
    kingpin_x: np.ndarray        # ball_joint in the carrier's x axis [N]
    kingpin_y: np.ndarray        # ball_joint in the carrier's y axis [N]
    moments: dict[str, np.ndarray]  # contributions to the moment about the steering axis [N m]
    residual: np.ndarray         # largest |force [N]| or |moment [N m]| left unbalanced

    @property
    def steering_moment(self) -> np.ndarray:
        """M_a: the moment about the steering axis from the tyre and the anti-roll bar [N m]."""
        return sum(self.moments.values())


def _skew(r: np.ndarray) -> np.ndarray:
    out = np.zeros(r.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -r[..., 2], r[..., 1]
    out[..., 1, 0], out[..., 1, 2] = r[..., 2], -r[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -r[..., 1], r[..., 0]
    return out


def suspension_forces(
    geometry: SuspensionGeometry,
    theta: np.ndarray,
    delta: np.ndarray,
    Fx: np.ndarray,
    Fy: np.ndarray,
    Fz: np.ndarray,
    Mz: np.ndarray,
    anti_roll: np.ndarray | float = 0.0,
) -> SuspensionForces:
    """The joint and link forces of the left suspension (see the module docstring).

    Args: (n,) arrays: wishbone angle theta and steering angle delta [rad]; the tyre's Fx, Fy,
    Fz [N] and Mz [N m] in its ISO-W axes (x along the wheel's heading, y to the left, z up);
    the anti-roll bar's vertical force on the strut [N].
    """
    pose = geometry.pose(theta, delta)
    n = pose.B.shape[0]
    Fx, Fy, Fz, Mz = (np.broadcast_to(np.asarray(v, float), (n,)) for v in (Fx, Fy, Fz, Mz))
    anti_roll = np.broadcast_to(np.asarray(anti_roll, float), (n,))
    h = pose.heading
    lateral = np.stack([-h[:, 1], h[:, 0], np.zeros(n)], axis=1)
    parts = {
        "Fx": Fx[:, None] * h,
        "Fy": Fy[:, None] * lateral,
        "Fz": Fz[:, None] * _Z,
    }
    F_tyre = parts["Fx"] + parts["Fy"] + parts["Fz"]
    F_arb = anti_roll[:, None] * _Z
    M_free = Mz[:, None] * _Z
    rC, rU, rK, rP = pose.C - pose.B, pose.U - pose.B, pose.K - pose.B, pose.P - pose.B
    link_arm = np.cross(rK, pose.link)

    A = np.zeros((n, 7, 7))
    b = np.zeros((n, 7))
    eye = np.eye(3)
    A[:, 0:3, 0:3] = eye
    A[:, 0:3, 3:6] = eye
    A[:, 0:3, 6] = pose.link
    b[:, 0:3] = -(F_tyre + F_arb)
    A[:, 3:6, 3:6] = _skew(rU)
    A[:, 3:6, 6] = link_arm
    b[:, 3:6] = -(np.cross(rC, F_tyre) + M_free + np.cross(rP, F_arb))
    A[:, 6, 0:3] = np.cross(geometry.pivot_axis, pose.B - geometry.A)
    x = np.linalg.solve(A, b[..., None])[..., 0]
    F_B, F_U, F_L = x[:, 0:3], x[:, 3:6], x[:, 6]

    e = pose.axis
    moments = {name: (e * np.cross(rC, f)).sum(axis=1) for name, f in parts.items()}
    moments["Mz"] = Mz * e[:, 2]
    moments["anti_roll"] = (e * np.cross(rP, F_arb)).sum(axis=1)
    force_sum = F_tyre + F_arb + F_B + F_U + F_L[:, None] * pose.link
    moment_sum = np.cross(rC, F_tyre) + M_free + np.cross(rP, F_arb) + np.cross(rU, F_U) + F_L[:, None] * link_arm
    residual = np.maximum(np.abs(force_sum).max(axis=1), np.abs(moment_sum).max(axis=1))
    return SuspensionForces(
        ball_joint=F_B, strut_mount=F_U, link_force=F_L,
        kingpin_x=(F_B * pose.carrier_x).sum(axis=1), kingpin_y=(F_B * pose.carrier_y).sum(axis=1),
        moments=moments, residual=residual,
    )


# --------------------------------------------------------------------------- the sensor signals


def suspension_signals(
    geometry: SuspensionGeometry,
    vehicle: VehicleParameters,
    Fz_static: float,
    *,
    steer: np.ndarray,
    roll: np.ndarray,
    Fx: np.ndarray,
    Fy: np.ndarray,
    Fz: np.ndarray,
    Mz: np.ndarray,
) -> dict[str, np.ndarray]:
    """The six sensor signals of both front wheels along a trajectory.

    Args:
        geometry: the left front suspension (the right is mirrored).
        vehicle: the vehicle (front track, steering ratio and compliance).
        Fz_static: static load of a front wheel [N] (the design position).
        steer: (n,) road-wheel steering angle [rad]; roll: (n,) body roll angle [rad].
        Fx, Fy, Fz, Mz: (n, 2) tyre forces [N] and aligning moment [N m] of FL and FR, in each
            wheel's ISO-W axes as seen from the car (y to the car's left).

    Returns: ``{column: (n, 2)}`` for the columns of :data:`SUSPENSION_COLUMNS` (FL, FR).
    """
    p = geometry.params
    side = np.array([1.0, -1.0])
    travel = -side * (vehicle.front.track / 2) * np.asarray(roll, float)[:, None] - (Fz - Fz_static) / p.tyre_vertical_stiffness
    theta = geometry.theta_from_travel(travel)
    other = theta[:, ::-1]
    arb = geometry.anti_roll_force(theta, other)
    n = theta.shape[0]
    # the right wheel in the left wheel's (mirrored) axes: y, delta, Fy and Mz change sign
    flat = {
        "theta": theta.ravel(),
        "delta": (np.asarray(steer, float)[:, None] * side).ravel(),
        "Fx": Fx.ravel(), "Fy": (Fy * side).ravel(), "Fz": Fz.ravel(), "Mz": (Mz * side).ravel(),
        "anti_roll": arb.ravel(),
    }
    forces = suspension_forces(geometry, **flat)
    M_a = (forces.steering_moment.reshape(n, 2) * side).sum(axis=1)  # vehicle z sense, both wheels
    steer_wheel = p.steering_ratio * (np.asarray(steer, float) - p.steering_compliance * M_a)
    return {
        "steer_wheel": np.repeat(steer_wheel[:, None], 2, axis=1),
        "wishbone": theta,
        "wishbone_other": other,
        "kingpin_Fx": forces.kingpin_x.reshape(n, 2),
        "kingpin_Fy": forces.kingpin_y.reshape(n, 2) * side,
        "link_force": forces.link_force.reshape(n, 2),
    }


__all__ = [
    "SUSPENSION_COLUMNS",
    "Pose",
    "SuspensionForces",
    "SuspensionGeometry",
    "suspension_forces",
    "suspension_signals",
]
