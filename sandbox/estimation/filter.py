"""The `estimation: filter` estimator: Kalman filters on the motion-capture poses and the gyros,
run at the control rate, a fixed lag behind the present.

A motion-capture sample arrives `lag` control steps after it was taken. So every filter keeps its
estimate at the capture time of the sample that arrives now (step k - lag), where the sample can be
fused exactly, and the output is that estimate carried forward to step k:
- positions and velocities: F(h dt) X (translation.py), h = min(k, lag) steps;
- payload attitude: R0 exp([Omega0 h dt]_x) (constant body rate, attitude.py);
- quadrotor attitude: replayed through the h gyro readings since the capture time with the bias
  estimate (only when a sample has just changed the lagged estimate; otherwise one more step of the
  previous output); Omega_i = latest gyro reading - bias estimate;
- cable directions and rates from those poses (cable.py); stretch is not estimated (0); tension is
  estimated from the quadrotors' specific forces and commanded thrusts (tension.py).
This is exact for a linear filter (the same numbers as fusing each sample at its own time and
predicting to now) at the cost of h extra gyro steps per quadrotor and sample.

With an IMU on every body (sensing.model mocap_imu, `FilterParams.imu`) the payload's attitude is
gyro-driven like a quadrotor's (beta is then its gyro bias, Omega0 the reading minus it), and every
body's translation is driven by its accelerometer, u = R f - g e3 (translation.py): the lagged
filter takes step k - lag's reading turned by the attitude just carried there, and the output
replays the last h gyro and accelerometer readings, attitude first, then translation.

Gyro readings are integrated with the trapezoidal rule, R <- R exp([((w_{k-1} + w_k) / 2 - b) dt]_x),
whose error is third order in dt (the held reading of a zero-order hold leaves dt/2 times every change
of rate as an attitude error). The per-step path is one compiled call (`_step`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.core.jit import jit
from sandbox.estimation import attitude, so3, translation
from sandbox.estimation.cable import cable_state
from sandbox.estimation.tension import TensionObserver
from sandbox.core.conventions import STANDARD_GRAVITY
from sandbox.core.layout import Layout
from sandbox.core.measurements import Measurements
from sandbox.core.tunables import NO_TUNABLES

FIELDS = ("x0", "v0", "R0", "Omega0", "x", "v", "R", "Omega", "q", "omega", "tension", "stretch")
# The smallest gyro angle variance per step the filter assumes (rad^2): with a noiseless gyro and
# noiseless motion capture the innovation covariance would otherwise be singular.
MIN_GYRO_ANGLE_VARIANCE = 1e-18


@dataclass(frozen=True)
class FilterParams:
    """Everything the filter knows: its sensors' specifications and its own models (SI units)."""

    control_hz: int
    lag_steps: int  # the motion capture's latency in control steps
    translation_order: int  # 2: constant velocity, 3: constant acceleration
    payload_psd: float  # white acceleration (order 2, m^2/s^3) or jerk (order 3, m^2/s^5)
    quadrotor_psd: float
    payload_angular_psd: float  # white angular acceleration of the payload, rad^2/s^3
    position_noise_m: float  # motion capture, per axis
    angle_noise_rad: float  # motion capture, per axis
    gyro_noise_rad_s: float  # per reading
    gyro_every: int  # control steps per gyro reading
    bias_walk_rad_s_sqrt_s: float
    initial_bias_std_rad_s: float
    initial_position_std_m: float
    initial_velocity_std_mps: float
    initial_acceleration_std_mps2: float
    initial_attitude_std_rad: float
    initial_angular_velocity_std_rad_s: float
    # An IMU on every body (sensing.model mocap_imu): the payload's attitude is then gyro-driven like
    # a quadrotor's, and every body's translation is driven by its accelerometer (translation.py).
    imu: bool = False
    gravity_mps2: float = STANDARD_GRAVITY
    accel_noise_density: float = 0.0  # q_a, (m/s^2)^2 / Hz: reading variance times reading period
    accel_offset_psd: float = 0.0  # q_c, (m/s^3)^2 / Hz: how fast the acceleration offset may drift
    initial_accel_offset_std_mps2: float = 0.0
    # The cable tension observer (tension.py): quadrotor masses, the thrust they start with, and the
    # low-pass time constant.
    quad_mass: tuple = ()
    rest_thrust: tuple = ()
    tension_tau_s: float = 0.02


