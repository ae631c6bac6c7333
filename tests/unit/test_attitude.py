"""Lee 2010 attitude control of one quadrotor, integrated exactly on SO(3) here in numpy."""

import numpy as np

from sandbox.control import attitude, indi
from sandbox.core.conventions import expm_so3, rot_x, rot_z, rotation_angle
from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf


class AttitudeControl:
    """One quadrotor through the compiled attitude level (attitude.attitude_control)."""

    def __init__(self, J, kR, kOmega, yaw_rad=0.0, rate_feedforward=False, dt=0.002, law="lee", saturation="none",
                 moment_max=(np.inf, np.inf, np.inf), brake_fraction=0.0):
        self.quad = np.zeros((1, attitude.N_QUAD_PARAMS))
        self.quad[0, attitude.J_X:attitude.J_Z + 1] = np.ravel(J)
        self.quad[0, attitude.KR_X:attitude.KR_Z + 1] = kR
        self.quad[0, attitude.KOM_X:attitude.KOM_Z + 1] = kOmega
        self.quad[0, attitude.F_MIN], self.quad[0, attitude.F_MAX] = 0.0, np.inf
        self.quad[0, attitude.M_MAX_X:attitude.M_MAX_Z + 1] = moment_max
        self.ap = np.zeros(attitude.N_ATTITUDE_PARAMS)
        self.ap[attitude.YAW_COS], self.ap[attitude.YAW_SIN] = np.cos(yaw_rad), np.sin(yaw_rad)
        self.ap[attitude.RATE_FF], self.ap[attitude.DT_ATT] = float(rate_feedforward), dt
        self.ap[attitude.LAW_TILT] = float(law == "tilt_prioritized")
        self.ap[attitude.SATURATE_ON] = float(saturation != "none")
        self.ap[attitude.SATURATE_VECTOR] = float(saturation == "vector")
        self.ap[attitude.BRAKE_FRACTION] = brake_fraction
        self.R_c_prev = np.zeros((1, 3, 3))

    def desired_rotation(self, u):
        b1d = np.array([self.ap[attitude.YAW_COS], self.ap[attitude.YAW_SIN], 0.0])
        return attitude.desired_rotation(np.asarray(u, dtype=float), b1d)

    def control(self, i, u, R, Omega):
        f, M, e_R, _ = attitude.attitude_control(np.asarray(u, dtype=float)[None], np.asarray(R, dtype=float)[None],
                                                 np.asarray(Omega, dtype=float)[None], self.quad, self.ap, self.R_c_prev,
                                                 np.zeros((1, indi.N_ROWS, 3)), np.zeros((1, 4)))
        return f[0], M[0], e_R[0]


def simulate_attitude(R_start, duration=1.0, control_dt=0.002, substeps=20):
    """Rigid-body rotation J Omega_dot = M - Omega x J Omega, R_dot = R [Omega]x, with the moment
    held between control steps (as the plant does). Returns times, rotations, Psi values."""
    quad = read_quadrotor(resolve_urdf("quadrotor.urdf"))
    J = quad.inertia_diag
    ctrl = AttitudeControl(J, [2500.0] * 3, [100.0] * 3, yaw_rad=0.0)
    u = (0.0, 0.0, quad.mass * 9.81)  # hover thrust vector: desired b3 = e3
    R_c = np.array(ctrl.desired_rotation(u))
    R, Om = R_start.copy(), np.zeros(3)
    h = control_dt / substeps
    psi, rots = [], []
    for _ in range(int(duration / control_dt)):
        _, moment, _ = ctrl.control(0, u, R.tolist(), Om.tolist())
        M = np.array(moment)
        psi.append(0.5 * np.trace(np.eye(3) - R_c.T @ R))
        rots.append(R.copy())
        for _ in range(substeps):  # semi-implicit Euler with the exact exponential map
            Om = Om + h * (M - np.cross(Om, J * Om)) / J
            R = R @ expm_so3(h * Om)
    return np.array(psi), np.array(rots), R_c


def test_recovers_from_60_degree_tilt():
    psi, rots, R_c = simulate_attitude(rot_x(np.deg2rad(60.0)))
    final_error = np.rad2deg(rotation_angle(R_c, rots[-1]))
    # About 50 rad/s critically damped: after 1 s (50 time constants) the error is round-off.
    assert final_error < 0.01
    # Reaches within 1 degree in well under half a second.
    within = np.argmax(np.rad2deg(rotation_angle(R_c, rots)) < 1.0) * 0.002
    assert 0.0 < within < 0.3


def test_error_function_decreases():
    psi, _, _ = simulate_attitude(expm_so3(np.deg2rad(60.0) * np.array([0.6, 0.8, 0.0])))
    # Psi = tr(I - R_c^T R) / 2 starts at 1 - cos(60 deg) = 0.5 and never increases (critically damped,
    # starting at rest); allow round-off only.
    np.testing.assert_allclose(psi[0], 0.5, rtol=1e-9)
    assert np.all(np.diff(psi) <= 1e-12)
    assert psi[-1] < 1e-8


