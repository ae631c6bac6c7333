"""Shared field types for the scenario schema."""

from __future__ import annotations

from typing import Annotated

import msgspec

Vec3 = tuple[float, float, float]
PositiveFloat = Annotated[float, msgspec.Meta(gt=0)]
NonNegativeFloat = Annotated[float, msgspec.Meta(ge=0)]
PositiveVec3 = tuple[PositiveFloat, PositiveFloat, PositiveFloat]
NonNegativeVec3 = tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat]


class Strict(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    """Base of every scenario section: unknown keys are errors, fields are named in YAML.

    Subclasses repeat frozen=True: msgspec inherits it, but a type checker (mypy's
    dataclass_transform) does not and would take the subclass for a mutable one.
    """
