"""How a run ended and what it cost: the exit status every run reports, its figures and its timings."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field


class ExitStatus(str, enum.Enum):
    RUNNING = "running"
    COMPLETED = "completed"
    DIVERGED = "diverged"
    STOPPED = "stopped"  # a cable broke and cables.on_break is "stop"
    INTERACTIVE = "interactive"  # saved from the web app while it runs (not an end state)


@dataclass
class Timings:
    """Wall time per section of the loop, seconds."""

    physics: float = 0.0
    readout: float = 0.0
    controller: float = 0.0
    logging: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {"physics_s": self.physics, "readout_s": self.readout, "controller_s": self.controller,
                "logging_s": self.logging}


@dataclass
class RunResult:
    status: ExitStatus
    reason: str
    t_end: float
    steps: int
    wall_s: float
    metrics: dict
    timings: Timings = field(default_factory=Timings)

    @property
    def realtime_factor(self) -> float:
        return self.t_end / self.wall_s if self.wall_s > 0 else float("inf")