def workspace_layout(n: int, d: int, lag: int) -> Layout:
    """Every array the compiled step reads or writes, as named parts of one float row: the step is
    then one call with a few arguments (numba's dispatch costs ~0.15 us per argument)."""
    nb = n + 1
    return Layout([
        ("X", (nb, 3, d)),  # translation: means per body and axis, bodies payload first
        ("P", (nb, d, d)),  # translation: covariance per body (shared by its axes)
        ("F1", (d, d)),  # F(dt)
        ("Qt", (nb, d, d)),  # Q(dt) per body
        ("Fh", (lag + 1, d, d)),  # F(h dt), h = 0 .. lag
        ("Ra", (nb, 3, 3)),  # attitude at the lagged time
        ("Ba", (nb, 3)),  # beta: payload Omega0 (its gyro bias with an IMU), quadrotor gyro biases
        ("Pa", (nb, 6, 6)),  # attitude error covariances
        ("Rc", (nb, 3, 3)),  # gyro-driven attitudes now (lagged + gyro replay); row 0 with an IMU only
        ("ring", (lag + 2, nb, 3)),  # gyro readings of steps k - lag - 1 .. k; row 0 with an IMU only
        ("Xc", (nb, 3, d)),  # IMU: translation means now (lagged + accelerometer replay)
        ("ringa", (lag + 2, nb, 3)),  # IMU: accelerometer readings of steps k - lag - 1 .. k
        ("rho", (n, 3)),  # attachment points, payload frame
        ("noise", (7,)),  # dt, r_pos, r_att, qa, qb_quad, qb_payload, g
    ])


