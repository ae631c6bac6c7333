"""Estimation section of a scenario: from the measurements to the state the controller reads
(`sandbox.estimation`, docs/reference/sensing-and-estimation.md).

`model: ideal` passes the plant's true state through even while the sensors run (so sensing and
estimation can be studied apart; without sensors the estimator is not called at all). `filter` runs
Kalman filters on the motion-capture poses and the gyros. The filter takes the noise levels of its
measurements from the `sensing` section (it knows its sensors' specifications); the fields below
are its process models and its initial uncertainty.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import msgspec

from sandbox.config.types import Strict

# White-noise spectral densities; bounded above so .inf is refused.
Psd = Annotated[float, msgspec.Meta(gt=0, le=1e6)]


class _Translation(Strict, tag_field="type", kw_only=True, frozen=True):
    """Per-axis kinematic model of every body's position, driven by white noise in its highest
    derivative. A larger density follows manoeuvres faster and passes more measurement noise."""


class ConstantVelocityModel(_Translation, tag="constant_velocity", kw_only=True, frozen=True):
    """State (p, v) per axis; white acceleration of spectral density q (m^2/s^3)."""

    payload_acceleration_psd_m2_s3: Psd = 0.03
    quadrotor_acceleration_psd_m2_s3: Psd = 0.3


class ConstantAccelerationModel(_Translation, tag="constant_acceleration", kw_only=True, frozen=True):
    """State (p, v, a) per axis; white jerk of spectral density q (m^2/s^5)."""

    payload_jerk_psd_m2_s5: Psd = 0.3
    quadrotor_jerk_psd_m2_s5: Psd = 3.0


TranslationModel = Union[ConstantVelocityModel, ConstantAccelerationModel]


class EstimationConfig(Strict, frozen=True):
    """The filter starts from the run's initial state (the rest equilibrium the scenario defines)
    with the `initial_*` standard deviations as its uncertainty; the quadrotors' gyro biases start
    at 0 with the gyro's turn-on bias spread (sensing.gyro.initial_bias_std_rad_s)."""

    model: Literal["ideal", "filter"] = "ideal"
    # Constant acceleration: on the logged truth of figure8 and paper_group_b_cable it halved the
    # velocity errors of the best constant-velocity tuning (docs/reference/sensing-and-estimation.md).
    translation: TranslationModel = msgspec.field(default_factory=ConstantAccelerationModel)
    # Payload attitude: constant body angular velocity driven by white angular acceleration.
    payload_angular_acceleration_psd_rad2_s3: Psd = 0.03
    # With an IMU (sensing.model mocap_imu): the random walk of the offset between the measured and
    # the true acceleration (translation.py). The accelerometer's own bias walk is 3.6e-5; the offset
    # also moves as a body's tilt turns its bias in the world frame.
    accelerometer_offset_psd_m2_s5: Psd = 1e-3
    initial_position_std_m: Annotated[float, msgspec.Meta(gt=0, le=10)] = 0.01
    initial_velocity_std_mps: Annotated[float, msgspec.Meta(gt=0, le=100)] = 0.1
    initial_acceleration_std_mps2: Annotated[float, msgspec.Meta(gt=0, le=1000)] = 1.0
    initial_attitude_std_deg: Annotated[float, msgspec.Meta(gt=0, le=180)] = 2.0
    initial_angular_velocity_std_rad_s: Annotated[float, msgspec.Meta(gt=0, le=100)] = 0.1
    # With an IMU: the time constant of the low-pass on each cable's tension estimate, s (0 = none;
    # sandbox/estimation/tension.py).
    tension_filter_s: Annotated[float, msgspec.Meta(ge=0, le=10)] = 0.02
