"""A rate gyroscope on every quadrotor (and on the payload with `on_payload`, as row 0): bias, white
noise, bias random walk.

At every `every`-th control step k (period T = every / control_hz) each quadrotor's reading is

    b <- b + sigma_b sqrt(T) w,             w ~ N(0, I_3)   (the bias walks; not before the first)
    omega_meas = Omega + b + sigma n,        n ~ N(0, I_3)   (body frame, rad/s)

with b starting at sigma_b0 N(0, I_3) (the turn-on bias); `bias` is the b of the latest reading.
The reading is held until the next one.
Draws come from the sensor's own Generator in a fixed order (the turn-on bias, then blocks of
(n, w) pairs), so the values depend only on (seed, reading index); `noise_scale` multiplies sigma
and sigma_b of the readings taken after it is set, not the turn-on bias already drawn.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.layout import Layout
from sandbox.core.measurements import GyroSample
from sandbox.sensing.indices import body_indices, field_indices
from sandbox.sensing.kernels import gyro_reading
from sandbox.sensing.seeding import GYRO_ID, sensor_rng

BLOCK = 1024  # readings of noise drawn at once


class Gyroscope:
    def __init__(self, layout: Layout, control_hz: int, rate_hz: int, noise_rad_s: float,
                 bias_walk_rad_s_sqrt_s: float, initial_bias_std_rad_s: float, seed: int,
                 on_payload: bool = False):
        if control_hz % rate_hz:
            raise ValueError(f"gyro rate {rate_hz} Hz must divide the control rate {control_hz} Hz")
        # with the payload's rates first, as the bodies of sandbox.core.measurements are ordered
        self._omega_idx = body_indices(layout, "Omega0", "Omega") if on_payload else field_indices(layout, "Omega")
        n = self._omega_idx.shape[0]
        self.dt = 1.0 / control_hz
        self.every = control_hz // rate_hz
        self.sigma = float(noise_rad_s)
        self.sigma_walk = float(bias_walk_rad_s_sqrt_s) * math.sqrt(self.every / control_hz)  # per reading
        self._rng = sensor_rng(seed, GYRO_ID)
        self.bias = float(initial_bias_std_rad_s) * self._rng.standard_normal((n, 3))  # the truth, for tests
        self.noise_scale = 1.0
        self._j = BLOCK
        self.sample = GyroSample(float("nan"), np.full((n, 3), np.nan))

    def measure(self, k: int, truth: np.ndarray) -> GyroSample:
        if k % self.every == 0:
            if self._j >= BLOCK:
                self._noise = self._rng.standard_normal((BLOCK, 2) + self.bias.shape)
                self._j = 0
            scale = self.noise_scale
            gyro_reading(truth, self._omega_idx, self.bias, self._noise, self._j, scale * self.sigma,
                         scale * self.sigma_walk, k > 0, self.sample.rate)
            self._j += 1
            self.sample.stamp = k * self.dt
        return self.sample
