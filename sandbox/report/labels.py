"""Readable axis labels for scenario fields and metrics: what a sweep figure puts on its axes.

`FIELDS` holds one (description, unit) per numeric scalar of the scenario schema, written from the
schema's docstrings and comments (sandbox/config/*.py) and the equations the fields enter
(docs/reference/equations.md). tests/integration/test_figure_style.py walks the schema and fails when a numeric field has
no entry here, so a new field cannot reach a sweep axis as a raw name.

Units are SI. A gain whose unit is fixed by its equation has that unit (kp in 1/s^2: Eq. 7 is
m (-kp e_x ...)). The adaptation and integral gains multiply E_x^T P B, whose unit depends on the
unit chosen for Q in the Lyapunov equation; they are labelled "SI, Eq. N" rather than given a
unit that would be wrong for another Q.
"""

from __future__ import annotations

FIELDS: dict[str, tuple[str, str]] = {
    "seed": ("random seed", "-"),
    "duration_s": ("simulated duration", "s"),
    "rates.physics_hz": ("physics rate", "Hz"),
    "rates.control_hz": ("control rate", "Hz"),
    "payload.mass_kg": ("true payload mass m0", "kg"),
    "quadrotors.count": ("number of quadrotors n", "-"),
    "cables.length_m": ("cable length l", "m"),
    "cables.attachment_radius_m": ("attachment-point radius", "m"),
    "cables.attachment_height_m": ("attachment-point height", "m"),
    "cables.rod_mass_kg": ("cable (rod) mass", "kg"),
    "cables.max_tension_N": ("cable breaking tension", "N"),
    "plant.solver_iterations": ("constraint-solver iterations", "-"),
    "plant.gravity_mps2": ("gravity g", "m/s^2"),
    "controller.reference.payload_mass_kg": ("model payload mass m0'", "kg"),
    "controller.payload.kR": ("payload attitude gain kR (Eq. 8)", "1/s^2"),
    "controller.payload.kOmega": ("payload rate gain kOmega (Eq. 8)", "1/s"),
    "controller.integral.h_x0": ("force integral gain h_x0", "SI, Eq. 15"),
    "controller.integral.h_R0": ("moment integral gain h_R0", "kg^2 m^4/s^2"),
    "controller.integral.h_xi": ("cable integral gain h_xi", "SI, Eq. 16"),
    "controller.integral.c_q": ("cable error weight c_q (Eq. 16)", "1/s"),
    "controller.allocation.cable_angle_deg": ("cable hover angle from vertical", "deg"),
    "controller.cable.kq": ("cable direction gain kq", "1/s^2"),
    "controller.cable.kw": ("cable rate gain kw", "1/s"),
    "controller.attitude.yaw_deg": ("quadrotor yaw set-point", "deg"),
    "controller.networks.neurons": ("RBF neurons per network", "-"),
    "controller.adaptation.eta_m": ("mass adaptation gain eta_m (Eq. 9)", "SI, Eq. 9"),
    "controller.adaptation.eta_J": ("inertia adaptation gain eta_J (Eq. 10)", "SI, Eq. 10"),
    "controller.adaptation.s_m": ("mass decay above the bound s_m (Eq. 9)", "SI, Eq. 9"),
    "controller.adaptation.s_J": ("inertia decay above the bound s_J (Eq. 10)", "SI, Eq. 10"),
    "controller.adaptation.m_max": ("mass estimate bound m_max", "kg"),
    "controller.adaptation.m_min": ("mass estimate floor m_min", "kg"),
    "controller.adaptation.sigma_m": ("mass estimate leakage sigma_m", "1/s"),
    "controller.adaptation.sigma_J": ("inertia estimate leakage sigma_J", "1/s"),
    "controller.allocation.min_tension_fraction": ("lowest commanded pull, share of m0' g / n", "-"),
    "controller.allocation.max_tension_N": ("highest commanded cable pull", "N"),
    "controller.allocation.max_cable_angle_deg": ("cone of commanded cable directions, half-angle", "deg"),
    "controller.cable.max_correction": ("cable correction saturation", "rad/s^2"),
    "controller.cable.max_direction_rate": ("fastest turn of the commanded cable direction", "rad/s"),
    "controller.allocation.vertical_weight": ("weight of the vertical force error when bounded", "-"),
    "controller.attitude.brake_fraction": ("braking share of the angular acceleration limit", "-"),
    "controller.attitude.max_axis_rate": ("fastest turn of the commanded thrust axis", "rad/s"),
    "controller.attitude.indi.filter_hz": ("incremental law's filter cut-off", "Hz"),
    "controller.attitude.indi.force_filter_hz": ("force observer's filter cut-off", "Hz"),
    "controller.networks.stiffness_fraction_x": ("centre rule: translational stiffness share", "-"),
    "controller.networks.stiffness_fraction_R": ("centre rule: rotational stiffness share", "-"),
    "controller.adaptation.vertical_stiffness_fraction": ("vertical mass-rate rule: stiffness share", "-"),
    "controller.adaptation.dead_zone_acceleration_mps2": ("adaptation dead zone, unmodelled acceleration", "m/s^2"),
    "controller.adaptation.gate_tension_fraction": ("adaptation gate, tension threshold (of m0' g / n)", "-"),
    "controller.adaptation.gate_hold_s": ("adaptation gate, hold time", "s"),
    "controller.adaptation.dead_zone_angular_acceleration_radps2": ("adaptation dead zone, unmodelled angular acceleration", "rad/s^2"),
    "actuation.rotors.k_f_Ns2": ("rotor thrust coefficient k_f", "N s^2"),
    "actuation.rotors.k_m_Nms2": ("rotor drag-torque coefficient k_m", "N m s^2"),
    "actuation.rotors.time_constant_up_s": ("motor time constant, spin-up", "s"),
    "actuation.rotors.time_constant_down_s": ("motor time constant, spin-down", "s"),
    "actuation.rotors.speed_min_radps": ("rotor speed floor", "rad/s"),
    "actuation.rotors.speed_max_radps": ("rotor top speed", "rad/s"),
    "aerodynamics.air_density_kgpm3": ("air density", "kg/m^3"),
    "aerodynamics.rotor_drag.k_d_kgprad": ("rotor drag, in-plane k_d", "kg/rad"),
    "aerodynamics.rotor_drag.k_z_kgprad": ("rotor drag, axial k_z", "kg/rad"),
    "aerodynamics.downwash.rotor_radius_m": ("rotor radius (downwash)", "m"),
    "aerodynamics.downwash.decay_constant": ("downwash jet decay constant", "-"),
    "aerodynamics.downwash.spreading_rate": ("downwash jet spreading rate", "-"),
    "wind.turbulence.wind_speed_20ft_mps": ("Dryden wind speed at 20 ft, W20", "m/s"),
    "wind.turbulence.altitude_m": ("Dryden reference altitude", "m"),
    "wind.turbulence.advection_speed_mps": ("turbulence advection speed", "m/s"),
    "wind.turbulence.seed_offset": ("turbulence seed offset", "-"),
    "log.rate_hz": ("saved log rate", "Hz"),
    "sensing.mocap.rate_hz": ("motion-capture rate", "Hz"),
    "sensing.mocap.position_noise_m": ("motion-capture position noise (1 sigma)", "m"),
    "sensing.mocap.angle_noise_deg": ("motion-capture angle noise (1 sigma)", "deg"),
    "sensing.mocap.latency_s": ("motion-capture latency", "s"),
    "sensing.mocap.dropout_probability": ("motion-capture dropout probability", "-"),
    "sensing.gyro.rate_hz": ("gyroscope rate", "Hz"),
    "sensing.gyro.noise_rad_s": ("gyroscope noise (1 sigma)", "rad/s"),
    "sensing.rotor_speeds.rate_hz": ("rotor-speed telemetry rate", "Hz"),
    "sensing.rotor_speeds.noise_radps": ("rotor-speed telemetry noise (1 sigma)", "rad/s"),
    "sensing.gyro.bias_walk_rad_s_sqrt_s": ("gyroscope bias random walk", "rad/s/sqrt(s)"),
    "sensing.gyro.initial_bias_std_rad_s": ("gyroscope turn-on bias (1 sigma)", "rad/s"),
    "sensing.accelerometer.noise_mps2": ("accelerometer noise (1 sigma)", "m/s^2"),
    "sensing.accelerometer.bias_walk_mps2_sqrt_s": ("accelerometer bias random walk", "m/s^2/sqrt(s)"),
    "sensing.accelerometer.initial_bias_std_mps2": ("accelerometer turn-on bias (1 sigma)", "m/s^2"),
    "estimation.accelerometer_offset_psd_m2_s5": ("accelerometer offset random-walk PSD", "m^2/s^5"),
    "estimation.tension_filter_s": ("cable tension estimate, low-pass time constant", "s"),
    "estimation.initial_position_std_m": ("estimator initial position uncertainty", "m"),
    "estimation.initial_velocity_std_mps": ("estimator initial velocity uncertainty", "m/s"),
    "estimation.initial_acceleration_std_mps2": ("estimator initial acceleration uncertainty", "m/s^2"),
    "estimation.initial_attitude_std_deg": ("estimator initial attitude uncertainty", "deg"),
    "estimation.initial_angular_velocity_std_rad_s": ("estimator initial rate uncertainty", "rad/s"),
    "estimation.payload_angular_acceleration_psd_rad2_s3": ("payload angular-acceleration noise PSD", "rad^2/s^3"),
    "estimation.translation.payload_acceleration_psd_m2_s3": ("payload acceleration noise PSD", "m^2/s^3"),
    "estimation.translation.payload_jerk_psd_m2_s5": ("payload jerk noise PSD", "m^2/s^5"),
    "estimation.translation.quadrotor_acceleration_psd_m2_s3": ("quadrotor acceleration noise PSD", "m^2/s^3"),
    "estimation.translation.quadrotor_jerk_psd_m2_s5": ("quadrotor jerk noise PSD", "m^2/s^5"),
    "delay.steps": ("command delay", "control steps"),
    "disturbances.scale": ("disturbance scale", "-"),
    "trajectory.attitude.amplitude_deg": ("payload attitude swing amplitude", "deg"),
    "trajectory.attitude.period_s": ("payload attitude swing period", "s"),
    "trajectory.attitude.start_time_s": ("payload attitude swing start", "s"),
    "trajectory.attitude.ramp_s": ("payload attitude swing ramp", "s"),
    "trajectory.start_time_s": ("reference start time", "s"),
    "trajectory.duration_s": ("minimum-jerk move duration", "s"),
    "trajectory.radius_m": ("circle radius", "m"),
    "trajectory.period_s": ("reference period", "s"),
    "trajectory.ramp_s": ("reference speed ramp", "s"),
    "divergence.max_position_error_m": ("divergence bound, position error", "m"),
    "divergence.max_attitude_error_deg": ("divergence bound, attitude error", "deg"),
    "divergence.max_tilt_deg": ("divergence bound, quadrotor tilt", "deg"),
}

