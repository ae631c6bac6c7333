"""Attitude level of each quadrotor, compiled and vectorised over the quadrotors.

The thrust vector u_i from the cable level fixes the desired body z axis b3c = u_i / |u_i|; a yaw
direction b1d completes R_ci. Thrust is the projection f_i = u_i . R_i e3, so a tilted vehicle does
not over-push while it turns. Three laws (`attitude.law`):
- `lee`: Lee, Leok & McClamroch 2010 on SO(3): M = J (-kR e_R - kOmega e_Omega) + Omega x J Omega,
  e_R = (R_c^T R - R^T R_c)^vee / 2. Its e_R shrinks again past 90 deg of error and mixes tilt and
  yaw in one vector.
- `tilt_prioritized` (Brescianini & D'Andrea 2018, "Tilt-prioritized quadrocopter attitude
  control", IEEE TCST 2020): the error quaternion q_e of R^T R_c (body frame, w >= 0) is split
  into a tilt q_xy followed by a yaw q_z, q_e = q_xy (x) q_z, and each gets its own gain:
      M = J (kR_xy theta_xy + kR_z theta_z - kOmega e_Omega) + Omega x J Omega,
  theta_xy = 2 (q_xy,x, q_xy,y, 0), theta_z = 2 (0, 0, q_z,z); for small errors this is `lee` with
  kR_xy = kR_z = kR. The thrust direction is recovered by the shortest tilt whatever the yaw error.
- `indi`: the same angular acceleration alpha_d = kR theta_xy + kR theta_z - kOmega e_Omega, reached
  incrementally from the measured one, M = M_f + J (alpha_d - alpha_f) (indi.py), so that a moment
  the model leaves out is cancelled at the rate of the filter instead of leaving an attitude error.
The commanded angular velocity Omega_c is zero unless `attitude.rate_feedforward` (then from a
first difference of R_c, Lee 2010). With `attitude.brake_fraction` > 0 the tilt-prioritized law
shapes large errors by the square-root law of `braking_rate`, so that the moment it asks for to
stop at zero error stays within brake_fraction of what the actuator has (a saturated PD law
overshoots, and here a 1.2 N side force on each quadrotor grew into a 3 Hz tilt oscillation
that turned them over in 0.65 s).

Saturation (`attitude.saturation`): `vector` keeps the direction of the roll-pitch moment, scaling
(M_x, M_y) as one vector into the actuator's box, and clips yaw on its own, so a saturated command
still turns the thrust axis the right way; `per_axis` clips each component,
which turns the moment's direction.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.control import indi
from sandbox.core.jit import jit
from sandbox.control.linalg import cross, mat_t_mat, mat_t_vec, mat_vec, vee_antisym
from sandbox.control.slots import Slots

# ---- scalar parameters of the attitude level, ap[...]
_params = Slots()
YAW_COS = _params.next()  # b1d = (cos yaw, sin yaw, 0), the desired heading
YAW_SIN = _params.next()
LAW_TILT = _params.next()  # 1: tilt_prioritized; 0: lee
SATURATE_VECTOR = _params.next()  # 1: roll-pitch moment scaled as one vector; 0: per axis
SATURATE_ON = _params.next()  # 1: the command is saturated into the actuator's limits
RATE_FF = _params.next()  # 1: Omega_c from the first difference of R_c
DT_ATT = _params.next()  # s, the control step
BRAKE_FRACTION = _params.next()  # the square-root shaping's share of the actuator (0 = off)
MAX_AXIS_RATE = _params.next()  # rad/s, how fast the commanded thrust axis may turn (0 = off)
LAW_INDI = _params.next()  # 1: indi (the tilt-prioritized law's acceleration, reached incrementally)
INDI_ROTORS = _params.next()  # 1: M_f from the rotor speeds; 0: from the last command (indi.py)
INDI_FORCE = _params.next()  # 1: the cable level's thrust vectors corrected by the force observer (indi.py)
INDI_FILTER = _params.take(indi.N_COEFFICIENTS)  # the law's low-pass (indi.py)
INDI_FORCE_FILTER = _params.take(indi.N_COEFFICIENTS)  # the force observer's low-pass (indi.py)
N_ATTITUDE_PARAMS = _params.count
# ---- per-quadrotor columns of the quadrotor parameter table quad[i, ...]; x, y, z consecutive
_columns = Slots()
J_X = _columns.take(3)  # kg m^2, the diagonal inertia
J_Y, J_Z = J_X + 1, J_X + 2
KR_X = _columns.take(3)  # kR, the attitude gains per body axis
KR_Y, KR_Z = KR_X + 1, KR_X + 2
KOM_X = _columns.take(3)  # kOmega, the rate gains per body axis
KOM_Y, KOM_Z = KOM_X + 1, KOM_X + 2
F_MIN = _columns.next()  # N, the thrust range the controller plans for
F_MAX = _columns.next()
M_MAX_X = _columns.take(3)  # N m, the moment limits per body axis
M_MAX_Y, M_MAX_Z = M_MAX_X + 1, M_MAX_X + 2
MASS = _columns.next()  # kg, m_i
ML = _columns.next()  # kg m, m_i l_i
ROTOR_MAP = _columns.take(16)  # indi: the (4, 4) map from squared rotor speeds to [f, M], row-major
N_QUAD_PARAMS = _columns.count


@jit
def desired_rotation(u, b1d):
    """R_c with columns b1c, b2c, b3c: b3c along u and b1c toward the yaw direction b1d."""
    b3 = (1.0 / max(math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), 1e-9)) * u
    b2 = cross(b3, b1d)
    b2 = (1.0 / max(math.sqrt(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2]), 1e-9)) * b2
    b1 = cross(b2, b3)
    R_c = np.empty((3, 3))
    R_c[:, 0] = b1
    R_c[:, 1] = b2
    R_c[:, 2] = b3
    return R_c


@jit
def limited_axis(previous, u, max_angle):
    """u's direction, or `previous` (unit) turned toward it by max_angle along the great circle."""
    size = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    if size < 1e-9:
        return previous.copy()
    target = (1.0 / size) * u
    c = previous[0] * target[0] + previous[1] * target[1] + previous[2] * target[2]
    if c >= math.cos(max_angle):
        return target
    turn = cross(previous, target)
    s = math.sqrt(turn[0] * turn[0] + turn[1] * turn[1] + turn[2] * turn[2])
    if s < 1e-12:
        return previous.copy()
    turn = (1.0 / s) * turn
    return math.cos(max_angle) * previous + math.sin(max_angle) * cross(turn, previous)