class KinematicFilter:
    """estimate(truth, measurements) -> state row; `truth` is never read (the ideal estimator's
    argument, kept so both have one signature)."""

    tunables = NO_TUNABLES  # the filter's noise model is fixed for a run (the estimation section)

    def __init__(self, layout: Layout, rho: np.ndarray, initial_state: np.ndarray, p: FilterParams):
        n = layout.slices["tension"][1][0]
        self.layout, self.p = layout, p
        self.n = n
        self.dt = dt = 1.0 / p.control_hz
        self.lag = p.lag_steps
        nb, d = n + 1, p.translation_order
        ws_layout = workspace_layout(n, d, self.lag)
        self.workspace = np.zeros(ws_layout.size)
        w = {name: ws_layout.view(self.workspace, name) for name in ws_layout.slices}  # views: writes land in it
        # dims: n, d, lag, imu (0/1), then the start of every workspace part and of every output field
        self.dims = np.array([n, d, self.lag, int(p.imu)] + [ws_layout.slices[f][0].start for f, _ in ws_layout.fields]
                             + [layout.slices[f][0].start for f in FIELDS], dtype=np.int64)
        init = {f: layout.view(np.asarray(initial_state, dtype=float), f) for f in FIELDS}
        w["X"][0, :, 0], w["X"][0, :, 1] = init["x0"], init["v0"]
        w["X"][1:, :, 0], w["X"][1:, :, 1] = init["x"], init["v"]
        third = p.initial_accel_offset_std_mps2 if p.imu else p.initial_acceleration_std_mps2
        p0 = [p.initial_position_std_m**2, p.initial_velocity_std_mps**2, third**2][:d]
        w["P"][:] = np.diag(p0)
        w["F1"][:] = translation.transition(d, dt)
        w["Fh"][:] = [translation.transition(d, h * dt) for h in range(self.lag + 1)]
        if p.imu:  # white accelerometer noise on v_dot, a random walk of the offset (translation.py)
            if d != 3:
                raise ValueError("an IMU filter needs the constant_acceleration translation model")
            q_imu = np.zeros((3, 3))
            q_imu[:2, :2] = translation.process_noise(2, dt, p.accel_noise_density)
            q_imu += translation.process_noise(3, dt, p.accel_offset_psd)
            w["Qt"][:] = q_imu
        else:
            w["Qt"][:] = [translation.process_noise(d, dt, q) for q in [p.payload_psd] + [p.quadrotor_psd] * n]
        w["Xc"][:] = w["X"]
        w["Ra"][0], w["Ra"][1:] = init["R0"], init["R"]
        w["Ba"][0] = 0.0 if p.imu else init["Omega0"]  # the payload's gyro bias, or its body rate
        payload_var = p.initial_bias_std_rad_s**2 if p.imu else p.initial_angular_velocity_std_rad_s**2
        beta_var = [payload_var] + [p.initial_bias_std_rad_s**2] * n
        for b in range(nb):
            w["Pa"][b, :3, :3] = np.eye(3) * p.initial_attitude_std_rad**2
            w["Pa"][b, 3:, 3:] = np.eye(3) * beta_var[b]
        w["Rc"][0], w["Rc"][1:] = init["R0"], init["R"]
        w["rho"][:] = rho
        # The gyro's angle variance per control step: a reading held for `every` steps has its noise
        # in all of them, so each step carries every * (sigma dt)^2 (the sum over the hold is right).
        qa = max(p.gyro_every * (p.gyro_noise_rad_s * dt) ** 2, MIN_GYRO_ANGLE_VARIANCE)
        w["noise"][:] = [dt, p.position_noise_m**2, p.angle_noise_rad**2, qa, p.bias_walk_rad_s_sqrt_s**2,
                         p.payload_angular_psd, p.gravity_mps2]
        self.views = w
        self.tension = None  # without the quadrotors' masses (a caller that gives none) tension reads 0
        self._specific_force = np.zeros((n, 3))
        if len(p.quad_mass) == n:
            self.tension = TensionObserver(np.array(p.quad_mass), init["tension"], np.array(p.rest_thrust), dt,
                                           p.tension_tau_s)

    def observe_command(self, thrust: np.ndarray) -> None:
        """The thrust the controller just commanded (the tension observer's input)."""
        if self.tension is not None:
            self.tension.observe_command(thrust)

    def estimate(self, truth: np.ndarray, measurements: Measurements) -> np.ndarray:
        m = measurements
        mocap = m.mocap
        if mocap.fresh and abs(mocap.stamp - (m.k - self.lag) * self.dt) > 0.5 * self.dt:
            raise ValueError(f"motion-capture sample stamped {mocap.stamp} s arrived at {m.t} s; the filter "
                             f"expects a latency of {self.lag} control steps")
        out = np.empty(self.layout.size)
        accel = _NO_ACCEL
        if self.p.imu:
            assert m.accel is not None  # sensing mocap_imu measures the accelerometer every step
            accel = m.accel.force
        _step(m.k, mocap.fresh, mocap.position, mocap.rotation, mocap.valid, m.gyro.rate, accel, self.workspace,
              self.dims, out)
        if self.tension is not None:
            layout = self.layout
            if self.p.imu:  # the accelerometers' readings (body frames)
                force = accel[1:]
            else:  # the filter's acceleration estimates (constant acceleration), or none, plus g e3
                force = self._specific_force
                force[:] = self.views["X"][1:, :, 2] if self.p.translation_order == 3 else 0.0
                force[:, 2] += self.p.gravity_mps2
            layout.view(out, "tension")[:] = self.tension.update(layout.view(out, "R"), layout.view(out, "q"), force,
                                                                   self.p.imu)
        return out

    @property
    def gyro_bias(self) -> np.ndarray:
        """(n, 3) the current estimate of every quadrotor's gyro bias, rad/s."""
        return self.views["Ba"][1:].copy()

    @property
    def acceleration_offset(self) -> np.ndarray:
        """(n + 1, 3) with an IMU: the lagged estimate of every body's accelerometer offset c
        (world frame, m/s^2), payload first."""
        return self.views["X"][:, :, 2].copy()

    @property
    def covariances(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the lagged covariances: translation (n + 1, d, d), attitude (n + 1, 6, 6)."""
        return self.views["P"].copy(), self.views["Pa"].copy()


_NO_ACCEL = np.zeros((1, 3))  # the accelerometer argument of a filter without an IMU (never read)


@jit
def _views(ws, dims):
    """The workspace parts of `workspace_layout`, as arrays of their shapes (views, no copies)."""
    n, d, lag = dims[0], dims[1], dims[2]
    nb = n + 1
    o = dims[4:18]
    return (ws[o[0]:o[1]].reshape((nb, 3, d)), ws[o[1]:o[2]].reshape((nb, d, d)), ws[o[2]:o[3]].reshape((d, d)),
            ws[o[3]:o[4]].reshape((nb, d, d)), ws[o[4]:o[5]].reshape((lag + 1, d, d)),
            ws[o[5]:o[6]].reshape((nb, 3, 3)), ws[o[6]:o[7]].reshape((nb, 3)), ws[o[7]:o[8]].reshape((nb, 6, 6)),
            ws[o[8]:o[9]].reshape((nb, 3, 3)), ws[o[9]:o[10]].reshape((lag + 2, nb, 3)),
            ws[o[10]:o[11]].reshape((nb, 3, d)), ws[o[11]:o[12]].reshape((lag + 2, nb, 3)),
            ws[o[12]:o[13]].reshape((n, 3)), ws[o[13]:o[13] + 7])


@jit
def _world_acceleration(R, force, g, u):
    """u[b] = R[b] f[b] - g e3: the measured acceleration in the world frame."""
    for b in range(R.shape[0]):
        for j in range(3):
            u[b, j] = R[b, j, 0] * force[b, 0] + R[b, j, 1] * force[b, 1] + R[b, j, 2] * force[b, 2]
        u[b, 2] -= g


@jit
def _step(k, fresh, z_pos, z_rot, valid, gyro, accel, ws, dims, out):
    X, P, F1, Qt, Fh, Ra, Ba, Pa, Rc, ring, Xc, ringa, rho, noise = _views(ws, dims)
    dt, r_pos, r_att, qa, qb_quad, qb_payload, g = (noise[0], noise[1], noise[2], noise[3], noise[4], noise[5],
                                                    noise[6])
    lag = dims[2]
    imu = dims[3] == 1
    nb = X.shape[0]
    n = nb - 1
    g0 = 0 if imu else 1  # the first gyro-driven body: the payload has a gyro only with an IMU
    size = ring.shape[0]
    slot = k % size
    for b in range(g0, nb):
        for j in range(3):
            ring[slot, b, j] = gyro[b - g0, j]
            if imu:
                ringa[slot, b, j] = accel[b, j]
    tmp = np.empty((3, 3))
    rate = np.empty(3)
    u = np.empty((nb, 3))
    # 1. The lagged filters advance from step k - lag - 1 to k - lag (once k - lag >= 1).
    if k >= lag + 1:
        if not imu:
            translation.predict(X, P, F1, Qt)
            attitude.propagate_covariance(Pa[0], Ra[0], 1.0, dt, 0.0, qb_payload)
            attitude.rotate_by_rate(Ra[0], Ba[0], dt, tmp)
            so3.copy3(tmp, Ra[0])
        s0, s1 = (k - lag - 1) % size, (k - lag) % size
        for b in range(g0, nb):
            attitude.propagate_covariance(Pa[b], Ra[b], -1.0, dt, qa, qb_quad)
            for j in range(3):
                rate[j] = 0.5 * (ring[s0, b, j] + ring[s1, b, j]) - Ba[b, j]
            attitude.rotate_by_rate(Ra[b], rate, dt, tmp)
            so3.copy3(tmp, Ra[b])
        if imu:  # the accelerometers, turned by the attitudes just carried to step k - lag
            translation.predict(X, P, F1, Qt)
            _world_acceleration(Ra, ringa[s1], g, u)
            translation.add_input(X, dt, u)
    # 2. The sample arriving now was captured at step k - lag: fuse it there.
    if fresh:
        translation.update(X, P, z_pos, valid, r_pos)
        for b in range(nb):
            if valid[b]:
                attitude.update(Ra[b], Ba[b], Pa[b], z_rot[b], r_att)
    # 3. Carry the lagged estimates forward h steps, to step k.
    h = min(k, lag)
    pos = np.empty((nb, 3))
    vel = np.empty((nb, 3))
    if not imu:
        translation.extrapolate(X, Fh[h], pos, vel)
    R0 = np.empty((3, 3))
    if not imu:
        attitude.rotate_by_rate(Ra[0], Ba[0], h * dt, R0)
    if fresh or k == 0:  # the lagged estimates changed: replay the gyros (and accelerometers) from step k - h
        for b in range(g0, nb):
            so3.copy3(Ra[b], Rc[b])
        if imu:
            Xc[:] = X
        for s in range(k - h, k):
            for b in range(g0, nb):
                for j in range(3):
                    rate[j] = 0.5 * (ring[s % size, b, j] + ring[(s + 1) % size, b, j]) - Ba[b, j]
                attitude.rotate_by_rate(Rc[b], rate, dt, tmp)
                so3.copy3(tmp, Rc[b])
            if imu:
                _world_acceleration(Rc, ringa[(s + 1) % size], g, u)
                translation.advance_means(Xc, F1, dt, u)
    else:  # one more step on the previous output
        for b in range(g0, nb):
            for j in range(3):
                rate[j] = 0.5 * (ring[(k - 1) % size, b, j] + ring[k % size, b, j]) - Ba[b, j]
            attitude.rotate_by_rate(Rc[b], rate, dt, tmp)
            so3.copy3(tmp, Rc[b])
        if imu:
            _world_acceleration(Rc, ringa[slot], g, u)
            translation.advance_means(Xc, F1, dt, u)
    if imu:
        so3.copy3(Rc[0], R0)
        for b in range(nb):
            for j in range(3):
                pos[b, j] = Xc[b, j, 0]
                vel[b, j] = Xc[b, j, 1]
    # 4. The state row, in sandbox.core.state.state_layout order (FIELDS).
    o = dims[18:]  # where each field of FIELDS starts in the row
    o_x0, o_v0, o_R0, o_W0, o_x, o_v, o_R, o_W, o_q, o_w, o_t, o_s = (o[0], o[1], o[2], o[3], o[4], o[5], o[6],
                                                                     o[7], o[8], o[9], o[10], o[11])
    W0 = np.empty(3)
    for j in range(3):
        W0[j] = gyro[0, j] - Ba[0, j] if imu else Ba[0, j]
    for j in range(3):
        out[o_x0 + j] = pos[0, j]
        out[o_v0 + j] = vel[0, j]
        out[o_W0 + j] = W0[j]
        for c in range(3):
            out[o_R0 + 3 * j + c] = R0[j, c]
    q = np.empty((n, 3))
    omega = np.empty((n, 3))
    cable_state(pos[0], vel[0], R0, W0, pos[1:], vel[1:], rho, q, omega)
    for i in range(n):
        for j in range(3):
            out[o_x + 3 * i + j] = pos[1 + i, j]
            out[o_v + 3 * i + j] = vel[1 + i, j]
            out[o_W + 3 * i + j] = gyro[i + 1 - g0, j] - Ba[1 + i, j]
            out[o_q + 3 * i + j] = q[i, j]
            out[o_w + 3 * i + j] = omega[i, j]
            for c in range(3):
                out[o_R + 9 * i + 3 * j + c] = Rc[1 + i, j, c]
        out[o_t + i] = 0.0
        out[o_s + i] = 0.0
