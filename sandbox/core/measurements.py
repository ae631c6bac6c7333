"""What the sensors hand to the estimator at one control step: the types both stages share.

Sensing (`sandbox.sensing`) fills these; estimation (`sandbox.estimation`) reads them; neither
package imports the other. Arrays are numpy float64 in SI units and the frames of
`sandbox.core.conventions`. Bodies are numbered payload first: body 0 is the payload, body 1 + i is
quadrotor i.

The arrays belong to the sensors and are overwritten at a later step: read them (or copy them)
before the sensors' next `measure` call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class MocapSample:
    """The motion-capture sample delivered at this control step, if any.

    `fresh` is False when nothing arrives at this step (between samples, or before the first
    sample has come through the latency); the other fields are then stale and must not be used.
    A body whose marker set was not seen in this sample (a dropout) has `valid[b] = False`."""

    fresh: bool
    stamp: float  # capture time, s (the delivery time minus the latency)
    position: np.ndarray  # (n + 1, 3) world, m
    rotation: np.ndarray  # (n + 1, 3, 3) body -> world
    valid: np.ndarray  # (n + 1,) bool


@dataclass
class GyroSample:
    """The latest gyroscope reading of every quadrotor (held between samples); with an IMU on every
    body (sensing.model mocap_imu) the payload's reading is row 0 and quadrotor i's row 1 + i."""

    stamp: float  # time of the reading, s
    rate: np.ndarray  # (n, 3) or (n + 1, 3) body frame, rad/s: true body rate + bias + noise


@dataclass
class AccelSample:
    """The latest accelerometer reading of every body, payload first (held between readings)."""

    stamp: float  # time of the reading, s
    force: np.ndarray  # (n + 1, 3) specific force, body frame, m/s^2: R^T (a + g e3) + bias + noise


@dataclass
class Measurements:
    """Everything the sensors give at control step k (time t = k / control_hz)."""

    k: int
    t: float
    mocap: MocapSample
    gyro: GyroSample
    accel: AccelSample | None = None  # sensing.model mocap_imu only