@jit
def quaternion_wxyz(R):
    """Unit quaternion (w, x, y, z) of a rotation matrix, w >= 0 (Shepperd's method)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    q = np.empty(4)
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q[0], q[1], q[2], q[3] = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q[0], q[1], q[2], q[3] = (R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q[0], q[1], q[2], q[3] = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q[0], q[1], q[2], q[3] = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s
    q /= math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if q[0] < 0.0:
        q = -q
    return q


@jit
def tilt_yaw_errors(R, R_c):
    """(theta_xy, theta_z): the tilt and yaw parts of the error rotation R^T R_c, each as twice
    the vector part of its quaternion (module docstring), so that M = J kR theta drives R to R_c."""
    w, x, y, z = quaternion_wxyz(mat_t_mat(R, R_c))
    c = math.sqrt(w * w + z * z)
    theta_xy = np.zeros(3)
    theta_z = np.zeros(3)
    if c < 1e-12:  # upside down: any yaw split is valid; tilt about the axis (x, y) by pi
        theta_xy[0], theta_xy[1] = 2.0 * x, 2.0 * y
        return theta_xy, theta_z
    theta_xy[0] = 2.0 * (w * x - z * y) / c
    theta_xy[1] = 2.0 * (w * y + z * x) / c
    theta_z[2] = 2.0 * z / c  # w / c >= 0: the shorter yaw
    return theta_xy, theta_z


@jit
def braking_rate(theta, K, alpha):
    """The rate set-point for an error angle theta: K theta while small, and beyond theta_lin =
    alpha / K^2 the square-root law sqrt(2 alpha (theta - theta_lin / 2)), the fastest approach from
    which a deceleration of alpha still stops at zero error (continuous in value and slope). With
    alpha below the actuator's M_max / J the vehicle can always brake, so a large error closes
    without the overshoot a saturated PD law makes (and that, at this vehicle's inertia, turned
    into a growing tilt oscillation)."""
    theta_lin = alpha / (K * K)
    if theta <= theta_lin:
        return K * theta
    return math.sqrt(2.0 * alpha * (theta - 0.5 * theta_lin))


@jit
def shaped_error(theta, K, alpha):
    """theta scaled so that K * shaped = braking_rate(|theta|) along theta's direction."""
    size = math.sqrt(theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2])
    if size == 0.0 or alpha <= 0.0:
        return theta
    return (braking_rate(size, K, alpha) / (K * size)) * theta


