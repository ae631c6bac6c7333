"""The IMU of `sensing.model: mocap_imu` (sandbox/sensing/accel.py) and the filter that integrates
it between motion-capture samples (sandbox/estimation/filter.py, translation.py): the specific force
it reads, the accelerometer offset the filter learns, what integrating it buys over the kinematic
filter on slow, late motion capture, and in closed loop (the ablation: IMU off, same noise)."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.api import simulate
from sandbox.config.estimation import EstimationConfig
from sandbox.config.sensing import AccelerometerConfig, GyroConfig, MocapConfig, SensingConfig
from sandbox.core.conventions import expm_so3
from sandbox.sensing import build_sensors
from sandbox.core.state import state_layout
from tests.support import synthetic_motion as sm

HZ, DT, G = 500, 1.0 / 500, 9.81
LAYOUT = state_layout(sm.N)
QUIET_GYRO = GyroConfig(noise_rad_s=0.0, bias_walk_rad_s_sqrt_s=0.0, initial_bias_std_rad_s=0.0)
QUIET_ACCEL = AccelerometerConfig(noise_mps2=0.0, bias_walk_mps2_sqrt_s=0.0, initial_bias_std_mps2=0.0)


def noiseless(model: str, rate_hz: int = HZ, latency_s: float = 0.0, accel=QUIET_ACCEL) -> SensingConfig:
    return SensingConfig(model=model, gyro=QUIET_GYRO, accelerometer=accel, mocap=MocapConfig(
        rate_hz=rate_hz, latency_s=latency_s, position_noise_m=0.0, angle_noise_deg=0.0))


def rows_with(velocity_of_t, R: np.ndarray, steps: int) -> np.ndarray:
    """Truth rows whose every body has the velocity velocity_of_t(t) (3,) and the attitude R."""
    rows = np.zeros((steps, LAYOUT.size))
    for k in range(steps):
        v = velocity_of_t(k * DT)
        LAYOUT.view(rows[k], "v0")[:] = v
        LAYOUT.view(rows[k], "v")[:] = v
        LAYOUT.view(rows[k], "R0")[:] = R
        LAYOUT.view(rows[k], "R")[:] = R
    return rows


@pytest.mark.parametrize("case", ["hover", "free_fall"])
def test_accelerometer_reads_the_specific_force_in_the_body_frame(case):
    """A body held still reads R^T g e3 (gravity's reaction, 9.81 m/s^2 along world up, seen in a
    frame rolled by 30 deg); a body in free fall reads 0, whatever its attitude. Noiseless, to 1e-9."""
    R = expm_so3(np.array([np.radians(30.0), 0.0, 0.0]))
    fall = case == "free_fall"
    rows = rows_with(lambda t: np.array([0.3, 0.0, -G * t if fall else 0.0]), R, 20)
    sensors = build_sensors(noiseless("mocap_imu"), LAYOUT, HZ, seed=0)
    want = np.zeros(3) if fall else R.T @ np.array([0.0, 0.0, G])
    for k, truth in enumerate(rows):
        force = sensors.measure(k, truth).accel.force
        assert force.shape == (sm.N + 1, 3)
        if k > 0:  # step 0 is the rest the run starts from
            np.testing.assert_allclose(force, np.tile(want, (sm.N + 1, 1)), atol=1e-9)


def test_accelerometer_readings_are_a_function_of_the_seed():
    """Same seed, same bits; another seed, other noise."""
    rows = sm.circle(np.arange(0, 0.2, DT))
    cfg = SensingConfig(model="mocap_imu")

    def readings(seed):
        sensors = build_sensors(cfg, LAYOUT, HZ, seed)
        return np.array([sensors.measure(k, r).accel.force.copy() for k, r in enumerate(rows)])

    a, b, c = readings(3), readings(3), readings(4)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_filter_learns_the_accelerometer_bias_as_its_offset():
    """Level bodies at rest, accelerometers with a turn-on bias b (0.196 m/s^2 per axis spread) and
    no other error: u = f - g e3 = b, so the offset state c must converge to -b (world = body frame)
    within 1 mm/s^2 in 10 s, and the velocity estimate stay below 1 mm/s."""
    steps = int(10 * HZ)
    rows = rows_with(lambda t: np.zeros(3), np.eye(3), steps)
    rows[:, LAYOUT.slices["x"][0]] = (sm.RHO + [0.0, 0.0, 1.0]).ravel()  # the cables' geometry (q_i) must exist
    accel = AccelerometerConfig(noise_mps2=0.0, bias_walk_mps2_sqrt_s=0.0)
    est, sensors, estimator = sm.run(rows, noiseless("mocap_imu", 100, 0.01, accel), EstimationConfig(model="filter"))
    np.testing.assert_allclose(estimator.acceleration_offset, -sensors.accel.bias, atol=1e-3)
    v = LAYOUT.unpack(est[-HZ:])
    assert np.abs(v["v"]).max() < 1e-3 and np.abs(v["v0"]).max() < 1e-3


def test_integrating_the_imu_carries_velocities_between_slow_late_samples():
    """Motion capture at 100 Hz and 10 ms late, everything noiseless, on the circle motion (which
    neither filter's model describes exactly). The kinematic filter must guess the motion between
    samples; the IMU filter integrates it, and its only error is the mean acceleration over one
    control step, integrated trapezoidally. Measured: IMU 0.12 mm/s, kinematic 37 mm/s. Asserted:
    the IMU's error below 1 mm/s on every body, and at least 20 times below the kinematic filter's;
    the cable rates below 1e-3 rad/s."""
    t = np.arange(0, 6, DT)
    rows = sm.circle(t)
    skip = int(1.0 * HZ)
    errors = {}
    for model in ("mocap_imu", "mocap_gyro"):
        est, _, _ = sm.run(rows, noiseless(model, 100, 0.01), EstimationConfig(model="filter"))
        a, b = LAYOUT.unpack(rows[skip:]), LAYOUT.unpack(est[skip:])
        errors[model] = {f: float(np.linalg.norm(a[f] - b[f], axis=-1).max()) for f in ("v0", "v", "omega")}
    imu, kin = errors["mocap_imu"], errors["mocap_gyro"]
    assert max(imu["v0"], imu["v"]) < 1e-3, imu
    assert max(kin["v0"], kin["v"]) > 20 * max(imu["v0"], imu["v"]), (imu, kin)
    assert imu["omega"] < 1e-3, imu


@pytest.mark.parametrize("sensing", ["mocap_imu", "mocap_gyro"])
def test_closed_loop_figure8_at_realistic_noise_needs_the_imu(sensing):
    """figure8 at the paper's gains with the realistic sensing defaults (motion capture 100 Hz,
    1.5 mm, 0.5 deg, 10 ms late): with the IMU the payload follows within 1 cm RMS; with gyros only
    (the same noise) the velocity estimate is too poor and the run diverges (the ablation)."""
    result, _ = simulate("scenarios/figure8.yaml", duration=8,
                         overrides={"sensing.model": sensing, "estimation.model": "filter"})
    if sensing == "mocap_imu":
        assert result.status.value == "completed", result.reason
        assert result.metrics["pos_rms_m"] < 0.01
        assert result.metrics["est_vel_rms_mps"] < 0.03
    else:
        assert result.status.value == "diverged"
