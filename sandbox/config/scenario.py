"""The scenario: everything one run needs, validated from YAML into typed, frozen structs.

docs/reference/scenarios.md documents every field. Sizes that depend on each other (one cable length and one
attachment point per quadrotor) and rates that must divide are checked in `validate_consistency`,
so every error names its field path.
"""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec
import numpy as np

from sandbox.config.actuation import ActuationConfig
from sandbox.config.aero import AerodynamicsConfig, WindConfig
from sandbox.config.controller import ControllerConfig
from sandbox.config.disturbance import DisturbanceConfig
from sandbox.config.estimation import ConstantAccelerationModel, EstimationConfig
from sandbox.config.randomize import RandomizeConfig
from sandbox.config.sensing import SensingConfig
from sandbox.config.trajectory import HoverConfig, TrajectoryConfig
from sandbox.config.types import NonNegativeFloat, PositiveFloat, PositiveVec3, Strict, Vec3
from sandbox.core.conventions import STANDARD_GRAVITY
from sandbox.core.errors import ConfigError


class Rates(Strict, frozen=True):
    physics_hz: Annotated[int, msgspec.Meta(ge=50, le=20000)] = 1000
    control_hz: Annotated[int, msgspec.Meta(ge=10, le=20000)] = 500


class PayloadConfig(Strict, frozen=True):
    """The plant's TRUE payload (the controller has its own reference model)."""

    urdf: str = "payload.urdf"
    mass_kg: PositiveFloat = 1.0
    inertia_kgm2: PositiveVec3 = (0.125, 0.125, 1.0 / 6.0)


class QuadrotorsConfig(Strict, frozen=True):
    # With 2, the cables meet the payload on one line: the allocation (least squares) cannot make a
    # moment about that line, so rotation about it is left to the payload's pendulum stability.
    count: Annotated[int, msgspec.Meta(ge=2, le=32)] = 3
    urdf: str = "quadrotor.urdf"


class CablesConfig(Strict, frozen=True):
    """Cable i joins the quadrotor i to the payload point rho_i (payload body frame).

    `length_m` is one value for all or one per quadrotor. Without `attachment_points_m` the points
    lie on a regular polygon of radius `attachment_radius_m` at height `attachment_height_m`."""

    length_m: PositiveFloat | list[PositiveFloat] = 1.0
    attachment_points_m: list[Vec3] | None = None
    attachment_radius_m: PositiveFloat = 0.5
    attachment_height_m: float = 0.1
    rod_mass_kg: Annotated[float, msgspec.Meta(gt=0, le=1)] = 0.01
    # `rod`: a rigid rod, taut or in compression (what Lee 2018 and the paper assume). `slack`: a
    # cable that can go slack but not stretch: two light links on a prismatic joint along the
    # cable, held at most at full length by the joint's velocity motor, which the plant switches
    # before every physics step (a Bullet joint limit let two or three cables run past it;
    # sandbox/plant/cables.py, docs/reference/plant.md). PyBullet plant only.
    model: Literal["rod", "slack"] = "rod"
    # Breaking tension per cable (one value for all, or one per cable); None: unbreakable.
    max_tension_N: PositiveFloat | list[PositiveFloat] | None = None
    # What a broken cable does to the run: `continue` logs the event and goes on, `stop` ends the
    # run with status "stopped".
    on_break: Literal["continue", "stop"] = "continue"


class PlantConfig(Strict, frozen=True):
    """`pybullet`: quadrotors, rod cables and payload. `payload_only`: the payload alone, driven
    directly by F_d and M_d (it isolates the first level; sandbox/plant/payload_only.py).
    `analytic`: Lee 2018's equations of motion on massless inextensible cables, integrated by the
    fixed-step `integrator` at physics_hz (sandbox/plant/analytic.py)."""

    type: Literal["pybullet", "payload_only", "analytic"] = "pybullet"
    integrator: Literal["rk4", "ode3"] = "rk4"
    solver: Literal["dantzig", "pgs"] = "dantzig"
    solver_iterations: Annotated[int, msgspec.Meta(ge=1, le=1000)] = 50
    gravity_mps2: NonNegativeFloat = STANDARD_GRAVITY


class DivergenceConfig(Strict, frozen=True):
    """A run stops as diverged on NaN, on a payload position or attitude error beyond its bound, or
    on a quadrotor tilted past the angle."""

    max_position_error_m: PositiveFloat = 2.0
    max_attitude_error_deg: Annotated[float, msgspec.Meta(gt=0, le=180)] = 90.0
    max_tilt_deg: Annotated[float, msgspec.Meta(gt=0, le=180)] = 90.0


class DelayConfig(Strict, frozen=True):
    """Commands reach the actuators `steps` control steps after the controller computed them."""

    steps: Annotated[int, msgspec.Meta(ge=0, le=500)] = 0