@jit
def saturate(f, M, qp, vector):
    """Thrust into [f_min, f_max]; the moment into the box |M_k| <= M_max_k, by scaling (M_x, M_y)
    as one vector (vector = True) or clipping each component. Returns (f, M, saturated)."""
    sat = False
    if f < qp[F_MIN]:
        f, sat = qp[F_MIN], True
    if f > qp[F_MAX]:
        f, sat = qp[F_MAX], True
    out = M.copy()
    if vector:
        s = 1.0
        if abs(M[0]) > qp[M_MAX_X]:
            s = min(s, qp[M_MAX_X] / abs(M[0]))
        if abs(M[1]) > qp[M_MAX_Y]:
            s = min(s, qp[M_MAX_Y] / abs(M[1]))
        if s < 1.0:  # the limit / |M_k| quotient can land one ulp above the limit: clip that round-off
            out[0] = min(max(s * M[0], -qp[M_MAX_X]), qp[M_MAX_X])
            out[1] = min(max(s * M[1], -qp[M_MAX_Y]), qp[M_MAX_Y])
            sat = True
    else:
        for k in range(2):
            if abs(M[k]) > qp[M_MAX_X + k]:
                out[k], sat = math.copysign(qp[M_MAX_X + k], M[k]), True
    if abs(M[2]) > qp[M_MAX_Z]:
        out[2], sat = math.copysign(qp[M_MAX_Z], M[2]), True
    return f, out, sat


