"""Estimators: from the sensors' measurements to the state row the controller reads (the
`estimation:` section).

`estimate(truth, measurements)` is called once per control step, after the sensors' `measure`, with
the true state row and that step's `sandbox.core.measurements.Measurements`; it returns a new numpy row
in `sandbox.core.state.state_layout(n)`. `IdealEstimator` returns the truth (sensing on, estimation off);
`KinematicFilter` (filter.py) never reads it. docs/reference/sensing-and-estimation.md has the equations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sandbox.config.estimation import ConstantVelocityModel, EstimationConfig
from sandbox.config.sensing import SensingConfig
from sandbox.estimation.filter import FilterParams, KinematicFilter
from sandbox.core.conventions import STANDARD_GRAVITY
from sandbox.core.layout import Layout
from sandbox.core.measurements import Measurements
from sandbox.core.tunables import NO_TUNABLES


class IdealEstimator:
    """Passes the true state through: the sensors run, the controller still reads the truth."""

    tunables = NO_TUNABLES

    def estimate(self, truth: np.ndarray, measurements: Measurements) -> np.ndarray:
        return truth

    def observe_command(self, thrust: np.ndarray) -> None:
        """The commanded thrust (unused: the truth needs no input)."""


def filter_params(est: EstimationConfig, sensing: SensingConfig, control_hz: int,
                  gravity_mps2: float = STANDARD_GRAVITY, quad_mass: Sequence[float] | np.ndarray = (),
                  rest_thrust: Sequence[float] | np.ndarray = ()) -> FilterParams:
    t = est.translation
    if isinstance(t, ConstantVelocityModel):
        order, payload_psd, quadrotor_psd = 2, t.payload_acceleration_psd_m2_s3, t.quadrotor_acceleration_psd_m2_s3
    else:
        order, payload_psd, quadrotor_psd = 3, t.payload_jerk_psd_m2_s5, t.quadrotor_jerk_psd_m2_s5
    m, g, a = sensing.mocap, sensing.gyro, sensing.accelerometer
    imu = sensing.model == "mocap_imu"
    return FilterParams(
        control_hz=control_hz,
        lag_steps=int(round(m.latency_s * control_hz)),
        translation_order=order,
        payload_psd=payload_psd,
        quadrotor_psd=quadrotor_psd,
        payload_angular_psd=est.payload_angular_acceleration_psd_rad2_s3,
        position_noise_m=m.position_noise_m,
        angle_noise_rad=math.radians(m.angle_noise_deg),
        gyro_noise_rad_s=g.noise_rad_s,
        gyro_every=control_hz // g.rate_hz,
        bias_walk_rad_s_sqrt_s=g.bias_walk_rad_s_sqrt_s,
        initial_bias_std_rad_s=g.initial_bias_std_rad_s,
        initial_position_std_m=est.initial_position_std_m,
        initial_velocity_std_mps=est.initial_velocity_std_mps,
        initial_acceleration_std_mps2=est.initial_acceleration_std_mps2,
        initial_attitude_std_rad=math.radians(est.initial_attitude_std_deg),
        initial_angular_velocity_std_rad_s=est.initial_angular_velocity_std_rad_s,
        imu=imu,
        gravity_mps2=gravity_mps2,
        accel_noise_density=a.noise_mps2**2 / g.rate_hz if imu else 0.0,
        accel_offset_psd=est.accelerometer_offset_psd_m2_s5 if imu else 0.0,
        initial_accel_offset_std_mps2=a.initial_bias_std_mps2 if imu else 0.0,
        quad_mass=tuple(float(v) for v in quad_mass),
        rest_thrust=tuple(float(v) for v in rest_thrust),
        tension_tau_s=est.tension_filter_s,
    )


def build_estimator(est: EstimationConfig, sensing: SensingConfig, layout: Layout, control_hz: int,
                    rho: np.ndarray, initial_state: np.ndarray, gravity_mps2: float = STANDARD_GRAVITY,
                    quad_mass: Sequence[float] | np.ndarray = (), rest_thrust: Sequence[float] | np.ndarray = ()
                    ) -> IdealEstimator | KinematicFilter | None:
    """None when there are no sensors (sensing.model: ideal): the controller reads the truth.

    rho: (n, 3) attachment points in the payload frame (the controller's model); initial_state: the
    state row the run starts from (the rest equilibrium, known to the controller), where the filter
    starts with the configured initial uncertainty; quad_mass and rest_thrust (n,) the quadrotors'
    masses and the thrusts at rest, for the tension observer."""
    if sensing.model == "ideal":
        return None
    if est.model == "ideal":
        return IdealEstimator()
    return KinematicFilter(layout, rho, initial_state,
                           filter_params(est, sensing, control_hz, gravity_mps2, quad_mass, rest_thrust))


__all__ = ["FilterParams", "IdealEstimator", "KinematicFilter", "build_estimator", "filter_params"]
