"""Live changes of a run, by event kind: which stage's tunable each one sets.

A live change is an event (kind, name, value) applied at a control-step boundary and recorded in
the log's metadata, so a saved run replays bit for bit. Each kind is a door into one stage's
`TunableSet` (sandbox/core/tunables.py): the stage checks the value and applies it. The kinds are
those of the saved logs (docs/reference/log-format.md), so old saves replay as they were made.
"""

from __future__ import annotations

from sandbox.core.tunables import TunableSet

# kind -> (stage, tunable): a fixed tunable name, a map from the event's name, or None when the
# event's name is the tunable's name.
DOORS: dict[str, tuple[str, str | dict[str, str] | None]] = {
    "payload_mass": ("plant", "payload_mass"),
    "tunable": ("controller", None),
    "disturbance": ("disturbances", None),
    "noise_scale": ("sensors", "noise_scale"),
    "wind_speed": ("aerodynamics", "wind_speed"),
    "turbulence": ("aerodynamics", "turbulence_w20"),
    "motor_tau": ("actuator", {"up": "motor_tau_up", "down": "motor_tau_down", "both": "motor_tau"}),
    "speed": ("pacing", "speed"),
    "pause": ("pacing", "pause"),
}

# Why a door is shut when the scenario has no such stage (the ideal stage is None).
ABSENT = {"sensors": "this scenario has no sensors (sensing.model: ideal)",
          "aerodynamics": "this scenario has no wind (aerodynamics.enabled: false)"}


def door(stages: dict[str, object], kind: str, name: str) -> tuple[TunableSet, str]:
    """The tunable set and the tunable's name that the event (kind, name) sets; ValueError (one
    line, with the allowed values) when there is none."""
    if kind not in DOORS:
        raise ValueError(f"unknown event kind '{kind}'; allowed: {', '.join(DOORS)}")
    stage_name, tunable = DOORS[kind]
    stage = stages.get(stage_name)
    if stage is None:
        raise ValueError(f"{kind}: {ABSENT.get(stage_name, f'this scenario has no {stage_name}')}")
    if isinstance(tunable, dict):
        if name not in tunable:
            raise ValueError(f"{kind}: unknown name '{name}'; allowed: {', '.join(tunable)}")
        tunable = tunable[name]
    tunables: TunableSet = getattr(stage, "tunables")
    key = name if tunable is None else tunable
    if key not in tunables:
        raise ValueError(f"{kind}: unknown name '{key}'; allowed: {', '.join(tunables.names()) or 'none'}")
    return tunables, key
