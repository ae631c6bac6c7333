"""An accelerometer on every body, payload first (sensing.model mocap_imu): bias, white noise, bias
random walk, read at the gyro's rate.

At every `every`-th control step k (period T = every / control_hz) each body's reading is

    b <- b + sigma_b sqrt(T) w,                     w ~ N(0, I_3)   (not before the first reading)
    f_meas = R^T (a + g e3) + b + sigma n,           n ~ N(0, I_3)   (body frame, m/s^2)

with a = (v(k) - v(k - every)) / T, the body's mean acceleration over the reading's period (what an
accelerometer's anti-aliasing filter hands on; at step 0 the bodies are at rest, a = 0), and b
starting at sigma_b0 N(0, I_3). The reading is held until the next one. Draws come from the sensor's
own Generator in a fixed order, so the values depend only on (seed, reading index), as the gyro's.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.layout import Layout
from sandbox.core.measurements import AccelSample
from sandbox.sensing.indices import body_indices
from sandbox.sensing.kernels import accel_reading
from sandbox.sensing.seeding import ACCELEROMETER_ID, sensor_rng

BLOCK = 1024  # readings of noise drawn at once


class Accelerometer:
    def __init__(self, layout: Layout, control_hz: int, rate_hz: int, noise_mps2: float,
                 bias_walk_mps2_sqrt_s: float, initial_bias_std_mps2: float, gravity_mps2: float, seed: int):
        if control_hz % rate_hz:
            raise ValueError(f"accelerometer rate {rate_hz} Hz must divide the control rate {control_hz} Hz")
        self._vel_idx = body_indices(layout, "v0", "v")
        self._rot_idx = body_indices(layout, "R0", "R")
        nb = self._vel_idx.shape[0]
        self.dt = 1.0 / control_hz
        self.every = control_hz // rate_hz
        self.period = self.every * self.dt
        self.gravity = float(gravity_mps2)
        self.sigma = float(noise_mps2)
        self.sigma_walk = float(bias_walk_mps2_sqrt_s) * math.sqrt(self.period)  # per reading
        self._rng = sensor_rng(seed, ACCELEROMETER_ID)
        self.bias = float(initial_bias_std_mps2) * self._rng.standard_normal((nb, 3))  # the truth, for tests
        self.noise_scale = 1.0
        self._j = BLOCK
        self._v_prev = np.zeros((nb, 3))
        self.sample = AccelSample(float("nan"), np.full((nb, 3), np.nan))

    def measure(self, k: int, truth: np.ndarray) -> AccelSample:
        if k == 0:  # at rest: the first reading sees no acceleration, only gravity
            self._v_prev[:] = truth[self._vel_idx]
        if k % self.every == 0:
            if self._j >= BLOCK:
                self._noise = self._rng.standard_normal((BLOCK, 2) + self.bias.shape)
                self._j = 0
            scale = self.noise_scale
            accel_reading(truth, self._vel_idx, self._rot_idx, self._v_prev, self.period, self.gravity, self.bias,
                          self._noise, self._j, scale * self.sigma, scale * self.sigma_walk, k > 0,
                          self.sample.force)
            self._j += 1
            self.sample.stamp = k * self.dt
        return self.sample
