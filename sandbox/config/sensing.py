"""Sensing section of a scenario: what the estimator measures (`sandbox.sensing`).

`model: ideal` (the default) has no sensors: the controller reads the plant's true state, as the
paper's loop does. `mocap_gyro` adds motion capture of every body's pose and a
gyroscope on every quadrotor; `estimation` then says what turns the measurements into the state the
controller reads. The defaults are realistic settings: motion capture at 100 Hz
with 1.5 mm and 0.5 deg noise and 10 ms latency (a Vicon/OptiTrack room), and the ADIS16448 gyro
figures that RotorS uses as its IMU defaults (rotors_simulator, gazebo_imu_plugin.h). `mocap_imu`
puts a whole IMU, gyroscope and accelerometer, on every body including the payload: the filter then
integrates the measured accelerations and body rates between motion-capture samples instead of
assuming smooth motion, which is what lets a 100 Hz, 10 ms motion capture close the paper's loops.
"""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec

from sandbox.config.types import Strict

Rate = Annotated[int, msgspec.Meta(ge=1, le=20000)]


class MocapConfig(Strict, frozen=True):
    """Motion capture of the payload's and every quadrotor's pose.

    A sample is taken every control_hz / rate_hz control steps (rate_hz must divide control_hz)
    and delivered `latency_s` later, stamped with its capture time. Each body's position gets white
    Gaussian noise of `position_noise_m` per axis; its attitude is turned by a random rotation
    vector (body frame) of `angle_noise_deg` per axis. With `dropout_probability` a body is
    independently missing from a sample."""

    rate_hz: Rate = 100
    position_noise_m: Annotated[float, msgspec.Meta(ge=0, le=1)] = 0.0015
    angle_noise_deg: Annotated[float, msgspec.Meta(ge=0, le=45)] = 0.5
    # A whole number of control steps (checked against rates.control_hz).
    latency_s: Annotated[float, msgspec.Meta(ge=0, le=1)] = 0.01
    dropout_probability: Annotated[float, msgspec.Meta(ge=0, lt=1)] = 0.0


class GyroConfig(Strict, frozen=True):
    """A rate gyroscope on every quadrotor, body frame: Omega_i + b_i + white noise, read every
    control_hz / rate_hz control steps (rate_hz must divide control_hz) and held in between.

    `noise_rad_s` is the standard deviation of one reading. From a datasheet noise density N
    (rad/s/sqrt(Hz)) it is N sqrt(rate_hz): the default is RotorS's ADIS16448 density 3.39e-4 at
    500 Hz. The bias b_i starts at a random value of `initial_bias_std_rad_s` per axis (the turn-on
    bias, 0.5 deg/s) and walks: b += `bias_walk_rad_s_sqrt_s` sqrt(1 / rate_hz) w, w ~ N(0, I)."""

    rate_hz: Rate = 500
    noise_rad_s: Annotated[float, msgspec.Meta(ge=0, le=10)] = 0.0076
    bias_walk_rad_s_sqrt_s: Annotated[float, msgspec.Meta(ge=0, le=1)] = 3.9e-5
    initial_bias_std_rad_s: Annotated[float, msgspec.Meta(ge=0, le=1)] = 0.0087


class AccelerometerConfig(Strict, frozen=True):
    """An accelerometer beside each gyroscope (`model: mocap_imu`), read at the gyro's rate: the
    specific force f = R^T (a + g e3) + b_a + white noise, body frame, m/s^2, where a is the body's
    mean acceleration over the reading's period (what an accelerometer's anti-aliasing filter
    delivers). The bias b_a starts at `initial_bias_std_mps2` per axis and walks like the gyro's.

    Defaults: RotorS's ADIS16448 figures (gazebo_imu_plugin.h): noise density 4.0e-3 m/s^2/sqrt(Hz),
    that is 0.089 m/s^2 per reading at 500 Hz; bias random walk 6.0e-3 m/s^2/sqrt(s); turn-on bias
    0.196 m/s^2 (RotorS's 0.02 g)."""

    noise_mps2: Annotated[float, msgspec.Meta(ge=0, le=100)] = 0.089
    bias_walk_mps2_sqrt_s: Annotated[float, msgspec.Meta(ge=0, le=10)] = 6.0e-3
    initial_bias_std_mps2: Annotated[float, msgspec.Meta(ge=0, le=10)] = 0.196


class RotorSpeedConfig(Strict, frozen=True):
    """Each quadrotor's four rotor speeds as its ESCs report them (bidirectional DShot telemetry),
    read every control_hz / rate_hz control steps and held in between: w_meas = w + sigma n, n ~
    N(0, I_4), rad/s. Needs `actuation.model: rotors`. Off: a controller that asks for the rotor
    speeds (`controller.attitude.law: indi`) reads the true ones. The default noise, 5 rad/s, is
    about 0.6 % of the hover speed of urdf/quadrotor.urdf on the default rotors."""

    enabled: bool = False
    rate_hz: Rate = 500
    noise_radps: Annotated[float, msgspec.Meta(ge=0, le=1000)] = 5.0


class SensingConfig(Strict, frozen=True):
    # `mocap_imu`: motion capture, and an IMU (gyroscope and accelerometer) on every body, the payload
    # included; `mocap_gyro`: motion capture and a gyroscope on every quadrotor.
    model: Literal["ideal", "mocap_gyro", "mocap_imu"] = "ideal"
    mocap: MocapConfig = MocapConfig()
    gyro: GyroConfig = GyroConfig()
    accelerometer: AccelerometerConfig = AccelerometerConfig()  # model mocap_imu only
    rotor_speeds: RotorSpeedConfig = RotorSpeedConfig()  # with any model; needs actuation.model rotors
