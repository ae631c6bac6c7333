"""Scenario schema of external disturbances: the paper's Delta_x0, Delta_R0, Delta_xi, Delta_Ri (Eq. 1).

Each axis of a channel is a `TimeFunction`: a constant, an expression string (see
`sandbox.disturbances.expression`), or a list of terms that are summed. Converted from YAML dicts with
``msgspec.convert(data, DisturbanceConfig)``; compiled to a sampler by
`sandbox.disturbances.build_disturbances`.
"""

import math
from typing import Annotated, Union

import msgspec

NonNegative = Annotated[float, msgspec.Meta(ge=0)]
Positive = Annotated[float, msgspec.Meta(gt=0)]


class _Term(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True, tag_field="type"):
    # (start_s, end_s): the term is zero outside start_s <= t < end_s; end_s may be .inf.
    window: tuple[float, float] | None = None

    def __post_init__(self):
        # msgspec turns ValueError here into a ValidationError carrying the field path.
        for name in self.__struct_fields__:
            value = getattr(self, name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
        if self.window is not None and not self.window[0] < self.window[1]:
            raise ValueError(f"window start_s must be less than end_s, got {list(self.window)}")


class ConstantTerm(_Term, tag="constant", frozen=True):
    value: float


class SineTerm(_Term, tag="sine", frozen=True):
    """amplitude * sin(2 pi frequency_hz t + phase_rad) + offset."""

    amplitude: float
    frequency_hz: NonNegative
    phase_rad: float = 0.0
    offset: float = 0.0


class NoiseTerm(_Term, tag="noise", frozen=True):
    """Zero-mean band-limited noise with standard deviation `std`, reproducible from the run seed."""

    std: NonNegative
    bandwidth_hz: Positive = 2.0
    seed_offset: int = 0  # change it to get another realisation with the same run seed


class ExpressionTerm(_Term, tag="expression", frozen=True):
    expr: str


Term = Union[ConstantTerm, SineTerm, NoiseTerm, ExpressionTerm]
TimeFunction = Union[float, str, list[Term]]
Vector3Function = tuple[TimeFunction, TimeFunction, TimeFunction]


class DisturbanceConfig(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    # Multiplies every channel below (0 switches all of them off; sweeps and atlases vary it).
    scale: NonNegative = 1.0
    payload_force: Vector3Function | None = None  # world frame, N (Delta_x0)
    payload_moment: Vector3Function | None = None  # payload body frame, N m (Delta_R0)
    quadrotor_force: Vector3Function | None = None  # world frame, N, on every quadrotor (Delta_xi)
    quadrotor_moment: Vector3Function | None = None  # each quadrotor's body frame, N m (Delta_Ri)