@jit
def attitude_control(u, R, Omega, quad, ap, R_c_prev, indi_mem, rotor_speeds):
    """Thrust f_i (n,), moment M_i (n, 3), attitude error e_Ri (n, 3) and a saturation flag (n,)
    for every quadrotor. R_c_prev (n, 3, 3) holds the last R_c for the rate feed-forward (updated
    in place; all zeros means none yet). The indi law reads and updates indi_mem (n, indi.N_ROWS,
    3) and reads rotor_speeds (n, 4), the latest telemetry; the other laws touch neither."""
    n = u.shape[0]
    b1d = np.array([ap[YAW_COS], ap[YAW_SIN], 0.0])
    thrust = np.empty(n)
    moment = np.empty((n, 3))
    e_R = np.empty((n, 3))
    saturated = np.zeros(n)
    for i in range(n):
        qp = quad[i]
        axis = u[i]
        if ap[MAX_AXIS_RATE] > 0.0 and (R_c_prev[i, 2, 2] != 0.0 or R_c_prev[i, 0, 0] != 0.0):
            # the commanded thrust axis turns at most MAX_AXIS_RATE from the last one: what a vehicle
            # of this inertia and moment limit can follow (the thrust magnitude is not limited)
            axis = limited_axis(R_c_prev[i, :, 2], u[i], ap[MAX_AXIS_RATE] * ap[DT_ATT])
        R_c = desired_rotation(axis, b1d)
        e_R[i] = vee_antisym(mat_t_mat(R_c, R[i]))  # e_R = (R_c^T R - R^T R_c)^vee / 2
        Om = Omega[i]
        J = qp[J_X:J_Z + 1]
        gyro = cross(Om, J * Om)  # Omega x J Omega
        e_Om = Om.copy()  # Omega_c = 0 ...
        if ap[RATE_FF] != 0.0:
            # ... unless asked: R_c_dot = R_c [Omega_c]x, so Omega_c ~ vee(R_c_prev^T R_c) / dt and
            # e_Omega = Omega - R^T R_c Omega_c (Lee 2010); its derivative term is left out (noisy).
            if R_c_prev[i, 2, 2] != 0.0 or R_c_prev[i, 0, 0] != 0.0:
                Om_c = (1.0 / ap[DT_ATT]) * vee_antisym(mat_t_mat(R_c_prev[i], R_c))
                e_Om = Om - mat_t_vec(R[i], mat_vec(R_c, Om_c))
        if ap[RATE_FF] != 0.0 or ap[MAX_AXIS_RATE] > 0.0:
            R_c_prev[i] = R_c
        kR = qp[KR_X:KR_Z + 1]
        kOm = qp[KOM_X:KOM_Z + 1]
        if ap[LAW_TILT] != 0.0 or ap[LAW_INDI] != 0.0:
            theta_xy, theta_z = tilt_yaw_errors(R[i], R_c)
            if ap[BRAKE_FRACTION] > 0.0:  # square-root shaping of the tilt and yaw errors, each on its own
                brake = ap[BRAKE_FRACTION]
                theta_xy = shaped_error(theta_xy, kR[0] / kOm[0], brake * min(qp[M_MAX_X] / J[0], qp[M_MAX_Y] / J[1]))
                theta_z = shaped_error(theta_z, kR[2] / kOm[2], brake * qp[M_MAX_Z] / J[2])
            alpha_d = kR * theta_xy + kR * theta_z - kOm * e_Om
            if ap[LAW_INDI] != 0.0:  # M_c = M_f + J (alpha_d - alpha_f), indi.py
                mem = indi_mem[i]
                if ap[INDI_ROTORS] != 0.0:
                    applied = indi.rotor_wrench(qp[ROTOR_MAP:ROTOR_MAP + 16].reshape(4, 4), rotor_speeds[i])[1:]
                else:
                    applied = mem[indi.LAST_MOMENT].copy()
                alpha_f, M_f = indi.filtered_feedback(Om, applied, mem, ap[INDI_FILTER:INDI_FILTER + indi.N_COEFFICIENTS],
                                                      J, ap[DT_ATT])
                M = M_f + J * (alpha_d - alpha_f)
            else:
                M = J * alpha_d + gyro
        else:
            M = J * (-kR * e_R[i] - kOm * e_Om) + gyro
        f = u[i, 0] * R[i, 0, 2] + u[i, 1] * R[i, 1, 2] + u[i, 2] * R[i, 2, 2]  # u . R e3
        if ap[SATURATE_ON] != 0.0:
            f, M, sat = saturate(f, M, qp, ap[SATURATE_VECTOR] != 0.0)
            saturated[i] = 1.0 if sat else 0.0
        thrust[i] = f
        moment[i] = M
        if ap[LAW_INDI] != 0.0:
            indi_mem[i, indi.LAST_MOMENT] = M
            indi_mem[i, indi.LAST_AXIS] = R[i, :, 2]
            indi_mem[i, indi.LAST_PUSH] = f * R[i, :, 2]
    return thrust, moment, e_R, saturated


@jit
def corrected_thrust_vectors(u, v, q, tension, quad, ap, g, indi_mem, rotor_speeds):
    """u_i - d_perp,i for every quadrotor (indi.cross_cable_force), in place. The thrust vector of
    the last step comes from the rotor speeds (their thrust along the last step's axis) or from the
    last command; before the first step, from the rest state f R e3 = m g e3 - T q."""
    for i in range(u.shape[0]):
        qp = quad[i]
        mem = indi_mem[i]
        m = qp[MASS]
        if mem[indi.STARTED, 1] == 0.0:
            push = -tension[i] * q[i]
            push[2] += m * g
        elif ap[INDI_ROTORS] != 0.0:
            push = indi.rotor_wrench(qp[ROTOR_MAP:ROTOR_MAP + 16].reshape(4, 4), rotor_speeds[i])[0] * mem[indi.LAST_AXIS]
        else:
            push = mem[indi.LAST_PUSH].copy()
        d = indi.cross_cable_force(v[i], push, q[i], m, g, mem,
                                   ap[INDI_FORCE_FILTER:INDI_FORCE_FILTER + indi.N_COEFFICIENTS], ap[DT_ATT])
        u[i] = u[i] - d
