"""Cross-check of the PyBullet plant against the analytic plant (Lee 2018's equations of motion).

Two cases, both built from one scenario so that the plants share every parameter:

- open loop: from equilibrium, both plants are held the same wrench schedule for `open_loop_s`:
  each quadrotor's rest thrust with a +-10 % sinusoid (a different phase per quadrotor), small
  body moments, and the scenario's disturbances. The excitation is chosen to move and turn the
  payload by centimetres and degrees in a second, so a difference of millimetres means something;
  the report gives the payload's travel and turn next to the differences.
- closed loop: the scenario's controller runs the scenario on each plant (same seed, so the same
  disturbances), and the payload trajectories are compared step by step. Each plant is in its own
  loop: replaying one plant's commands open loop into the other would compare an unstable
  system's drift, not the plants.

The differences are between the payloads' centres of mass (m) and their attitudes (geodesic angle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.run.assembly import assemble
from sandbox.config.load import load_scenario
from sandbox.core.conventions import rotation_angle
from sandbox.control.open_loop import ScheduledCommand
from sandbox.run.runner import Runner

THRUST_SWING = 0.10  # fraction of the rest thrust
MOMENT_SWING_NM = (0.02, 0.02, 0.01)  # body-moment amplitude per axis
EXCITATION_HZ = 1.0


@dataclass
class Traces:
    t: np.ndarray
    x0: dict  # plant name -> (K, 3)
    R0: dict  # plant name -> (K, 3, 3)

    def differences(self) -> tuple[np.ndarray, np.ndarray]:
        pos = np.linalg.norm(self.x0["pybullet"] - self.x0["analytic"], axis=1)
        att = np.rad2deg(rotation_angle(self.R0["pybullet"], self.R0["analytic"]))
        return pos, att


def _scenario_for(scenario, plant_type: str, overrides: dict | None):
    merged = {**(overrides or {}), "plant.type": plant_type}
    return load_scenario(scenario, merged)


def open_loop(scenario, duration_s: float = 1.0, overrides: dict | None = None) -> tuple[dict, Traces]:
    """Both plants held the same scheduled wrench (the module docstring), each run by the Runner."""
    assemblies = {name: assemble(_scenario_for(scenario, name, overrides)) for name in ("pybullet", "analytic")}
    s = assemblies["pybullet"].scenario
    n, control_dt = s.quadrotors.count, 1.0 / s.rates.control_hz
    steps = int(round(duration_s * s.rates.control_hz))
    times = np.arange(steps + 1) * control_dt
    rest = np.array(assemblies["analytic"].plant.rest_thrust)  # both plants hold the same rest state
    phase = 2.0 * np.pi * np.arange(n) / n
    wt = 2.0 * np.pi * EXCITATION_HZ * times[:, None] + phase
    thrust = rest * (1.0 + THRUST_SWING * np.sin(wt))
    moment = np.asarray(MOMENT_SWING_NM) * np.stack([np.sin(wt), np.cos(wt), np.sin(2.0 * wt)], axis=2)
    x0, R0 = {}, {}
    for name, a in assemblies.items():
        a.controller = ScheduledCommand(thrust, moment, control_dt)
        runner = Runner(a, duration_s=(steps + 1) * control_dt)  # rows 0..steps: the last is the state at duration_s
        try:
            runner.run()
        finally:
            a.plant.close()
        assert runner.log is not None  # a Runner logs unless told not to
        ch = runner.log.channels()
        x0[name], R0[name] = ch["x0"], ch["R0"]
    k = min(len(v) for v in x0.values())
    traces = Traces(times[:k], {name: v[:k] for name, v in x0.items()}, {name: v[:k] for name, v in R0.items()})
    x0, R0 = traces.x0, traces.R0
    pos, att = traces.differences()
    travel = np.linalg.norm(x0["pybullet"] - x0["pybullet"][0], axis=1)
    turn = np.rad2deg(rotation_angle(R0["pybullet"][:1], R0["pybullet"]))
    figures = {"duration_s": duration_s, "pos_diff_max_m": float(pos.max()), "att_diff_max_deg": float(att.max()),
               "payload_travel_max_m": float(travel.max()), "payload_turn_max_deg": float(turn.max())}
    return figures, traces


def closed_loop(scenario, duration_s: float | None = None, overrides: dict | None = None) -> tuple[dict, Traces]:
    logs, statuses = {}, {}
    for name in ("pybullet", "analytic"):
        s = _scenario_for(scenario, name, overrides)
        runner = Runner(assemble(s), duration_s=duration_s)
        try:
            result = runner.run()
        finally:
            runner.close()
        assert runner.log is not None  # a Runner logs unless told not to
        logs[name] = runner.log.channels()
        statuses[name] = {"status": result.status.value, "reason": result.reason, "t_end": result.t_end,
                          "pos_rms_m": result.metrics.get("pos_rms_m"), "att_rms_deg": result.metrics.get("att_rms_deg"),
                          "wall_s": result.wall_s}
    k = min(len(logs[name]["t"]) for name in logs)  # a diverged run is compared up to where it stopped
    traces = Traces(logs["pybullet"]["t"][:k], {name: logs[name]["x0"][:k] for name in logs},
                    {name: logs[name]["R0"][:k] for name in logs})
    pos, att = traces.differences()
    rms = lambda v: float(np.sqrt(np.mean(v**2)))  # noqa: E731
    figures = {"duration_s": float(traces.t[-1]), "pos_diff_rms_m": rms(pos), "pos_diff_max_m": float(pos.max()),
               "att_diff_rms_deg": rms(att), "att_diff_max_deg": float(att.max()), "runs": statuses}
    return figures, traces


def crosscheck(scenario, open_loop_s: float = 1.0, closed_loop_s: float | None = None,
               overrides: dict | None = None) -> tuple[dict, dict[str, Traces]]:
    open_figures, open_traces = open_loop(scenario, open_loop_s, overrides)
    closed_figures, closed_traces = closed_loop(scenario, closed_loop_s, overrides)
    return {"open_loop": open_figures, "closed_loop": closed_figures}, {"open_loop": open_traces,
                                                                       "closed_loop": closed_traces}


def write_plot(traces: dict[str, Traces], stem, formats=("png",)) -> list:
    """stem.png (and .pdf/.svg, as asked); returns the paths written."""
    from sandbox.report import style

    return style.save(plot_figure(traces), stem, formats)


def plot_figure(traces: dict[str, Traces]):
    """Per case (column) the payload's displacement from its start (mm), then the position
    difference (mm) and the attitude difference (deg), each on axes of its own."""
    from matplotlib.lines import Line2D

    from sandbox.report import style

    fig, grid = style.figure(11.0, 3, 1.8, "PyBullet plant (solid) against the analytic plant (dashed)", cols=2,
                             sharex="col", wspace_in=0.75)
    for column, (case, tr) in enumerate(traces.items()):
        pos, att = tr.differences()
        top, middle, bottom = (grid[r][column] for r in range(3))
        for name, ls in (("pybullet", "-"), ("analytic", "--")):
            for j, axis in enumerate("xyz"):  # displacement from the start, so centimetres show
                top.plot(tr.t, (tr.x0[name][:, j] - tr.x0[name][0, j]) * 1e3, ls=ls, color=f"C{j}", lw=1.0,
                         label=f"{axis}0 {name}")
        top.set_title(f"{case.replace('_', ' ')}", fontsize=style.FONT)
        middle.plot(tr.t, pos * 1e3, color="C3", lw=1.0, label="|x0 pybullet - x0 analytic|")
        bottom.plot(tr.t, att, color="C4", lw=1.0, label="angle between the R0")
        style.label(top, "displacement (mm)")
        style.label(middle, "position diff. (mm)")
        style.label(bottom, "attitude diff. (deg)", "t (s)")
    handles = [Line2D([], [], color=f"C{j}", lw=1.0, label=f"{axis}0") for j, axis in enumerate("xyz")]
    handles += [Line2D([], [], color="0.3", ls="-", lw=1.0, label="PyBullet"),
                Line2D([], [], color="0.3", ls="--", lw=1.0, label="analytic")]
    style.legend_outside(grid[0][1], handles)
    style.legend_outside(grid[1][1])
    style.legend_outside(grid[2][1])
    return fig
