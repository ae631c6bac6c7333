"""Motion capture of every body's pose: rate, white noise, latency, dropouts.

Body 0 is the payload, body 1 + i quadrotor i (sandbox.core.measurements). At every `every`-th control
step k a sample is taken from the true state:

    p_meas = p + sigma_p n_p,          n_p ~ N(0, I_3)     (world frame)
    R_meas = R exp([sigma_th n_th]_x),  n_th ~ N(0, I_3)    (a rotation vector in the body frame)
    body b missing with probability p_drop, independently per body and sample

and is delivered `latency_steps` control steps later, stamped with its capture time k / control_hz.
The noise is drawn a block of samples at a time from the sensor's own Generator (standard normals
and uniforms always in the same order), so the values depend only on (seed, sample index), not on
the noise scale or the dropout probability; `noise_scale` multiplies both standard deviations for
the samples taken after it is set (the web app's slider).
"""

from __future__ import annotations

import numpy as np

from sandbox.core.conventions import expm_so3
from sandbox.core.layout import Layout
from sandbox.core.measurements import MocapSample
from sandbox.sensing.indices import body_indices
from sandbox.sensing.kernels import mocap_sample
from sandbox.sensing.seeding import MOCAP_ID, sensor_rng

BLOCK = 256  # samples of noise drawn at once: one Generator call per block instead of per sample


def pose_indices(layout: Layout) -> tuple[np.ndarray, np.ndarray]:
    """Indices into the flat state row of the (n + 1, 3) positions and (n + 1, 3, 3) rotations,
    payload first, so that one `take` gathers every body's pose."""
    return body_indices(layout, "x0", "x"), body_indices(layout, "R0", "R")


class MotionCapture:
    def __init__(self, layout: Layout, control_hz: int, rate_hz: int, position_noise_m: float,
                 angle_noise_rad: float, latency_steps: int, dropout_probability: float, seed: int):
        if control_hz % rate_hz:
            raise ValueError(f"mocap rate {rate_hz} Hz must divide the control rate {control_hz} Hz")
        self.dt = 1.0 / control_hz
        self.every = control_hz // rate_hz
        self.latency_steps = int(latency_steps)
        self.sigma_p = float(position_noise_m)
        self.sigma_th = float(angle_noise_rad)
        self.dropout = float(dropout_probability)
        self._pos_idx, self._rot_idx = pose_indices(layout)
        self.bodies = self._pos_idx.shape[0]
        self._rng = sensor_rng(seed, MOCAP_ID)
        self._noise_scale = 1.0
        self._j = BLOCK  # next sample within the block; BLOCK = draw a new block first
        # Samples in flight: the captures of steps k - latency .. k, at most latency // every + 1.
        slots = self.latency_steps // self.every + 1
        b = self.bodies
        self._slots = [MocapSample(True, 0.0, np.zeros((b, 3)), np.tile(np.eye(3), (b, 1, 1)), np.ones(b, bool))
                       for _ in range(slots)]
        self._nothing = MocapSample(False, float("nan"), np.full((b, 3), np.nan),
                                    np.full((b, 3, 3), np.nan), np.zeros(b, bool))

    @property
    def noise_scale(self) -> float:
        return self._noise_scale

    @noise_scale.setter
    def noise_scale(self, value: float) -> None:
        self._noise_scale = float(value)
        if self._j < BLOCK:
            self._scale_block()

    def _draw_block(self) -> None:
        b = self.bodies
        self._n_pos = self._rng.standard_normal((BLOCK, b, 3))
        self._n_th = self._rng.standard_normal((BLOCK, b, 3))
        self._u = self._rng.random((BLOCK, b))
        self._j = 0
        self._scale_block()

    def _scale_block(self) -> None:
        k = self._noise_scale
        self._d_pos = (k * self.sigma_p) * self._n_pos
        self._d_rot = expm_so3((k * self.sigma_th) * self._n_th)  # (BLOCK, b, 3, 3)

    def measure(self, k: int, truth: np.ndarray) -> MocapSample:
        """Capture at step k if it is a sampling step; return what is delivered at step k."""
        if k % self.every == 0:
            if self._j >= BLOCK:
                self._draw_block()
            j = self._j
            self._j += 1
            s = self._slots[(k // self.every) % len(self._slots)]
            s.stamp = k * self.dt
            mocap_sample(truth, self._pos_idx, self._rot_idx, self._d_pos, self._d_rot, self._u, j, self.dropout,
                         s.position, s.rotation, s.valid)
        c = k - self.latency_steps  # the capture step whose sample arrives now
        if c < 0 or c % self.every:
            return self._nothing
        return self._slots[(c // self.every) % len(self._slots)]
