"""Command delay (the `delay:` section): the actuators receive the command of exactly
`steps` control steps earlier, and the rest command before the first one arrives."""

import numpy as np
import pytest

from sandbox.api import simulate
from tests.support.paths import SCENARIOS


@pytest.mark.parametrize("steps", [1, 3, 10])
def test_k_steps_of_delay_shift_the_applied_commands_by_exactly_k(steps):
    # The controller fits its command into the actuator limits itself (attitude.saturation: vector),
    # so the ideal actuators apply it unchanged: what reaches the plant is the command, only later.
    # (With 10 steps the moments do reach their limit; attitude.saturate clips the round-off that
    # would leave a command one ulp above it, so the actuators' clip leaves the command as it is.)
    _, runner = simulate(SCENARIOS / "circle.yaml", duration=0.4, overrides={"delay.steps": steps})
    ch = runner.log.channels()
    sent, applied = ch["thrust_cmd"], ch["thrust"]
    assert np.all(applied[steps:] == sent[:-steps])  # bit for bit, k steps later
    np.testing.assert_array_equal(ch["moment"][steps:], ch["moment_cmd"][:-steps])
    rest = runner.a.plant.rest_thrust
    assert np.all(applied[:steps] == rest) and np.all(ch["moment"][:steps] == 0.0)  # before any command
    assert np.any(sent[:-steps] != rest)  # the commands moved, so the shift is seen, not assumed


def test_no_delay_applies_the_command_of_the_same_step():
    _, runner = simulate(SCENARIOS / "circle.yaml", duration=0.2)
    ch = runner.log.channels()
    np.testing.assert_array_equal(ch["thrust"], ch["thrust_cmd"])
