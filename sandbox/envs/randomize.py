"""Episode randomisation: the `randomize:` ranges of a scenario drawn into field overrides.

Each field has a numpy stream of its own, a pure function of (episode seed, field): whether one
field is randomised never changes another's draws, and `sandbox run --seed S --set FIELD=VALUE ...`
with the returned overrides replays the episode (SeedSequence mixes the key itself, no salted hash).
"""

from __future__ import annotations

import numpy as np

from sandbox.run.assembly import cable_lengths
from sandbox.config.scenario import Scenario

RANDOMIZE = 0x52414E44  # "RAND": keeps these keys apart from the sensing and disturbance streams
FIELD_IDS = {"payload_mass_kg": 1, "payload_inertia_scale": 2, "cable_length_scale": 3, "disturbance_scale": 4,
             "motor_time_constant_scale": 5}


def _draw(seed: int, field: str, bounds, size=None):
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), RANDOMIZE, FIELD_IDS[field]]))
    return rng.uniform(bounds[0], bounds[1], size)


def draw_overrides(s: Scenario, seed: int) -> dict:
    """Dotted scenario fields -> drawn values (plain floats and lists, as YAML would give them)."""
    r = s.randomize
    out: dict = {}
    mass = s.payload.mass_kg
    if r.payload_mass_kg is not None:
        mass = float(_draw(seed, "payload_mass_kg", r.payload_mass_kg))
        out["payload.mass_kg"] = mass
    inertia_factor = mass / s.payload.mass_kg if r.inertia_follows_mass else 1.0
    if r.payload_inertia_scale is not None:
        inertia_factor *= float(_draw(seed, "payload_inertia_scale", r.payload_inertia_scale))
    if inertia_factor != 1.0:
        out["payload.inertia_kgm2"] = [float(j * inertia_factor) for j in s.payload.inertia_kgm2]
    if r.cable_length_scale is not None:
        factors = _draw(seed, "cable_length_scale", r.cable_length_scale, s.quadrotors.count)
        out["cables.length_m"] = [float(x) for x in cable_lengths(s) * factors]
    if r.disturbance_scale is not None:
        out["disturbances.scale"] = float(_draw(seed, "disturbance_scale", r.disturbance_scale))
    if r.motor_time_constant_scale is not None:
        factor = float(_draw(seed, "motor_time_constant_scale", r.motor_time_constant_scale))
        rotors = s.actuation.rotors
        out["actuation.rotors.time_constant_up_s"] = rotors.time_constant_up_s * factor
        out["actuation.rotors.time_constant_down_s"] = rotors.time_constant_down_s * factor
    return out