METRICS: dict[str, tuple[str, str]] = {
    "pos_rms_m": ("payload position error, RMS", "m"),
    "pos_max_m": ("payload position error, max", "m"),
    "att_rms_deg": ("payload attitude error, RMS", "deg"),
    "att_max_deg": ("payload attitude error, max", "deg"),
    "tension_min_N": ("lowest cable tension", "N"),
    "tension_max_N": ("highest cable tension", "N"),
    "thrust_max_N": ("highest applied thrust", "N"),
    "tilt_max_deg": ("largest quadrotor tilt from vertical", "deg"),
    "cable_stretch_max_mm": ("largest cable stretch", "mm"),
    "slack_time_s": ("time with a slack cable (cable-seconds)", "s"),
    "t_end": ("simulated time reached", "s"),
}

_SUFFIX_UNITS = (("_kgm2", "kg m^2"), ("_mps2", "m/s^2"), ("_Nm", "N m"), ("_kg", "kg"), ("_mm", "mm"),
                 ("_m", "m"), ("_s", "s"), ("_hz", "Hz"), ("_deg", "deg"), ("_N", "N"))


def describe(name: str, table: dict[str, tuple[str, str]] = FIELDS) -> tuple[str, str]:
    """(description, unit) of a field or metric; a name missing from the table gets its last part
    as description and the unit its suffix says (`_kg` -> kg), or '-'."""
    if name in table:
        return table[name]
    last = name.rsplit(".", 1)[-1]
    for suffix, unit in _SUFFIX_UNITS:
        if last.endswith(suffix):
            return last[: -len(suffix)].replace("_", " "), unit
    return last.replace("_", " "), "-"


