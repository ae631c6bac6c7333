"""The live doors of the realistic stages (wind, turbulence, motor time constants) and the pacing
events, through `Runner.apply_event`: a change at step 0 must give the run of a scenario written
with that value from the start, a refused change must change nothing, and the pacing events
("speed", "pause") are recorded without touching the physics."""


import numpy as np
import pytest

from sandbox.api import make_runner
from tests.support.paths import REPO

HOVER = REPO / "scenarios" / "hover.yaml"
STEPS = 60  # 0.12 s at 500 Hz: enough for the motors and the wind to act on every channel
# Rotors, drag, a 3 m/s mean wind with light Dryden turbulence carried at an explicit 3 m/s (so that
# a changed mean does not change the advection speed of the scenario written with it), mocap + gyro.
REALISTIC = {"actuation.model": "rotors", "aerodynamics.enabled": True, "wind.mean_mps": [3.0, 0.0, 0.0],
             "wind.turbulence.intensity": "light", "wind.turbulence.advection_speed_mps": 3.0,
             "sensing.model": "mocap_gyro"}


def _run(overrides, events=()):
    r = make_runner(HOVER, duration=1.0, overrides=overrides)
    try:
        for kind, name, value in events:
            r.apply_event(kind, name, value)
        for _ in range(STEPS):
            assert r.step()
        return r, r.log.channels()
    finally:
        r.a.plant.close()


def _same(a: dict, b: dict, skip=()) -> None:
    assert a.keys() == b.keys()
    for name in a:
        if name not in skip:
            assert a[name].tobytes() == b[name].tobytes(), name


@pytest.mark.parametrize("event, written", [
    (("wind_speed", "mean", 5.0), {"wind.mean_mps": [5.0, 0.0, 0.0]}),
    (("motor_tau", "both", 0.04), {"actuation.rotors.time_constant_up_s": 0.04,
                                   "actuation.rotors.time_constant_down_s": 0.04}),
    (("motor_tau", "down", 0.02), {"actuation.rotors.time_constant_down_s": 0.02}),
])
def test_a_live_change_at_step_0_is_the_scenario_written_with_it(event, written):
    live_runner, live = _run(REALISTIC, [event])
    _, built = _run({**REALISTIC, **written})
    _same(live, built)
    assert live_runner.events == [{"step": 0, "t": 0.0, "kind": event[0], "name": event[1], "value": event[2]}]


def test_turbulence_w20_rescales_the_field_as_a_scenario_with_that_w20():
    """W20 only scales the Dryden amplitudes (the scales L depend on the altitude), so the wind
    equals the written scenario's up to the rounding of amplitude * (W20 / W20_built): exactly so
    in the first step, where the bodies stand at the same points; afterwards the flights part by
    what that rounding moves them, far below a micrometre in 0.12 s."""
    w20 = 15.0
    live_runner, live = _run(REALISTIC, [("turbulence", "w20", w20)])
    _, built = _run({**REALISTIC, "wind.turbulence.intensity": "none", "wind.turbulence.wind_speed_20ft_mps": w20})
    np.testing.assert_allclose(live["wind_velocity"][0], built["wind_velocity"][0], rtol=1e-13, atol=0)
    np.testing.assert_allclose(live["wind_velocity"], built["wind_velocity"], rtol=0, atol=1e-8)  # m/s
    np.testing.assert_allclose(live["x0"], built["x0"], rtol=0, atol=1e-9)  # m
    _, light = _run(REALISTIC)
    field = live_runner.a.aerodynamics.wind_field
    mean = np.array(REALISTIC["wind.mean_mps"])
    # The turbulent part at t = 0 scales by W20 / W20_light (same points, same lines).
    np.testing.assert_allclose(live["wind_velocity"][0] - mean, (light["wind_velocity"][0] - mean) * w20 / field.w20_built,
                               rtol=1e-12, atol=1e-12)


def test_refused_doors_name_the_section_and_change_nothing():
    ideal = make_runner(HOVER, duration=1.0)
    real = make_runner(HOVER, duration=1.0, overrides={**REALISTIC, "wind.turbulence.intensity": "none"})
    try:
        for runner, kind, name, value, words in [
            (ideal, "wind_speed", "mean", 2.0, "aerodynamics.enabled: false"),
            (ideal, "motor_tau", "both", 0.03, "actuation.model: wrench"),
            (real, "turbulence", "w20", 5.0, "wind.turbulence.intensity: none"),
            (real, "motor_tau", "sideways", 0.03, "allowed: up, down, both"),
            (real, "motor_tau", "up", 0.0, "(0, 10] s"),
            (real, "motor_tau", "up", "abc", "(0, 10] s"),
            (real, "wind_speed", "mean", -1.0, "[0, 1000] m/s"),
            (real, "noise_scale", "all", float("nan"), ">= 0"),
            (real, "gravity", "", 1.0, "allowed: payload_mass, tunable"),
        ]:
            with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
                runner.apply_event(kind, name, value)
        assert ideal.events == [] and real.events == []
        assert real.a.actuator.time_constant_up == 0.005 and real.a.aerodynamics.wind_field.mean_speed == 3.0
    finally:
        ideal.a.plant.close()
        real.a.plant.close()


def test_speed_and_pause_events_are_recorded_and_leave_the_physics_alone():
    runner, paced = _run({}, [("speed", "x4", 4.0), ("pause", "", 1.0), ("pause", "", 0.0), ("speed", "max", 0.0)])
    _, plain = _run({})
    _same(paced, plain)
    assert [e["kind"] for e in runner.events] == ["speed", "pause", "pause", "speed"]
