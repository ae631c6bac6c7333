"""Open-loop helpers for the plant on its own."""

import numpy as np


def hold_rest_wrench(plant, seconds):
    """Open loop: hold the thrust that the rest state needs; the rest state must then stay put."""
    plant.hold(plant.rest_thrust, np.zeros((plant.n, 3)))
    plant.step(int(seconds / plant.dt))
    return plant.read_state()
