"""Actuation section of a scenario: how the controller's (f, M) becomes a wrench on each quadrotor.

`wrench` (the default) is the ideal actuator the paper's groups use: thrust and moment appear exactly,
clipped to the URDF's `<sandbox_actuator>` limits. `rotors` drives four rotors through a mixer and
first-order motors (sandbox/actuation/, docs/reference/actuation-and-wind.md).

Rotor defaults are the AscTec Hummingbird of RotorPy (spencerfolk/rotorpy,
rotorpy/vehicles/hummingbird_params.py, which cites
https://digitalrepository.unm.edu/cgi/viewcontent.cgi?article=1189&context=ece_etds and
https://ieeexplore.ieee.org/stamp/stamp.jsp?arnumber=7991501): a 0.17 m arm like the URDF's 0.169 m.
"""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec

from sandbox.config.types import Strict

# Upper bounds reject .inf (and NaN, which fails every comparison) with the field's name.
Coefficient = Annotated[float, msgspec.Meta(gt=0, le=1.0)]
TimeConstant = Annotated[float, msgspec.Meta(gt=0, le=10.0)]
RotorSpeed = Annotated[float, msgspec.Meta(ge=0, le=1e5)]


class RotorConfig(Strict, frozen=True):
    """Rotor j gives thrust k_f w_j^2 along body z and a drag torque k_m w_j^2 against its spin.
    The motor follows its commanded speed with a first-order lag, `time_constant_up_s` when
    speeding up and `time_constant_down_s` when slowing down."""

    k_f_Ns2: Coefficient = 5.57e-6  # N/(rad/s)^2, Hummingbird k_eta (RotorPy)
    k_m_Nms2: Coefficient = 1.36e-7  # N m/(rad/s)^2, Hummingbird k_m (RotorPy)
    # RotorPy gives one tau_m = 0.005 s for the Hummingbird; it documents no spin-down value, so
    # both default to it. Set them apart for an ESC without active braking (slower spin-down).
    time_constant_up_s: TimeConstant = 0.005
    time_constant_down_s: TimeConstant = 0.005
    # None: the speed at which the rotors give the URDF's thrust_min_N / thrust_max_N, so the
    # vehicle keeps its thrust range in both actuation models. With the URDF's 40 N and the
    # Hummingbird's k_f that is 1339.9 rad/s, inside the Hummingbird's 1500 rad/s.
    speed_min_radps: RotorSpeed | None = None
    speed_max_radps: RotorSpeed | None = None
    # What the mixer gives up first when the rotors cannot make (f, M). Yaw always goes first.
    # `tilt_first`: roll/pitch are kept and the collective thrust moves to make room for them
    # (as PX4's mixer does); `thrust_first`: the collective thrust is kept and roll/pitch shrink.
    desaturation: Literal["tilt_first", "thrust_first"] = "tilt_first"

    def __post_init__(self):
        lo, hi = self.speed_min_radps, self.speed_max_radps
        if lo is not None and hi is not None and not lo < hi:
            raise ValueError(f"speed_min_radps must be less than speed_max_radps ({hi}), got {lo}")


class ActuationConfig(Strict, frozen=True):
    model: Literal["wrench", "rotors"] = "wrench"
    rotors: RotorConfig = RotorConfig()  # model `rotors` only
