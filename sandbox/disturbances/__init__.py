"""External disturbances (the paper's Delta terms of Eq. 1) as pure, vectorised functions of time."""

from sandbox.disturbances.expression import compile_expression
from sandbox.disturbances.sources import ActiveChannels, Disturbance, DisturbanceSource, build_disturbances

__all__ = ["ActiveChannels", "Disturbance", "DisturbanceSource", "build_disturbances", "compile_expression"]
