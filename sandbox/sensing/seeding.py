"""One numpy Generator per sensor, a pure function of (run seed, sensor id).

SeedSequence mixes the integers itself (no Python hash(), which is salted per process). The
constant SENSING keeps these keys apart from the disturbance noise keys of sandbox.disturbances,
(seed, seed_offset, channel, axis, quadrotor, term) zigzagged: SeedSequence pads a short key with
zeros, so a bare (seed, id) could give the same stream as a disturbance key ending in zeros: at
seed 0, (0, 2) equals (0, 2, 0, 0, 0, 0), a noise term with seed_offset 1 on the payload force's x
axis. A disturbance key can meet (seed, SENSING, id) only through a seed_offset near 7e8."""

from __future__ import annotations

import numpy as np

SENSING = 0x53454E53  # "SENS"
MOCAP_ID = 1
GYRO_ID = 2
ACCELEROMETER_ID = 3
ROTOR_SPEED_ID = 4


def sensor_rng(seed: int, sensor_id: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), SENSING, int(sensor_id)]))
