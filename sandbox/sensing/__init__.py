"""Sensors: what the estimator gets to see of the plant's true state (the `sensing:` section).

`Sensors.measure(k, truth)` is called once per control step k with the true state row (numpy,
`sandbox.core.state.state_layout(n)`) and returns that step's `sandbox.core.measurements.Measurements`:
the motion-capture sample delivered at this step (if any), the gyros' latest readings and, with
`mocap_imu`, the accelerometers'. Models and equations: sandbox/sensing/mocap.py, gyro.py,
accel.py and docs/reference/sensing-and-estimation.md.
`sensing.model: ideal` builds no sensors (`build_sensors` returns None): the controller then reads
the truth and no estimator runs.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.config.sensing import SensingConfig
from sandbox.core.conventions import STANDARD_GRAVITY
from sandbox.core.layout import Layout
from sandbox.core.measurements import Measurements
from sandbox.core.tunables import Tunable, TunableSet
from sandbox.sensing.accel import Accelerometer
from sandbox.sensing.gyro import Gyroscope
from sandbox.sensing.mocap import MotionCapture


class Sensors:
    def __init__(self, mocap: MotionCapture, gyro: Gyroscope, control_hz: int, accel: Accelerometer | None = None):
        self.mocap = mocap
        self.gyro = gyro
        self.accel = accel
        self.dt = 1.0 / control_hz
        self.tunables = TunableSet([Tunable(
            "noise_scale", "sensor noise", "multiplies every sensor noise standard deviation (motion capture, "
            "gyros, accelerometers) from the next sample on", 0.0, math.inf, unit="x", slider=(0.0, 10.0),
            getter=lambda: self.noise_scale, setter=self._set_noise_scale)])

    @property
    def noise_scale(self) -> float:
        return self.mocap.noise_scale

    @noise_scale.setter
    def noise_scale(self, value: float) -> None:
        self._set_noise_scale(value)

    def _set_noise_scale(self, value: float) -> None:
        self.mocap.noise_scale = value
        self.gyro.noise_scale = value
        if self.accel is not None:
            self.accel.noise_scale = value

    def measure(self, k: int, truth: np.ndarray) -> Measurements:
        accel = None if self.accel is None else self.accel.measure(k, truth)
        return Measurements(k, k * self.dt, self.mocap.measure(k, truth), self.gyro.measure(k, truth), accel)


def latency_steps(latency_s: float, control_hz: int) -> int:
    """The latency as a whole number of control steps (validate_consistency checks it is one)."""
    return int(round(latency_s * control_hz))


def build_sensors(cfg: SensingConfig, layout: Layout, control_hz: int, seed: int,
                  gravity_mps2: float = STANDARD_GRAVITY) -> Sensors | None:
    if cfg.model == "ideal":
        return None
    m, g, a = cfg.mocap, cfg.gyro, cfg.accelerometer
    imu = cfg.model == "mocap_imu"
    mocap = MotionCapture(layout, control_hz, m.rate_hz, m.position_noise_m, math.radians(m.angle_noise_deg),
                          latency_steps(m.latency_s, control_hz), m.dropout_probability, seed)
    gyro = Gyroscope(layout, control_hz, g.rate_hz, g.noise_rad_s, g.bias_walk_rad_s_sqrt_s,
                     g.initial_bias_std_rad_s, seed, on_payload=imu)
    accel = None
    if imu:
        accel = Accelerometer(layout, control_hz, g.rate_hz, a.noise_mps2, a.bias_walk_mps2_sqrt_s,
                              a.initial_bias_std_mps2, gravity_mps2, seed)
    return Sensors(mocap, gyro, control_hz, accel)


__all__ = ["Sensors", "build_sensors", "latency_steps"]
