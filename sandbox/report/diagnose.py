"""Why a run ended, in words: what crossed its limit, and what the log shows in the seconds before.

`explain` reads only the log's last seconds, the scenario and the live events, as every report does
(never the stages). It does not claim to know the cause: it lists what a researcher looks at first
when a run diverges (a growing error, commands at their limits, slack cables, the allocation at its
bounds, a model mass far from the plant's, live changes made shortly before), each with its share of
the window, so the reader can tell a saturation cascade from a model mismatch at a glance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

WINDOW_S = 2.0  # the seconds before the end that the causes are read from
SHARE = 0.05  # a limit reached in less than this share of the window is not worth a line
MISMATCH = 0.2  # a model mass this far (relative) from the plant's is named
RECENT_S = 5.0  # live changes made this long before the end are named
NOTABLE_DEG, NOTABLE_M = 1.0, 0.01  # smaller attitude and position errors are not worth a line


@dataclass(frozen=True)
class Explanation:
    headline: str  # one sentence: what happened and the limit it crossed
    causes: tuple[str, ...]  # what the window shows, most telling first

    def text(self) -> str:
        return self.headline + "".join(f"\n- {c}" for c in self.causes)


def headline(cause: tuple[str, float, int] | None, t: float, divergence, max_tension) -> str:
    """The sentence for the runner's `end_cause` (kind, value, index) at simulated time t."""
    if cause is None:
        return f"The run ended at t = {t:.2f} s."
    kind, value, index = cause
    at = f"at t = {t:.2f} s"
    if kind == "attitude":
        return (f"The payload tipped over {at}: it turned {value:.0f} deg from its reference attitude "
                f"(the limit, divergence.max_attitude_error_deg, is {divergence.max_attitude_error_deg:g} deg).")
    if kind == "position":
        return (f"The payload was carried away {at}: it was {value:.2f} m from its reference "
                f"(the limit, divergence.max_position_error_m, is {divergence.max_position_error_m:g} m).")
    if kind == "tilt":
        return (f"Quadrotor {index} tipped over {at}: it tilted {value:.0f} deg "
                f"(the limit, divergence.max_tilt_deg, is {divergence.max_tilt_deg:g} deg).")
    if kind == "non_finite":
        return f"The simulation blew up {at}: a state or a command became NaN or infinite."
    if kind == "cable":
        limit = max_tension[index] if isinstance(max_tension, (list, tuple)) else max_tension
        return f"Cable {index} broke {at}: it pulled {value:.1f} N, past its breaking tension of {limit:g} N."
    return f"The run stopped {at} ({kind})."


def explain(get: Callable[[str], np.ndarray | None], t: float, cause, scenario, events: list[dict]) -> Explanation:
    """get(name): the log channel's rows over the last WINDOW_S (None if not logged)."""
    causes: list[str] = []
    times = get("t")
    span = f"the last {times[-1] - times[0]:.1f} s" if times is not None and len(times) > 1 else "the run"
    e_x0, rot, rot_ref = get("e_x0"), get("R0"), get("R0_ref")
    if rot is not None and rot_ref is not None and len(rot) > 1:
        cos = np.clip((np.einsum("kji,kji->k", rot_ref, rot) - 1.0) / 2.0, -1.0, 1.0)
        angle = np.degrees(np.arccos(cos))
        if angle.max() >= NOTABLE_DEG:
            causes.append(f"the payload's attitude error went from {angle[0]:.1f} to {angle[-1]:.1f} deg over {span}")
    if e_x0 is not None and len(e_x0) > 1:
        err = np.linalg.norm(e_x0, axis=1)
        if err.max() >= NOTABLE_M:
            causes.append(f"the payload's position error went from {err[0]:.3f} to {err[-1]:.3f} m over {span}")
    _shares(causes, get("command_saturated"), "quadrotor {i}'s thrust or moment command was at its limit", span)
    taut = get("taut")
    _shares(causes, None if taut is None else 1.0 - taut, "cable {i} went slack", span)
    bounded = get("allocation_bounded")
    if bounded is not None and len(bounded) and np.mean(bounded > 0.5) >= SHARE:
        causes.append(f"the tension allocation was held at its bounds in {np.mean(bounded > 0.5):.0%} of {span}")
    causes.extend(_mass(get, scenario))
    for e in events:
        if e["kind"] not in ("speed", "pause") and t - e["t"] <= RECENT_S and e["step"] > 0:
            name = f" {e['name']}" if e["name"] else ""
            causes.append(f"{e['kind']}{name} was changed live to {e['value']:.4g}, {t - e['t']:.1f} s before the end")
    return Explanation(headline(cause, t, scenario.divergence, scenario.cables.max_tension_N), tuple(causes))


def _shares(causes: list[str], flags, what: str, span: str) -> None:
    """A line per column of flags (rows x n) set in at least SHARE of the rows."""
    if flags is None or not len(flags):
        return
    for i, share in enumerate(np.mean(np.asarray(flags) > 0.5, axis=0)):
        if share >= SHARE:
            causes.append(f"{what.format(i=i)} in {share:.0%} of {span}")


def _mass(get, scenario) -> list[str]:
    """The plant's payload mass against the controller's model of it (and its estimate, if any)."""
    true = get("payload_mass_true")
    plant = float(true[-1]) if true is not None and len(true) else scenario.payload.mass_kg
    model = scenario.controller.reference.payload_mass_kg
    lines = []
    if abs(model - plant) > MISMATCH * plant:
        lines.append(f"the payload weighs {plant:.2f} kg; the controller's model says {model:.2f} kg")
    estimate = get("m_bar")
    if estimate is not None and len(estimate):
        m = float(np.max(estimate[-1]))
        if abs(m - model) > 1e-9 and abs(m - plant) > MISMATCH * plant:  # an estimate that moved (not the model's)
            lines.append(f"the adaptive mass estimate was {m:.2f} kg at the end")
    return lines


def explain_run(runner) -> Explanation:
    """The explanation of an ended Runner, from its log's last WINDOW_S, its scenario and events."""
    log = runner.log
    rows = max(int(round(WINDOW_S * runner.scenario.rates.control_hz / log.every)), 2) if log is not None else 0

    def get(name: str):
        if log is None or name not in log:
            return None
        return log.channel(name, last=rows)

    return explain(get, runner.t, runner.end_cause, runner.scenario, runner.events)