def axis_label(name: str, table: dict[str, tuple[str, str]] = FIELDS) -> str:
    """'true payload mass m0 (kg)' over the field's own name, so both the meaning and the exact
    `--set` path show."""
    description, unit = describe(name, table)
    return f"{description} ({unit})" + (f"\n{name}" if table is FIELDS else "")


# --------------------------------------------------------------------------- live events, in words
_EVENT_TEXT = {
    "payload_mass": lambda name, v: f"m0 {v:.4g} kg",
    "tunable": lambda name, v: f"{name} {v:.4g}",
    "disturbance": lambda name, v: f"{name.replace('_', ' ')} x{v:.3g}",
    "pause": lambda name, v: "pause" if v else "resume",
    "speed": lambda name, v: f"speed {name}",
    "noise_scale": lambda name, v: f"noise x{v:.3g}",
    "wind_speed": lambda name, v: f"wind {v:.3g} m/s",
    "turbulence": lambda name, v: f"W20 {v:.3g} m/s",
    "motor_tau": lambda name, v: f"motor tau {v * 1e3:.3g} ms",
}


def event_label(event: dict) -> str:
    """A live event (Runner.apply_event's record) in a few words: "m0 7.5 kg", "h_x0 2", "pause"."""
    text = _EVENT_TEXT.get(event["kind"])
    return text(event["name"], event["value"]) if text else f"{event['kind']} {event['name']} {event['value']:.4g}"


