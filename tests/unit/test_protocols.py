"""Every shipped stage meets its protocol (sandbox/core/protocols.py), and a stage that breaks its
protocol is caught: a missing method, a renamed parameter, a required parameter the runner does not
pass, a missing attribute."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sandbox.api import make_runner
from sandbox.control.open_loop import ScheduledCommand
from sandbox.core.protocols import STAGES, Controller, Estimator, Plant, conformance
from sandbox.envs.stages import ActionCommand, SpeedDrivenRotors
from sandbox.examples.team_pd import TeamPDController

HOVER = Path(__file__).resolve().parents[2] / "scenarios" / "hover.yaml"
REALISTIC = {"actuation.model": "rotors", "aerodynamics.enabled": True, "delay.steps": 2}
BUILDS = {
    "ideal": {},
    "realistic, gyro filter": {**REALISTIC, "sensing.model": "mocap_gyro", "estimation.model": "filter"},
    "realistic, IMU filter": {**REALISTIC, "sensing.model": "mocap_imu", "estimation.model": "filter"},
    "sensors, ideal estimator": {"sensing.model": "mocap_gyro", "estimation.model": "ideal"},
    "analytic plant": {"plant.type": "analytic"},
    "payload-only plant": {"plant.type": "payload_only"},
    "slack cables": {"cables.model": "slack"},
    "adaptive-neuro": {"controller.name": "adaptive_neuro"},
    "team_pd": {"controller.name": "team_pd"},
    "indi, rotor telemetry": {**REALISTIC, "controller.attitude.law": "indi", "sensing.rotor_speeds.enabled": True},
    "circle": {"trajectory": {"type": "circle", "center_m": [0, 0, 1.5], "radius_m": 1.0, "period_s": 10}},
}


@pytest.fixture(scope="module")
def assemblies():
    runners = {label: make_runner(HOVER, duration=0.1, overrides=over) for label, over in BUILDS.items()}
    yield {label: r.a for label, r in runners.items()}
    for r in runners.values():
        r.close()


@pytest.mark.parametrize("label", BUILDS)
def test_every_stage_of_every_build_meets_its_protocol(assemblies, label):
    a = assemblies[label]
    seen = 0
    for name, protocol in STAGES.items():
        stage = getattr(a, name)
        if stage is None:
            continue
        assert conformance(stage, protocol) == [], (label, name)
        assert isinstance(stage, protocol), (label, name)
        seen += 1
    assert seen >= 5  # plant, controller, actuator, disturbances, trajectory at least


def test_the_kinds_each_build_covers(assemblies):
    """The builds above hold every shipped implementation of each stage."""
    kinds = {name: {type(getattr(a, name)).__name__ for a in assemblies.values() if getattr(a, name) is not None}
             for name in STAGES}
    assert kinds["plant"] == {"PyBulletPlant", "AnalyticPlant", "PayloadOnlyPlant"}
    assert kinds["estimator"] == {"IdealEstimator", "KinematicFilter"}
    assert kinds["actuator"] == {"WrenchActuator", "RotorActuator"}
    assert kinds["controller"] == {"GeometricController", "AdaptiveNeuroController", "TeamPDController"}
    assert {"Sensors", "CommandDelay", "Aerodynamics", "DisturbanceSource", "Trajectory"} <= set().union(*kinds.values())
    assert kinds["rotor_telemetry"] == {"RotorSpeedSensor"}


def test_the_controllers_outside_the_scenarios_meet_the_controller_protocol(assemblies):
    rotors = assemblies["realistic, gyro filter"].actuator
    for stage, protocol in [(ScheduledCommand(np.ones((2, 3)), np.zeros((2, 3, 3)), 0.002), Controller),
                            (ActionCommand(3), Controller), (ActionCommand(3, speeds=True), Controller),
                            (SpeedDrivenRotors(rotors, np.zeros((3, 4))), STAGES["actuator"])]:
        assert conformance(stage, protocol) == [], type(stage).__name__
    assert TeamPDController.__name__ in {type(a.controller).__name__ for a in assemblies.values()}


class _Broken:
    """A controller to break one way at a time."""

    name = "broken"
    telemetry = np.zeros(4)
    telemetry_layout = None
    tunables = None

    def reset(self) -> None: ...

    def update(self, t, state, ref): ...


def test_a_stage_that_breaks_its_protocol_is_caught(assemblies):
    assert conformance(_Broken(), Controller) == []

    class NoReset(_Broken):
        reset = None

    class Renamed(_Broken):
        def update(self, t, x, ref): ...

    class NeedsMore(_Broken):
        def update(self, t, state, ref, extra): ...

    class Fewer(_Broken):
        def update(self, t, state): ...

    no_name = _Broken()
    del _Broken.name
    try:
        assert any("no 'name'" in p for p in conformance(no_name, Controller))
    finally:
        _Broken.name = "broken"
    assert any("reset is not callable" in p for p in conformance(NoReset(), Controller))
    assert any("does not take (t, state, ref)" in p for p in conformance(Renamed(), Controller))
    assert any("needs extra" in p for p in conformance(NeedsMore(), Controller))
    assert any("does not take" in p for p in conformance(Fewer(), Controller))

    class NoObserve:
        tunables = None

        def estimate(self, truth, measurements): ...

    assert any("no 'observe_command'" in p for p in conformance(NoObserve(), Estimator))
    plant = assemblies["ideal"].plant

    class OldApply(type(plant)):
        def apply(self, wrench): ...

    assert any("apply" in p for p in conformance(OldApply.__new__(OldApply), Plant))