class LogConfig(Strict, frozen=True):
    """What `log.npz` keeps (docs/reference/log-format.md). The metrics in metrics.json always see every
    control step, whatever is kept here.

    rate_hz: keep every (control_hz / rate_hz)-th row (it must divide rates.control_hz), plus the
    run's last row; None keeps every control step. channels: the channel names to keep ("t" is
    always kept); None keeps them all."""

    rate_hz: PositiveFloat | None = None
    channels: Annotated[list[str], msgspec.Meta(min_length=1)] | None = None


class Scenario(Strict, frozen=True):
    name: str = "unnamed"
    description: str = ""
    seed: Annotated[int, msgspec.Meta(ge=0)] = 0
    duration_s: Annotated[float, msgspec.Meta(gt=0, le=3600)] = 10.0
    rates: Rates = Rates()
    payload: PayloadConfig = PayloadConfig()
    quadrotors: QuadrotorsConfig = QuadrotorsConfig()
    cables: CablesConfig = CablesConfig()
    plant: PlantConfig = PlantConfig()
    controller: ControllerConfig = ControllerConfig()
    trajectory: TrajectoryConfig = HoverConfig()
    disturbances: DisturbanceConfig = DisturbanceConfig()
    divergence: DivergenceConfig = DivergenceConfig()
    # Realistic stages (docs/reference/actuation-and-wind.md); the defaults are the ideal ones.
    actuation: ActuationConfig = ActuationConfig()
    aerodynamics: AerodynamicsConfig = AerodynamicsConfig()
    wind: WindConfig = WindConfig()
    # What the controller reads: the plant's truth (both ideal, the default) or an estimate.
    sensing: SensingConfig = SensingConfig()
    estimation: EstimationConfig = EstimationConfig()
    delay: DelayConfig = DelayConfig()
    log: LogConfig = LogConfig()
    # What each episode of a learning environment draws from its seed (sandbox/envs); `sandbox run`
    # ignores it and runs the values as written.
    randomize: RandomizeConfig = RandomizeConfig()


def validate_consistency(s: Scenario) -> None:
    n = s.quadrotors.count
    if s.rates.physics_hz % s.rates.control_hz != 0:
        raise ConfigError("rates.physics_hz", f"must be an integer multiple of rates.control_hz "
                          f"({s.rates.control_hz}); got {s.rates.physics_hz}")
    if isinstance(s.cables.length_m, list) and len(s.cables.length_m) != n:
        raise ConfigError("cables.length_m", f"needs one value or {n} values (quadrotors.count); "
                          f"got {len(s.cables.length_m)}")
    if isinstance(s.cables.max_tension_N, list) and len(s.cables.max_tension_N) != n:
        raise ConfigError("cables.max_tension_N", f"needs one value or {n} values (quadrotors.count); "
                          f"got {len(s.cables.max_tension_N)}")
    if s.plant.type != "pybullet" and s.cables.model != "rod":
        raise ConfigError("cables.model", f"'{s.cables.model}' needs plant.type 'pybullet'; plant.type "
                          f"'{s.plant.type}' models taut cables only (allowed here: 'rod')")
    if s.plant.type == "payload_only" and s.actuation.model != "wrench":
        raise ConfigError("actuation.model", f"'{s.actuation.model}' needs quadrotor bodies; plant.type "
                          "'payload_only' is driven by the payload wrench (allowed here: 'wrench')")
    if s.plant.type == "payload_only" and s.aerodynamics.enabled:
        raise ConfigError("aerodynamics.enabled", "plant.type 'payload_only' has no quadrotor bodies for the air to "
                          "act on (allowed here: false)")
    if s.plant.type != "pybullet" and s.cables.max_tension_N is not None:
        raise ConfigError("cables.max_tension_N", f"breaking cables need plant.type 'pybullet'; plant.type "
                          f"'{s.plant.type}' has unbreakable cables (allowed here: null)")
    wind = s.wind
    if not s.aerodynamics.enabled and (any(wind.mean_mps) or wind.gusts or wind.turbulence.active):
        raise ConfigError("wind", "acts on the bodies only through their drag; set aerodynamics.enabled: true "
                          "(allowed with aerodynamics off: no mean, no gusts, turbulence intensity 'none')")
    turbulence = s.wind.turbulence
    if turbulence.active and turbulence.advection_speed_mps is None and not any(s.wind.mean_mps[:2]):
        raise ConfigError("wind.turbulence.advection_speed_mps", "needed when wind.mean_mps has no horizontal "
                          "part: the frozen turbulence field moves past at this speed (a number > 0 m/s)")
    _validate_sensing(s)
    _validate_indi(s)
    _validate_randomize(s)
    _validate_log(s)
    points = s.cables.attachment_points_m
    if points is not None and len(points) != n:
        raise ConfigError("cables.attachment_points_m", f"needs {n} points (quadrotors.count); got {len(points)}")
    if points is not None and not np.isfinite(points).all():
        raise ConfigError("cables.attachment_points_m", "every coordinate must be a finite number")
    if points is not None and n >= 3 and not _spans_plane(points):
        raise ConfigError("cables.attachment_points_m", "the points lie on one line, so the cables cannot hold "
                          "the payload's attitude; place them off a common line")


