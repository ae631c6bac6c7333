"""Rotor-speed telemetry: each quadrotor's four rotor speeds as its ESCs report them
(`sensing.rotor_speeds`, docs/reference/indi.md).

At every `every`-th control step k each reading is w_meas = w + sigma n, n ~ N(0, I_4) (rad/s),
where w is the rotors' speed at that step (the actuator's state after the last physics step), and
is held until the next reading. The noise comes from the sensor's own Generator a block of readings
at a time, so the values depend only on (seed, reading index).
"""

from __future__ import annotations

import numpy as np

from sandbox.core.tunables import NO_TUNABLES
from sandbox.sensing.seeding import ROTOR_SPEED_ID, sensor_rng

BLOCK = 1024  # readings of noise drawn at once


class RotorSpeedSensor:
    tunables = NO_TUNABLES  # the telemetry's noise is fixed for a run (sensing.rotor_speeds)

    def __init__(self, n: int, control_hz: int, rate_hz: int, noise_radps: float, seed: int):
        if control_hz % rate_hz:
            raise ValueError(f"rotor-speed rate {rate_hz} Hz must divide the control rate {control_hz} Hz")
        self.every = control_hz // rate_hz
        self.sigma = float(noise_radps)
        self._rng = sensor_rng(seed, ROTOR_SPEED_ID)
        self._j = BLOCK
        self._noise = np.zeros((BLOCK, n, 4))
        self.reading = np.zeros((n, 4))

    def measure(self, k: int, speeds: np.ndarray) -> np.ndarray:
        """The reading held at control step k (the sensor's own buffer, overwritten later)."""
        if k % self.every == 0:
            if self._j >= BLOCK:
                self._noise = self._rng.standard_normal(self._noise.shape)
                self._j = 0
            np.multiply(self._noise[self._j], self.sigma, out=self.reading)
            self.reading += speeds
            self._j += 1
        return self.reading