def timed_events(events: list[dict]) -> list[tuple[float, str]]:
    """(t, label) of the events worth marking on a time axis, those at one step joined: every
    change made during the run; at step 0 only what is not the run's starting pace (settings kept
    from an earlier run are changes too)."""
    by_step: dict[int, tuple[float, list[str]]] = {}
    for e in events:
        starting_pace = e["kind"] == "speed" or (e["kind"] == "pause" and e["value"])
        if e["step"] == 0 and starting_pace:
            continue
        t, labels = by_step.setdefault(e["step"], (e["t"], []))
        labels.append(event_label(e))
    return [(t, ", ".join(labels)) for _, (t, labels) in sorted(by_step.items())]


# --------------------------------------------------------------------------- runs, in words
# Figures and videos name controllers and scenarios as people do; the code names stay in file
# and folder names (runs/<scenario>-<controller>/), where a script looks for them.
CONTROLLER_LABELS = {"baseline": "baseline (Lee 2018)", "adaptive_neuro": "adaptive-neuro",
                     "team_pd": "team PD (example)"}
SCENARIO_LABELS = {
    "paper_group_a": "group A", "paper_group_b": "group B", "paper_group_c": "group C",
    "paper_group_a_cable": "group A (cable plant)", "paper_group_b_cable": "group B (cable plant)",
    "paper_group_c_cable": "group C (cable plant)", "group_b_open_ended": "group B, open-ended",
    "realistic_hover": "hover, realistic stages", "realistic_figure8": "figure eight, realistic stages",
    "figure8": "figure eight", "four_quads_uneven": "four quadrotors, uneven",
}


def controller_label(name: str) -> str:
    """'adaptive-neuro' for adaptive_neuro; a controller of your own keeps its name."""
    return CONTROLLER_LABELS.get(name, name)


def scenario_label(name: str) -> str:
    """'group B (cable plant)' for paper_group_b_cable; another scenario's name with spaces."""
    return SCENARIO_LABELS.get(name, name.replace("_", " "))
