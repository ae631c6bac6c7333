"""Aerodynamics and wind sections of a scenario (models and sources: docs/reference/actuation-and-wind.md).

Both default to still air: `aerodynamics.enabled: false` and a wind of zero with no gusts and no
turbulence, so a scenario without these sections flies exactly as before.
"""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec

from sandbox.config.types import Strict

# Bounds reject .inf and NaN with the field's name; the upper ends are far beyond any use here.
Finite = Annotated[float, msgspec.Meta(ge=-1e3, le=1e3)]
FiniteVec3 = tuple[Finite, Finite, Finite]
Area = Annotated[float, msgspec.Meta(ge=0, le=100.0)]
DragCoefficient = Annotated[float, msgspec.Meta(ge=0, le=10.0)]
RotorDragCoefficient = Annotated[float, msgspec.Meta(ge=0, le=1.0)]
Seconds = Annotated[float, msgspec.Meta(ge=0, le=1e6)]
PositiveSeconds = Annotated[float, msgspec.Meta(gt=0, le=1e6)]
Speed = Annotated[float, msgspec.Meta(gt=0, le=1e3)]
Area3 = tuple[Area, Area, Area]
DragCoefficient3 = tuple[DragCoefficient, DragCoefficient, DragCoefficient]


class QuadrotorDrag(Strict, frozen=True):
    """Quadratic drag F = -1/2 rho |v_a| diag(C_D A) v_a in the body frame, v_a the body's velocity
    relative to the air; per body axis x, y, z. Defaults: RotorPy's Hummingbird parasitic drag
    c_D = (0.5e-2, 0.5e-2, 1e-2) N/(m/s)^2 written as C_D = 1 on A = 2 c_D / rho (rho = 1.225), so
    the force is RotorPy's at sea-level density."""

    area_m2: Area3 = (2 * 0.5e-2 / 1.225, 2 * 0.5e-2 / 1.225, 2 * 1e-2 / 1.225)
    drag_coefficient: DragCoefficient3 = (1.0, 1.0, 1.0)


class PayloadDrag(Strict, frozen=True):
    """The same law on the payload. Defaults: the faces of urdf/payload.urdf's 1.0 x 1.0 x 0.2 m box
    with a cube's C_D = 1.05 (Hoerner, Fluid-Dynamic Drag, 1965); a choice, the box is no cube."""

    area_m2: Area3 = (0.2, 0.2, 1.0)
    drag_coefficient: DragCoefficient3 = (1.05, 1.05, 1.05)


class RotorDrag(Strict, frozen=True):
    """RotorPy's rotor drag ("H force") at each hub: H_j = -w_j diag(k_d, k_d, k_z) v_j, with v_j
    the hub's air-relative velocity in the body frame. Defaults: RotorPy's Hummingbird."""

    enabled: bool = True
    k_d_kgprad: RotorDragCoefficient = 1.19e-4  # in-plane, N/(rad/s * m/s)
    k_z_kgprad: RotorDragCoefficient = 2.32e-4  # along the rotor axis (induced inflow)


class Downwash(Strict, frozen=True):
    """Each quadrotor's wake as a round turbulent jet along its -b3 axis (momentum theory at the
    source, then the self-similar jet of Pope, Turbulent Flows, 2000, Sec. 5.1). It adds to the air
    velocity at every other body in it."""

    enabled: bool = False
    rotor_radius_m: Annotated[float, msgspec.Meta(gt=0, le=2.0)] = 0.10  # Hummingbird (RotorPy)
    # Centre-line decay U_c = U_0 B d_0 / s past the potential core s = B d_0; Pope's B = 5.8.
    decay_constant: Annotated[float, msgspec.Meta(gt=0, le=100.0)] = 5.8
    # Half-velocity radius r_1/2 = S s; Pope's spreading rate S = 0.094.
    spreading_rate: Annotated[float, msgspec.Meta(gt=0, le=1.0)] = 0.094


class AerodynamicsConfig(Strict, frozen=True):
    enabled: bool = False
    air_density_kgpm3: Annotated[float, msgspec.Meta(gt=0, le=10.0)] = 1.225  # ISA sea level
    quadrotor: QuadrotorDrag = QuadrotorDrag()
    payload: PayloadDrag = PayloadDrag()
    rotor_drag: RotorDrag = RotorDrag()
    downwash: Downwash = Downwash()


class Gust(Strict, frozen=True):
    """A gust event: velocity_mps (world frame) times a shape s(tau), tau = (t - start_s) /
    duration_s in [0, 1), zero outside. The same at every point (it is not advected)."""

    start_s: Seconds
    duration_s: PositiveSeconds
    velocity_mps: FiniteVec3
    # one_minus_cosine: (1 - cos 2 pi tau) / 2, a smooth bump (the shape of MIL-F-8785C's discrete
    # gust, up and back down); rectangle: 1; triangle: 1 - |2 tau - 1|.
    shape: Literal["one_minus_cosine", "rectangle", "triangle"] = "one_minus_cosine"


class Turbulence(Strict, frozen=True):
    """Dryden turbulence of MIL-F-8785C (low-altitude model), frozen and advected by the mean wind
    (Taylor's hypothesis). `intensity` sets W20, the wind speed at 20 ft the standard's intensities
    are given by: light 15 kt, moderate 30 kt, severe 45 kt."""

    intensity: Literal["none", "light", "moderate", "severe"] = "none"
    # W20 in m/s, instead of `intensity` (give one of the two): sigma_w = 0.1 W20.
    wind_speed_20ft_mps: Annotated[float, msgspec.Meta(ge=0, le=100.0)] | None = None
    # Altitude of the standard's scales and intensities (one value for the whole field); the
    # low-altitude model holds below 1000 ft = 304.8 m.
    altitude_m: Annotated[float, msgspec.Meta(gt=0, lt=304.8)] = 2.0
    # Speed at which the frozen field moves past (along the mean wind's horizontal direction, or
    # +x without one). None: the horizontal mean wind speed, which must then be > 0.
    advection_speed_mps: Speed | None = None
    seed_offset: int = 0  # another realisation with the same run seed

    def __post_init__(self):
        if self.wind_speed_20ft_mps is not None and self.intensity != "none":
            raise ValueError(f"wind_speed_20ft_mps replaces intensity; give one of the two (intensity is "
                             f"'{self.intensity}')")

    @property
    def active(self) -> bool:
        return self.intensity != "none" or bool(self.wind_speed_20ft_mps)


class WindConfig(Strict, frozen=True):
    mean_mps: FiniteVec3 = (0.0, 0.0, 0.0)  # world frame (ENU)
    gusts: list[Gust] = []
    turbulence: Turbulence = Turbulence()
