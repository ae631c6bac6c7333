"""Bad scenarios through the real CLI: exit code 2, one line on stderr naming the field, no traceback.

Each case writes a YAML file into tmp_path and runs `python -m sandbox.cli run FILE --duration 0.1
--out DIR` in a subprocess from the repository root, exactly as a user would.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from sandbox.config.load import load_scenario
from sandbox.disturbances import build_disturbances
from tests.support.paths import REPO, SCENARIOS

SHIPPED = sorted(SCENARIOS.glob("*.yaml"))

TRAJECTORY_TYPES = ["hover", "min_jerk", "circle", "lissajous"]
TERM_TYPES = ["constant", "sine", "noise", "expression"]
EXPRESSION_NAMES = ["t", "pi", "e", "sin", "cos", "exp", "sqrt", "clip"]  # a sample of the whitelist
TOP_LEVEL = ["name", "duration_s", "rates", "payload", "quadrotors", "cables", "plant", "controller",
             "trajectory", "disturbances", "divergence", "actuation", "aerodynamics", "wind", "sensing", "estimation", "log"]
CIRCLE = "trajectory: {type: circle, center_m: [0, 0, 1], radius_m: 1, period_s: 10"


@dataclass(frozen=True)
class Case:
    id: str
    yaml: str
    field: str  # the line must start with "error: <field>: "
    contains: tuple[str, ...] = ()  # e.g. the allowed names or values
    args: tuple[str, ...] = field(default=())  # extra CLI arguments (they come last, so they win)


CASES = [
    # --- unknown keys: the message lists the allowed field names
    Case("unknown-key-top-level", "colour: red\n", "colour", ("unknown field", "allowed:", *TOP_LEVEL)),
    Case("unknown-key-nested", "cables: {lenght_m: 1.0}\n", "cables.lenght_m",
         ("unknown field", "allowed:", "length_m", "attachment_points_m", "attachment_radius_m", "rod_mass_kg")),
    Case("unknown-key-two-levels-deep", "controller: {payload: {kx: [1, 1, 1]}}\n", "controller.payload.kx",
         ("allowed:", "kp", "kd", "kR", "kOmega", "Q")),
    Case("unknown-key-in-trajectory", CIRCLE + ", radius: 2}\n", "trajectory.radius",
         ("allowed:", "type", "center_m", "radius_m", "period_s", "ramp_s", "attitude")),
    Case("unknown-key-in-disturbance-term",
         "disturbances: {payload_force: [[{type: sine, amplitude: 1, freq: 2}], 0, 0]}\n",
         "disturbances.payload_force[0][0].freq", ("allowed:", "amplitude", "frequency_hz", "phase_rad", "window")),
    Case("unknown-key-via-set", "{}\n", "payload.mass", ("allowed:", "mass_kg", "inertia_kgm2"),
         ("--set", "payload.mass=3")),
    # --- wrong types
    Case("wrong-type-string-for-float", "payload: {mass_kg: heavy}\n", "payload.mass_kg",
         ("expected float, got str",)),
    Case("wrong-type-scalar-for-section", "rates: 1000\n", "rates", ("expected object, got int",)),
    Case("wrong-type-float-for-int-rate", "rates: {physics_hz: 1000.5}\n", "rates.physics_hz",
         ("expected int, got float",)),
    Case("wrong-type-mapping-for-disturbance-axis", "disturbances: {payload_force: [{a: 1}, 0, 0]}\n",
         "disturbances.payload_force[0]", ("expected float | str | array, got object",)),
    Case("top-level-not-a-mapping", "- 1\n- 2\n", "scenario", ("must be a mapping",)),
    # --- numbers out of range
    Case("negative-mass", "payload: {mass_kg: -1.0}\n", "payload.mass_kg", ("> 0", "got -1.0")),
    Case("nan-mass", "payload: {mass_kg: .nan}\n", "payload.mass_kg", ("> 0", "got nan")),
    Case("zero-duration-on-command-line", "{}\n", "duration_s", ("> 0", "got 0.0"), ("--duration", "0")),
    Case("zero-min-jerk-duration",
         "trajectory: {type: min_jerk, start_m: [0, 0, 1], goal_m: [1, 0, 1], duration_s: 0}\n",
         "trajectory.duration_s", ("> 0", "got 0")),
    Case("negative-circle-radius", CIRCLE.replace("radius_m: 1", "radius_m: -0.5") + "}\n", "trajectory.radius_m",
         ("> 0", "got -0.5")),
    Case("one-quadrotor", "quadrotors: {count: 1}\n", "quadrotors.count", (">= 2", "got 1")),
    Case("tilt-bound-above-180", "divergence: {max_tilt_deg: 200}\n", "divergence.max_tilt_deg",
         ("<= 180", "got 200")),
    Case("cable-angle-80-deg", "controller: {allocation: {cable_angle_deg: 80}}\n",
         "controller.allocation.cable_angle_deg", ("< 80", "got 80")),
    # --- values restricted to a set: the message lists them
    Case("controller-name-foo", "controller: {name: foo}\n", "controller.name", ("'foo'", "allowed:", "'baseline'")),
    Case("controller-name-foo-on-command-line", "{}\n", "controller.name", ("allowed:", "'baseline'"),
         ("--controller", "foo")),
    Case("plant-solver-bar", "plant: {solver: bar}\n", "plant.solver", ("'bar'", "allowed:", "'dantzig'", "'pgs'")),
    Case("unknown-trajectory-type", "trajectory: {type: spiral, radius_m: 1}\n", "trajectory.type",
         ("unknown type 'spiral'", "allowed:", *TRAJECTORY_TYPES)),
    Case("missing-trajectory-type", "trajectory: {position_m: [0, 0, 1]}\n", "trajectory.type",
         ("required field is missing", "allowed:", *TRAJECTORY_TYPES)),
    Case("unknown-disturbance-term-type", "disturbances: {payload_force: [[{type: pulse, value: 1}], 0, 0]}\n",
         "disturbances.payload_force[0][0].type", ("unknown type 'pulse'", "allowed:", *TERM_TYPES)),
    Case("missing-required-trajectory-field", "trajectory: {type: circle, center_m: [0, 0, 1], period_s: 10}\n",
         "trajectory.radius_m", ("required field is missing",)),
    # --- sizes that depend on each other
    Case("three-attachment-points-for-four-quadrotors",
         "quadrotors: {count: 4}\ncables: {attachment_points_m: [[0.5, 0, 0.1], [0, 0.5, 0.1], [-0.5, 0, 0.1]]}\n",
         "cables.attachment_points_m", ("needs 4 points", "got 3")),
    Case("collinear-attachment-points",
         "cables: {attachment_points_m: [[-0.5, 0, 0.1], [0, 0, 0.1], [0.5, 0, 0.1]]}\n",
         "cables.attachment_points_m", ("one line",)),
    Case("cable-length-list-wrong-size", "quadrotors: {count: 3}\ncables: {length_m: [1.0, 1.2]}\n",
         "cables.length_m", ("one value or 3 values", "got 2")),
    Case("max-tension-list-wrong-size", "cables: {max_tension_N: [50, 50]}\n", "cables.max_tension_N",
         ("one value or 3 values", "got 2")),
    Case("cable-model-rope", "cables: {model: rope}\n", "cables.model", ("'rope'", "allowed:", "'rod'", "'slack'")),
    Case("slack-cables-on-the-analytic-plant", "plant: {type: analytic}\ncables: {model: slack}\n", "cables.model",
         ("needs plant.type 'pybullet'", "allowed here: 'rod'")),
    Case("breaking-cables-on-the-analytic-plant", "plant: {type: analytic}\ncables: {max_tension_N: 40}\n",
         "cables.max_tension_N", ("need plant.type 'pybullet'", "allowed here: null")),
    Case("integrator-euler", "plant: {type: analytic, integrator: euler}\n", "plant.integrator",
         ("'euler'", "allowed:", "'rk4'", "'ode3'")),
    Case("negative-cable-length-in-list", "cables: {length_m: [1.0, -1.0, 1.0]}\n", "cables.length_m[1]",
         ("> 0", "got -1.0")),
    Case("physics-rate-not-multiple-of-control-rate", "rates: {physics_hz: 1000, control_hz: 300}\n",
         "rates.physics_hz", ("integer multiple of rates.control_hz", "300", "got 1000")),
    Case("control-rate-via-set-not-dividing", "{}\n", "rates.physics_hz", ("integer multiple",),
         ("--set", "rates.control_hz=300")),
    # --- vectors of the wrong length
    Case("inertia-vector-of-two", "payload: {inertia_kgm2: [0.1, 0.1]}\n", "payload.inertia_kgm2",
         ("length 3, got 2",)),
    Case("hover-position-of-four", "trajectory: {type: hover, position_m: [0, 0, 1, 0]}\n", "trajectory.position_m",
         ("length 3, got 4",)),
    Case("disturbance-vector-of-two", "disturbances: {payload_force: [0, 0]}\n", "disturbances.payload_force",
         ("length 3, got 2",)),
    Case("attachment-point-of-two", "cables: {attachment_points_m: [[0.5, 0], [0, 0.5, 0.1], [-0.5, 0, 0.1]]}\n",
         "cables.attachment_points_m[0]", ("length 3, got 2",)),
    Case("gain-Q-of-two-blocks", "controller: {payload: {Q: [[1, 1], [1, 1]]}}\n", "controller.payload.Q",
         ("length 3, got 2",)),
    Case("disturbance-window-of-one", "disturbances: {payload_force: [[{type: constant, value: 1, window: [5]}], 0, 0]}\n",
         "disturbances.payload_force[0][0].window", ("length 2, got 1",)),
    # --- checks inside the structs (__post_init__)
    Case("zero-attitude-axis", "trajectory: {type: hover, attitude: {axis: [0, 0, 0]}}\n", "trajectory.attitude.axis",
         ("non-zero",)),
    Case("window-end-before-start",
         "disturbances: {payload_force: [[{type: constant, value: 1, window: [5, 1]}], 0, 0]}\n",
         "disturbances.payload_force[0][0].window", ("start_s must be less than end_s",)),
    Case("nan-constant-term", "disturbances: {payload_force: [[{type: constant, value: .nan}], 0, 0]}\n",
         "disturbances.payload_force[0][0].value", ("must be finite",)),
    # --- expressions: parsed by a whitelist grammar, never evaluated as Python
    Case("expression-import", "disturbances:\n  payload_force: [\"__import__('os').system('echo hi')\", 0, 0]\n",
         "disturbances.payload_force[0]", ("unexpected character '_'", *EXPRESSION_NAMES)),
    Case("expression-attribute", "disturbances: {payload_force: [0, t.__class__, 0]}\n",
         "disturbances.payload_force[1]", ("attribute access",)),
    Case("expression-unknown-name", "disturbances: {payload_force: [0, 0, os]}\n", "disturbances.payload_force[2]",
         ("unknown name 'os'", "allowed:", *EXPRESSION_NAMES)),
    Case("expression-term-unknown-name",
         "disturbances: {quadrotor_moment: [0, 0, [{type: expression, expr: 'os.system(1)'}]]}\n",
         "disturbances.quadrotor_moment[2][0].expr", ("unknown name 'os'",)),
    Case("expression-constant-division-by-zero", "disturbances: {payload_moment: ['1/0', 0, 0]}\n",
         "disturbances.payload_moment[0]", ("not finite",)),
    Case("expression-not-finite-at-t0", "disturbances: {quadrotor_force: ['log(t)', 0, 0]}\n",
         "disturbances.quadrotor_force[0]", ("not finite at t = 0",)),
    # --- actuation: every field of the section
    Case("actuation-model-motors", "actuation: {model: motors}\n", "actuation.model",
         ("'motors'", "allowed:", "'wrench'", "'rotors'")),
    Case("actuation-unknown-rotor-key", "actuation: {rotors: {tau_s: 0.04}}\n", "actuation.rotors.tau_s",
         ("unknown field", "allowed:", "k_f_Ns2", "time_constant_up_s", "time_constant_down_s", "desaturation")),
    Case("rotor-k-f-zero", "actuation: {rotors: {k_f_Ns2: 0}}\n", "actuation.rotors.k_f_Ns2", ("> 0", "got 0")),
    Case("rotor-k-m-inf", "actuation: {rotors: {k_m_Nms2: .inf}}\n", "actuation.rotors.k_m_Nms2", ("<= 1.0", "got inf")),
    Case("rotor-time-constant-up-negative", "actuation: {rotors: {time_constant_up_s: -0.01}}\n",
         "actuation.rotors.time_constant_up_s", ("> 0", "got -0.01")),
    Case("rotor-time-constant-down-nan", "actuation: {rotors: {time_constant_down_s: .nan}}\n",
         "actuation.rotors.time_constant_down_s", ("> 0", "got nan")),
    Case("rotor-speed-min-negative", "actuation: {rotors: {speed_min_radps: -5}}\n", "actuation.rotors.speed_min_radps",
         (">= 0", "got -5")),
    Case("rotor-speed-max-text", "actuation: {rotors: {speed_max_radps: fast}}\n", "actuation.rotors.speed_max_radps",
         ("expected float | null, got str",)),
    Case("rotor-speed-min-above-max", "actuation: {rotors: {speed_min_radps: 1400, speed_max_radps: 1300}}\n",
         "actuation.rotors.speed_min_radps", ("less than speed_max_radps (1300.0)", "got 1400")),
    Case("rotor-desaturation-yaw-first", "actuation: {rotors: {desaturation: yaw_first}}\n",
         "actuation.rotors.desaturation", ("'yaw_first'", "allowed:", "'tilt_first'", "'thrust_first'")),
    # --- aerodynamics: every field of the section
    Case("aerodynamics-enabled-text", "aerodynamics: {enabled: maybe}\n", "aerodynamics.enabled",
         ("expected bool, got str",)),
    Case("aerodynamics-unknown-key", "aerodynamics: {drag: 1}\n", "aerodynamics.drag",
         ("allowed:", "enabled", "air_density_kgpm3", "quadrotor", "payload", "rotor_drag", "downwash")),
    Case("air-density-zero", "aerodynamics: {air_density_kgpm3: 0}\n", "aerodynamics.air_density_kgpm3",
         ("> 0", "got 0")),
    Case("quadrotor-area-negative", "aerodynamics: {quadrotor: {area_m2: [0.01, -0.01, 0.02]}}\n",
         "aerodynamics.quadrotor.area_m2[1]", (">= 0", "got -0.01")),
    Case("quadrotor-drag-coefficient-of-two", "aerodynamics: {quadrotor: {drag_coefficient: [1, 1]}}\n",
         "aerodynamics.quadrotor.drag_coefficient", ("length 3, got 2",)),
    Case("payload-area-inf", "aerodynamics: {payload: {area_m2: [0.2, 0.2, .inf]}}\n",
         "aerodynamics.payload.area_m2[2]", ("<= 100.0", "got inf")),
    Case("payload-drag-coefficient-negative", "aerodynamics: {payload: {drag_coefficient: [1, -1, 1]}}\n",
         "aerodynamics.payload.drag_coefficient[1]", (">= 0", "got -1")),
    Case("rotor-drag-enabled-number", "aerodynamics: {rotor_drag: {enabled: 2}}\n", "aerodynamics.rotor_drag.enabled",
         ("expected bool, got int",)),
    Case("rotor-drag-k-d-negative", "aerodynamics: {rotor_drag: {k_d_kgprad: -0.0001}}\n",
         "aerodynamics.rotor_drag.k_d_kgprad", (">= 0", "got -0.0001")),
    Case("rotor-drag-k-z-too-large", "aerodynamics: {rotor_drag: {k_z_kgprad: 5}}\n",
         "aerodynamics.rotor_drag.k_z_kgprad", ("<= 1.0", "got 5")),
    Case("downwash-enabled-text", "aerodynamics: {downwash: {enabled: on_please}}\n", "aerodynamics.downwash.enabled",
         ("expected bool, got str",)),
    Case("downwash-rotor-radius-zero", "aerodynamics: {downwash: {rotor_radius_m: 0}}\n",
         "aerodynamics.downwash.rotor_radius_m", ("> 0", "got 0")),
    Case("downwash-decay-constant-negative", "aerodynamics: {downwash: {decay_constant: -5.8}}\n",
         "aerodynamics.downwash.decay_constant", ("> 0", "got -5.8")),
    Case("downwash-spreading-rate-above-one", "aerodynamics: {downwash: {spreading_rate: 2}}\n",
         "aerodynamics.downwash.spreading_rate", ("<= 1.0", "got 2")),
    # --- wind: every field of the section
    Case("wind-unknown-key", "aerodynamics: {enabled: true}\nwind: {speed: 3}\n", "wind.speed",
         ("allowed:", "mean_mps", "gusts", "turbulence")),
    Case("wind-without-aerodynamics", "wind: {mean_mps: [3, 0, 0]}\n", "wind",
         ("aerodynamics.enabled: true", "allowed with aerodynamics off")),
    Case("wind-mean-nan", "aerodynamics: {enabled: true}\nwind: {mean_mps: [.nan, 0, 0]}\n", "wind.mean_mps[0]",
         (">= -1000.0", "got nan")),
    Case("wind-mean-of-two", "aerodynamics: {enabled: true}\nwind: {mean_mps: [3, 0]}\n", "wind.mean_mps",
         ("length 3, got 2",)),
    Case("wind-gusts-not-a-list", "aerodynamics: {enabled: true}\nwind: {gusts: {start_s: 1}}\n", "wind.gusts",
         ("expected array, got object",)),
    Case("gust-missing-start", "aerodynamics: {enabled: true}\nwind: {gusts: [{duration_s: 1, velocity_mps: [1, 0, 0]}]}\n",
         "wind.gusts[0].start_s", ("required field is missing",)),
    Case("gust-negative-start", "aerodynamics: {enabled: true}\n"
         "wind: {gusts: [{start_s: -1, duration_s: 1, velocity_mps: [1, 0, 0]}]}\n", "wind.gusts[0].start_s",
         (">= 0", "got -1")),
    Case("gust-zero-duration", "aerodynamics: {enabled: true}\n"
         "wind: {gusts: [{start_s: 1, duration_s: 0, velocity_mps: [1, 0, 0]}]}\n", "wind.gusts[0].duration_s",
         ("> 0", "got 0")),
    Case("gust-velocity-inf", "aerodynamics: {enabled: true}\n"
         "wind: {gusts: [{start_s: 1, duration_s: 2, velocity_mps: [1, .inf, 0]}]}\n", "wind.gusts[0].velocity_mps[1]",
         ("<= 1000.0", "got inf")),
    Case("gust-shape-square", "aerodynamics: {enabled: true}\n"
         "wind: {gusts: [{start_s: 1, duration_s: 2, velocity_mps: [1, 0, 0], shape: square}]}\n",
         "wind.gusts[0].shape", ("'square'", "allowed:", "'one_minus_cosine'", "'rectangle'", "'triangle'")),
    Case("turbulence-intensity-strong", "aerodynamics: {enabled: true}\nwind: {turbulence: {intensity: strong}}\n",
         "wind.turbulence.intensity", ("'strong'", "allowed:", "'none'", "'light'", "'moderate'", "'severe'")),
    Case("turbulence-w20-negative", "aerodynamics: {enabled: true}\n"
         "wind: {mean_mps: [2, 0, 0], turbulence: {wind_speed_20ft_mps: -3}}\n", "wind.turbulence.wind_speed_20ft_mps",
         (">= 0", "got -3")),
    Case("turbulence-w20-and-intensity", "aerodynamics: {enabled: true}\n"
         "wind: {mean_mps: [2, 0, 0], turbulence: {intensity: light, wind_speed_20ft_mps: 3}}\n",
         "wind.turbulence.wind_speed_20ft_mps", ("give one of the two", "'light'")),
    Case("turbulence-altitude-above-low-altitude-model", "aerodynamics: {enabled: true}\n"
         "wind: {mean_mps: [2, 0, 0], turbulence: {intensity: light, altitude_m: 400}}\n", "wind.turbulence.altitude_m",
         ("< 304.8", "got 400")),
    Case("turbulence-advection-zero", "aerodynamics: {enabled: true}\n"
         "wind: {turbulence: {intensity: light, advection_speed_mps: 0}}\n", "wind.turbulence.advection_speed_mps",
         ("> 0", "got 0")),
    Case("turbulence-without-mean-or-advection", "aerodynamics: {enabled: true}\n"
         "wind: {mean_mps: [0, 0, 1], turbulence: {intensity: moderate}}\n", "wind.turbulence.advection_speed_mps",
         ("needed when wind.mean_mps has no horizontal part", "> 0 m/s")),
    Case("turbulence-seed-offset-float", "aerodynamics: {enabled: true}\n"
         "wind: {mean_mps: [2, 0, 0], turbulence: {intensity: light, seed_offset: 1.5}}\n",
         "wind.turbulence.seed_offset", ("expected int, got float",)),
    # --- sensing and estimation: every field
    Case("sensing-model-camera", "sensing: {model: camera}\n", "sensing.model",
         ("'camera'", "allowed:", "'ideal'", "'mocap_gyro'")),
    Case("sensing-unknown-key", "sensing: {imu: {}}\n", "sensing.imu", ("unknown field", "allowed:", "model", "mocap",
                                                                         "gyro")),
    Case("mocap-unknown-key", "sensing: {mocap: {noise_m: 0.001}}\n", "sensing.mocap.noise_m",
         ("allowed:", "rate_hz", "position_noise_m", "angle_noise_deg", "latency_s", "dropout_probability")),
    Case("mocap-rate-zero", "sensing: {mocap: {rate_hz: 0}}\n", "sensing.mocap.rate_hz", (">= 1", "got 0")),
    Case("mocap-rate-float", "sensing: {mocap: {rate_hz: 100.5}}\n", "sensing.mocap.rate_hz",
         ("expected int, got float",)),
    Case("mocap-rate-not-dividing-control-rate", "sensing: {model: mocap_gyro, mocap: {rate_hz: 300}}\n",
         "sensing.mocap.rate_hz", ("must divide rates.control_hz (500)", "allowed:", "100", "250", "got 300")),
    Case("mocap-negative-position-noise", "sensing: {mocap: {position_noise_m: -0.001}}\n",
         "sensing.mocap.position_noise_m", (">= 0", "got -0.001")),
    Case("mocap-angle-noise-too-large", "sensing: {mocap: {angle_noise_deg: 90}}\n", "sensing.mocap.angle_noise_deg",
         ("<= 45", "got 90")),
    Case("mocap-nan-latency", "sensing: {mocap: {latency_s: .nan}}\n", "sensing.mocap.latency_s", ("got nan",)),
    Case("mocap-latency-not-whole-steps", "sensing: {model: mocap_gyro, mocap: {latency_s: 0.003}}\n",
         "sensing.mocap.latency_s", ("whole number of control steps", "0.002 s", "got 0.003")),
    Case("mocap-dropout-one", "sensing: {mocap: {dropout_probability: 1}}\n", "sensing.mocap.dropout_probability",
         ("< 1", "got 1")),
    Case("gyro-unknown-key", "sensing: {gyro: {bias_rad_s: 0.01}}\n", "sensing.gyro.bias_rad_s",
         ("allowed:", "rate_hz", "noise_rad_s", "bias_walk_rad_s_sqrt_s", "initial_bias_std_rad_s")),
    Case("gyro-rate-above-control-rate", "sensing: {model: mocap_gyro, gyro: {rate_hz: 1000}}\n",
         "sensing.gyro.rate_hz", ("must divide rates.control_hz (500)", "got 1000")),
    Case("gyro-rate-negative", "sensing: {gyro: {rate_hz: -5}}\n", "sensing.gyro.rate_hz", (">= 1", "got -5")),
    Case("accelerometer-negative-noise", "sensing: {accelerometer: {noise_mps2: -0.1}}\n",
         "sensing.accelerometer.noise_mps2", (">= 0", "got -0.1")),
    Case("imu-filter-with-constant-velocity", "sensing: {model: mocap_imu}\nestimation: {model: filter, translation: "
         "{type: constant_velocity}}\n", "estimation.translation.type",
         ("mocap_imu", "allowed: 'constant_acceleration'", "got 'constant_velocity'")),
    Case("gyro-infinite-noise", "sensing: {gyro: {noise_rad_s: .inf}}\n", "sensing.gyro.noise_rad_s",
         ("<= 10", "got inf")),
    Case("gyro-string-bias-walk", "sensing: {gyro: {bias_walk_rad_s_sqrt_s: small}}\n",
         "sensing.gyro.bias_walk_rad_s_sqrt_s", ("expected float, got str",)),
    Case("gyro-negative-initial-bias", "sensing: {gyro: {initial_bias_std_rad_s: -1}}\n",
         "sensing.gyro.initial_bias_std_rad_s", (">= 0", "got -1")),
    Case("estimation-model-ukf", "estimation: {model: ukf}\n", "estimation.model",
         ("'ukf'", "allowed:", "'ideal'", "'filter'")),
    Case("estimation-filter-without-sensors", "estimation: {model: filter}\n", "estimation.model",
         ("needs sensors", "sensing.model 'mocap_gyro'", "allowed here: 'ideal'")),
    Case("estimation-unknown-key", "estimation: {gain: 2}\n", "estimation.gain",
         ("allowed:", "model", "translation", "payload_angular_acceleration_psd_rad2_s3", "initial_position_std_m")),
    Case("translation-unknown-type", "estimation: {translation: {type: spline}}\n", "estimation.translation.type",
         ("unknown type 'spline'", "allowed:", "constant_velocity", "constant_acceleration")),
    Case("translation-missing-type", "estimation: {translation: {payload_jerk_psd_m2_s5: 1}}\n",
         "estimation.translation.type", ("required field is missing", "allowed:", "constant_velocity")),
    Case("translation-field-of-the-other-model",
         "estimation: {translation: {type: constant_velocity, payload_jerk_psd_m2_s5: 1}}\n",
         "estimation.translation.payload_jerk_psd_m2_s5",
         ("unknown field", "allowed:", "payload_acceleration_psd_m2_s3", "quadrotor_acceleration_psd_m2_s3")),
    Case("cv-zero-payload-psd",
         "estimation: {translation: {type: constant_velocity, payload_acceleration_psd_m2_s3: 0}}\n",
         "estimation.translation.payload_acceleration_psd_m2_s3", ("> 0", "got 0")),
    Case("cv-negative-quadrotor-psd",
         "estimation: {translation: {type: constant_velocity, quadrotor_acceleration_psd_m2_s3: -1}}\n",
         "estimation.translation.quadrotor_acceleration_psd_m2_s3", ("> 0", "got -1")),
    Case("ca-infinite-payload-psd",
         "estimation: {translation: {type: constant_acceleration, payload_jerk_psd_m2_s5: .inf}}\n",
         "estimation.translation.payload_jerk_psd_m2_s5", ("<= 1000000", "got inf")),
    Case("ca-string-quadrotor-psd",
         "estimation: {translation: {type: constant_acceleration, quadrotor_jerk_psd_m2_s5: big}}\n",
         "estimation.translation.quadrotor_jerk_psd_m2_s5", ("expected float, got str",)),
    Case("angular-psd-zero", "estimation: {payload_angular_acceleration_psd_rad2_s3: 0}\n",
         "estimation.payload_angular_acceleration_psd_rad2_s3", ("> 0", "got 0")),
    Case("initial-position-std-zero", "estimation: {initial_position_std_m: 0}\n", "estimation.initial_position_std_m",
         ("> 0", "got 0")),
    Case("initial-velocity-std-nan", "estimation: {initial_velocity_std_mps: .nan}\n",
         "estimation.initial_velocity_std_mps", ("got nan",)),
    Case("initial-acceleration-std-negative", "estimation: {initial_acceleration_std_mps2: -2}\n",
         "estimation.initial_acceleration_std_mps2", ("> 0", "got -2")),
    Case("initial-attitude-std-above-180", "estimation: {initial_attitude_std_deg: 200}\n",
         "estimation.initial_attitude_std_deg", ("<= 180", "got 200")),
    Case("initial-angular-velocity-std-list", "estimation: {initial_angular_velocity_std_rad_s: [1, 2]}\n",
         "estimation.initial_angular_velocity_std_rad_s", ("expected float, got array",)),
    # --- the log section
    Case("log-rate-not-dividing", "log: {rate_hz: 7}\n", "log.rate_hz", ("must divide rates.control_hz (500)",
                                                                       "allowed:", "250", "got 7")),
    Case("log-rate-above-control", "log: {rate_hz: 1000}\n", "log.rate_hz", ("must divide", "got 1000")),
    Case("log-rate-zero", "log: {rate_hz: 0}\n", "log.rate_hz", ("> 0",)),
    Case("log-channel-unknown", "log: {channels: [x0, tenshun]}\n", "log.channels",
         ("unknown log channels ['tenshun']", "allowed:", "x0", "tension")),
    Case("log-channel-twice", "log: {channels: [x0, x0]}\n", "log.channels", ("names x0 twice",)),
    Case("log-channels-empty", "log: {channels: []}\n", "log.channels", ("length >= 1",)),
    Case("log-unknown-key", "log: {rate: 50}\n", "log.rate", ("unknown field", "allowed:", "rate_hz", "channels")),
    # --- the command line
    Case("set-without-equals", "{}\n", "--set", ("FIELD.PATH=VALUE",), ("--set", "payload.mass_kg")),
]


def run_cli(scenario: Path | str, out: Path, *extra: str) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "sandbox.cli", "run", str(scenario), "--duration", "0.1", "--out", str(out),
               *extra]
    return subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=120)


def single_error_line(result: subprocess.CompletedProcess) -> str:
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines[0]
    return lines[0]


def write(tmp_path: Path, text: str, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_scenario_gives_one_line_naming_the_field(case: Case, tmp_path: Path):
    result = run_cli(write(tmp_path, case.yaml), tmp_path / "out", *case.args)
    line = single_error_line(result)
    assert line.startswith(f"error: {case.field}: "), line
    for text in case.contains:
        assert text in line, f"{text!r} missing from: {line}"
    assert not (tmp_path / "out").exists(), "a refused scenario must not write a run"
    assert "hi" not in result.stdout.split()  # nothing echoed by an injected command


def test_yaml_syntax_error(tmp_path: Path):
    path = write(tmp_path, "payload: {mass_kg: 1.0\ncables: [1, 2\n")
    line = single_error_line(run_cli(path, tmp_path / "out"))
    assert line.startswith(f"error: {path}: not valid YAML (line "), line


def test_yaml_python_tag_is_refused_without_side_effects(tmp_path: Path):
    marker = tmp_path / "hacked.txt"
    path = write(tmp_path, f'name: !!python/object/apply:os.system ["echo hacked > {marker}"]\n')
    result = run_cli(path, tmp_path / "out")
    line = single_error_line(result)
    assert line.startswith(f"error: {path}: not valid YAML"), line
    assert "python/object/apply:os.system" in line, line
    assert not marker.exists(), "safe_load must not construct Python objects"
    assert "hacked" not in result.stdout


def test_deeply_nested_scenario_names_the_limit(tmp_path: Path):
    path = write(tmp_path, "payload: " + "{a: " * 5000 + "1" + "}" * 5000 + "\n")
    line = single_error_line(run_cli(path, tmp_path / "out"))
    assert line.startswith(f"error: {path}: not valid YAML (line 1, column "), line
    assert "nested deeper than 64 levels (the limit)" in line, line


def test_scientific_notation_in_a_file_and_in_set(tmp_path: Path):
    """YAML 1.2's `1e0` is a float in a scenario and in --set alike (YAML 1.1 reads it as text)."""
    path = write(tmp_path, "payload: {mass_kg: 1e0}\n")
    result = run_cli(path, tmp_path / "out", "--set", "payload.mass_kg=1.5E+0", "--set", "controller.integral.h_x0=2e0")
    assert result.returncode == 0, result.stderr
    with np.load(tmp_path / "out" / "log.npz") as log:
        assert np.all(log["payload_mass_true"] == 1.5)  # the plant carries the --set mass


def test_missing_scenario_file(tmp_path: Path):
    missing = tmp_path / "no_such_scenario.yaml"
    line = single_error_line(run_cli(missing, tmp_path / "out"))
    assert line == f"error: scenario: file not found: {missing}", line


def test_shipped_scenarios_exist():
    assert {p.stem for p in SHIPPED} >= {"hover", "circle", "figure8", "four_quads_uneven"}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenario_validates(path: Path):
    s = load_scenario(path)
    build_disturbances(s.disturbances, s.quadrotors.count, s.seed)  # expressions compile too