def test_rate_feedforward_cuts_the_lag_behind_a_turning_command():
    """A thrust direction coning at 2 rad/s: with Omega_c from the first difference of R_c the
    steady tracking error falls well below the error without it (a type-1 lag of ~w/kR * kOmega)."""
    quad = read_quadrotor(resolve_urdf("quadrotor.urdf"))
    J = quad.inertia_diag
    errors = {}
    for ff in (False, True):
        ctrl = AttitudeControl(J, [2500.0] * 3, [100.0] * 3, 0.0, rate_feedforward=ff, dt=0.002)
        R, Om = np.eye(3), np.zeros(3)
        worst = 0.0
        for k in range(1500):
            t = k * 0.002
            tilt, phase = np.deg2rad(20.0), 2.0 * t
            u = 10.0 * np.array([np.sin(tilt) * np.cos(phase), np.sin(tilt) * np.sin(phase), np.cos(tilt)])
            _, moment, e_R = ctrl.control(0, tuple(u), R.tolist(), Om.tolist())
            if t > 1.0:  # after the transient
                worst = max(worst, float(np.linalg.norm(e_R)))
            M = np.array(moment)
            for _ in range(10):
                Om = Om + 0.0002 * (M - np.cross(Om, J * Om)) / J
                R = R @ expm_so3(0.0002 * Om)
        errors[ff] = worst
    assert errors[True] < 0.3 * errors[False]


def _spin(ctrl, R_start, duration=1.0, control_dt=0.002, substeps=10):
    """Rigid rotation under the controller's (saturated) moment, upright hover command."""
    quad = read_quadrotor(resolve_urdf("quadrotor.urdf"))
    J = quad.inertia_diag
    u = (0.0, 0.0, quad.mass * 9.81)
    R, Om = R_start.copy(), np.zeros(3)
    h = control_dt / substeps
    tilts, yaws = [], []
    for _ in range(int(duration / control_dt)):
        _, moment, _ = ctrl.control(0, u, R, Om)
        tilts.append(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0))))  # b3 from the vertical (b3c = e3)
        yaws.append(np.degrees(abs(np.arctan2(R[1, 0] - R[0, 1], R[0, 0] + R[1, 1]))))  # heading about e3
        for _ in range(substeps):
            Om = Om + h * (np.asarray(moment) - np.cross(Om, J * Om)) / J
            R = R @ expm_so3(h * Om)
    return np.array(tilts), np.array(yaws)


def test_tilt_prioritized_law_rights_the_thrust_axis_before_the_yaw():
    """From 60 deg of tilt and 90 deg of yaw error, with the URDF's 6/6/1.5 N m box and vector
    saturation: the tilt-prioritised law with square-root braking brings the thrust axis within
    5 deg while the yaw error is still above 45 deg, keeps it there (no re-tilt while the yaw
    turns), and converges. Lee 2010's law with the same gains, which mixes the two errors in one
    vector, is not upright before the yaw is mostly done; the same law without braking (a
    saturated PD) rights the axis, then tilts it again by more than 10 deg."""
    quad = read_quadrotor(resolve_urdf("quadrotor.urdf"))
    start = rot_z(np.deg2rad(90.0)) @ rot_x(np.deg2rad(60.0))
    kR, kOm = [2500.0, 2500.0, 400.0], [100.0, 100.0, 40.0]

    def run(law, brake):
        ctrl = AttitudeControl(quad.inertia_diag, kR, kOm, law=law, saturation="vector", moment_max=quad.moment_max,
                               brake_fraction=brake)
        tilt, yaw = _spin(ctrl, start, duration=2.0)
        righted = int(np.argmax(tilt < 5.0))
        return tilt, yaw, righted

    tilt, yaw, righted = run("tilt_prioritized", 0.5)
    assert tilt[righted] < 5.0 and yaw[righted] > 45.0
    assert tilt[righted:].max() < 5.0  # no re-tilt while the yaw closes
    assert tilt[-1] < 0.1 and yaw[-1] < 1.0
    tilt, yaw, righted = run("lee", 0.5)
    assert yaw[righted] < 45.0
    tilt, yaw, righted = run("tilt_prioritized", 0.0)
    assert tilt[righted:].max() > 10.0


def test_vector_saturation_keeps_the_direction_of_the_tilt_moment():
    """A roll-pitch moment beyond the box is scaled as a vector (its direction kept, the larger
    component at its limit); per-axis clipping turns it. Yaw is clipped on its own."""
    qp = np.zeros(attitude.N_QUAD_PARAMS)
    qp[attitude.F_MIN], qp[attitude.F_MAX] = 0.0, 40.0
    qp[attitude.M_MAX_X], qp[attitude.M_MAX_Y], qp[attitude.M_MAX_Z] = 6.0, 6.0, 1.5
    rng = np.random.default_rng(0)
    for _ in range(2000):
        M = rng.normal(scale=20.0, size=3)
        _, out, sat = attitude.saturate(10.0, M, qp, True)
        assert np.all(np.abs(out[:2]) <= 6.0) and abs(out[2]) <= 1.5  # exactly: the actuators clip at 6.0
        if np.abs(M[:2]).max() > 6.0:
            assert sat
            np.testing.assert_allclose(out[0] * M[1] - out[1] * M[0], 0.0, atol=1e-9)  # parallel
            assert out[:2] @ M[:2] > 0 and np.isclose(np.abs(out[:2]).max(), 6.0)  # same sense, at the limit
        else:
            np.testing.assert_array_equal(out[:2], M[:2])
    M = np.array([30.0, 10.0, 0.0])
    _, clipped, _ = attitude.saturate(10.0, M, qp, False)
    assert np.degrees(np.arctan2(clipped[1], clipped[0])) > 40.0  # per axis: 18 deg turned into 45
    _, scaled, _ = attitude.saturate(10.0, M, qp, True)
    np.testing.assert_allclose(np.degrees(np.arctan2(scaled[1], scaled[0])), np.degrees(np.arctan2(10.0, 30.0)))