def _validate_sensing(s: Scenario) -> None:
    """Sensor rates must divide the control rate and the latency be whole control steps: the runner
    samples the truth once per control step, so nothing in between exists to be measured. Checked
    only with sensors on, so that the defaults never refuse a scenario that does not use them."""
    hz = s.rates.control_hz
    _validate_rotor_speeds(s)
    if s.sensing.model == "ideal":
        if s.estimation.model != "ideal":
            raise ConfigError("estimation.model", f"'{s.estimation.model}' needs sensors (sensing.model "
                              "'mocap_gyro' or 'mocap_imu'); with sensing.model 'ideal' the controller reads the truth "
                              "(allowed here: 'ideal')")
        return
    for name, rate in (("mocap", s.sensing.mocap.rate_hz), ("gyro", s.sensing.gyro.rate_hz)):
        if hz % rate:
            divisors = [d for d in range(1, hz + 1) if hz % d == 0][-12:]
            raise ConfigError(f"sensing.{name}.rate_hz", f"must divide rates.control_hz ({hz}); allowed: "
                              f"{', '.join(map(str, divisors))}; got {rate}")
    steps = s.sensing.mocap.latency_s * hz
    if abs(steps - round(steps)) > 1e-9:
        raise ConfigError("sensing.mocap.latency_s", f"must be a whole number of control steps (a multiple of "
                          f"1/rates.control_hz = {1.0 / hz:g} s); got {s.sensing.mocap.latency_s}")
    imu_filter = s.sensing.model == "mocap_imu" and s.estimation.model == "filter"
    if imu_filter and not isinstance(s.estimation.translation, ConstantAccelerationModel):
        raise ConfigError("estimation.translation.type", "with an IMU (sensing.model 'mocap_imu') the filter's "
                          "third state is the accelerometer offset; allowed: 'constant_acceleration'; got "
                          "'constant_velocity'")


def _validate_indi(s: Scenario) -> None:
    att = s.controller.attitude
    nyquist = s.rates.control_hz / 2
    for name in ("filter_hz", "force_filter_hz"):
        value = getattr(att.indi, name)
        if att.law == "indi" and not value < nyquist:
            raise ConfigError(f"controller.attitude.indi.{name}", f"must be below half of rates.control_hz "
                              f"({nyquist:g} Hz); got {value:g}")


def _validate_rotor_speeds(s: Scenario) -> None:
    rotor = s.sensing.rotor_speeds
    if not rotor.enabled:
        return
    if s.actuation.model != "rotors":
        raise ConfigError("sensing.rotor_speeds.enabled", "needs actuation.model 'rotors' (the 'wrench' actuator "
                          "has no rotors to report); allowed here: false")
    hz = s.rates.control_hz
    if hz % rotor.rate_hz:
        divisors = [d for d in range(1, hz + 1) if hz % d == 0][-12:]
        raise ConfigError("sensing.rotor_speeds.rate_hz", f"must divide rates.control_hz ({hz}); allowed: "
                          f"{', '.join(map(str, divisors))}; got {rotor.rate_hz}")


def log_every(s: Scenario) -> int:
    """Control steps per logged row (1 without log.rate_hz)."""
    return 1 if s.log.rate_hz is None else int(round(s.rates.control_hz / s.log.rate_hz))


def _validate_log(s: Scenario) -> None:
    hz, rate = s.rates.control_hz, s.log.rate_hz
    if rate is not None and (rate > hz or abs(hz / rate - round(hz / rate)) > 1e-9):
        divisors = [d for d in range(1, hz + 1) if hz % d == 0][-12:]
        raise ConfigError("log.rate_hz", f"must divide rates.control_hz ({hz}); allowed: null (every step) or "
                          f"{', '.join(map(str, divisors))} (or any {hz}/k); got {rate:g}")
    channels = s.log.channels or []
    twice = sorted({c for c in channels if channels.count(c) > 1})
    if twice:
        raise ConfigError("log.channels", f"names {', '.join(twice)} twice; name each channel once")


def _validate_randomize(s: Scenario) -> None:
    """Ranges whose draws the rest of the schema would refuse are refused here, naming the range."""
    motor = s.randomize.motor_time_constant_scale
    if motor is None:
        return
    if s.actuation.model != "rotors":
        raise ConfigError("randomize.motor_time_constant_scale", "needs actuation.model 'rotors' (the 'wrench' "
                          "actuator has no motors); allowed here: null")
    rotors = s.actuation.rotors
    longest = max(rotors.time_constant_up_s, rotors.time_constant_down_s) * motor[1]
    if longest > 10.0:
        raise ConfigError("randomize.motor_time_constant_scale", f"the high end makes a time constant of "
                          f"{longest:g} s, past the 10 s allowed for actuation.rotors.time_constant_*_s; got {list(motor)}")


def _spans_plane(points: list) -> bool:
    """True unless every point lies on one line (the allocation matrix of Eq. 3 then has rank < 6)."""
    d = np.asarray(points[1:], dtype=float) - np.asarray(points[0], dtype=float)
    return bool(np.linalg.matrix_rank(d) >= 2)
