"""Figures of merit computed from a run log (never from live objects), so any saved log can be
re-scored the same way.

Every figure is a reduction (RMS, max, min, a count or a time) of a per-step series, so it can be taken
over a log in pieces: `MetricsAccumulator.add` takes the rows of a log chunk by chunk and `result`
gives the same figures as one pass over the whole log (to the last bits of the RMS sums, whose
order differs). The runner feeds it every control step's row before the log decimates or selects
channels (scenario `log:`), so metrics.json always describes the whole run at the control rate.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.conventions import rotation_angle


def attitude_error_deg(channels: dict[str, np.ndarray]) -> np.ndarray:
    """Geodesic angle between R0 and R0d at every step."""
    return np.rad2deg(rotation_angle(channels["R0_ref"], channels["R0"]))


def position_error_m(channels: dict[str, np.ndarray]) -> np.ndarray:
    return np.linalg.norm(channels["x0"] - channels["x0_ref"], axis=1)


def cable_flags(channels: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(taut, broken) as (K, n) bools; a log without them (older logs) has taut, intact cables."""
    shape = channels["taut" if "taut" in channels else "tension"].shape
    taut = channels["taut"] > 0.5 if "taut" in channels else np.ones(shape, dtype=bool)
    broken = channels["broken"] > 0.5 if "broken" in channels else np.zeros(shape, dtype=bool)
    return taut, broken


def _series(channels: dict[str, np.ndarray]) -> dict[str, tuple[str, np.ndarray]]:
    """{metric name: (reduction, per-step values)} for every figure but the slack counts."""
    pos = position_error_m(channels)
    att = attitude_error_deg(channels)
    taut, broken = cable_flags(channels)
    stretch = channels["stretch"]
    out = {
        "pos_rms_m": ("rms", pos), "pos_max_m": ("max", pos),
        "att_rms_deg": ("rms", att), "att_max_deg": ("max", att),
        "tension_min_N": ("min", channels["tension"]), "tension_max_N": ("max", channels["tension"]),
        "thrust_max_N": ("max", channels["thrust"]),
        # The largest angle between a quadrotor's body z axis and the vertical (b3 . e3 = R[2, 2]).
        "tilt_max_deg": ("max", np.rad2deg(np.arccos(np.clip(channels["R"][:, :, 2, 2], -1.0, 1.0)))),
        # Constraint error of the cables holding their length (taut, intact): a rod's at every step.
        # A slack cable is short on purpose and a broken one has no length to keep.
        "cable_stretch_max_mm": ("max", np.abs(stretch[taut & ~broken]) * 1e3),
        # How far an intact cable got past its length, taut or not (0 if never).
        "cable_overstretch_max_mm": ("max", np.maximum(stretch[~broken], 0.0) * 1e3),
    }
    if "est_x0" in channels:  # the controller read an estimate: how far it was from the truth
        from sandbox.estimation.metrics import estimation_series, split_stem

        estimate = {name[4:]: values for name, values in channels.items() if name.startswith("est_")}
        for stem, values in estimation_series(channels, estimate).items():
            name, unit = split_stem(stem)
            out[f"{name}_rms_{unit}"] = ("rms", values)
            out[f"{name}_max_{unit}"] = ("max", values)
    if "adaptation_gated" in channels:  # how long the gate held the estimate and weight laws still
        out["adaptation_gated_s"] = ("time", channels["adaptation_gated"] > 0.5)
    if "m_bar" in channels:
        # The paper's Fig. 3 bound: m_bar <= 6 kg and J_bar <= diag(0.75, 0.75, 1) throughout.
        out["m_bar_max_kg"] = ("max", channels["m_bar"])
        for j in range(3):
            out[f"J_bar_max_kgm2[{j}]"] = ("max", channels["J_bar"][:, j])
    return out


class MetricsAccumulator:
    """The figures of merit of a log given in consecutive pieces of rows (`add`), in order.

    RMS keeps (sum of squares, count), max and min their running value, over the finite values only
    (None if there are none). Slack counts carry the last row's flags across a piece boundary."""

    def __init__(self):
        self._parts: dict[str, list] = {}  # name -> [reduction, value, count]
        self._prev_taut: np.ndarray | None = None  # the previous row's (intact and taut) flags
        self._events: np.ndarray | None = None
        self._slack_steps: np.ndarray | None = None
        self._times: list[float] = []  # the log's first two times: its time step
        self.rows = 0

    def add(self, channels: dict[str, np.ndarray]) -> None:
        k = len(channels["t"])
        if not k:
            return
        self.rows += k
        for name, (how, values) in _series(channels).items():
            values = np.ravel(values)
            values = values[np.isfinite(values)]
            part = self._parts.setdefault(name, [how, None, 0])
            if not values.size:
                continue
            if how == "rms":
                part[1] = (part[1] or 0.0) + float(np.sum(values**2))
            elif how == "time":  # steps at which the flag is set; times the log's time step in `result`
                part[1] = (part[1] or 0.0) + float(np.sum(values))
            else:
                v = float(values.max() if how == "max" else values.min())
                part[1] = v if part[1] is None else (max if how == "max" else min)(part[1], v)
            part[2] += values.size
        self.add_slack(channels)

    def add_slack(self, channels: dict[str, np.ndarray]) -> None:
        """A slack event is a step at which an intact cable logged taut at the step before is not
        taut; slack time counts the steps an intact cable is not taut, times the log's time step. A
        broken cable is neither taut nor slack: it counts for neither."""
        if len(self._times) < 2:
            self._times.extend(float(t) for t in channels["t"][: 2 - len(self._times)])
        taut, broken = cable_flags(channels)
        slack = ~taut & ~broken
        if self._events is None:
            self._events = np.zeros(taut.shape[1], dtype=np.int64)
            self._slack_steps = np.zeros(taut.shape[1], dtype=np.int64)
        if self._prev_taut is not None:
            self._events += self._prev_taut & slack[0]
        self._events += (taut[:-1] & slack[1:]).sum(axis=0)
        self._slack_steps += slack.sum(axis=0)
        self._prev_taut = taut[-1].copy()

    def result(self) -> dict:
        if not self.rows:
            return {}
        out, j_bar = {}, {}
        dt = self._times[1] - self._times[0] if len(self._times) > 1 else 0.0
        for name, (how, value, count) in self._parts.items():
            figure = None if value is None else (float(np.sqrt(value / count)) if how == "rms" else value)
            if how == "time" and figure is not None:
                figure = float(figure * dt)
            if name.startswith("J_bar_max_kgm2["):
                j_bar[name] = figure
            else:
                out[name] = figure
        slack = self.slack()
        # metrics.json's key order, kept stable so files diff cleanly: the slack figures after the cables'.
        names = list(out)
        split = names.index("cable_overstretch_max_mm") + 1
        ordered = {k: out[k] for k in names[:split]} | slack | {k: out[k] for k in names[split:]}
        if j_bar:
            ordered["J_bar_max_kgm2"] = [j_bar[f"J_bar_max_kgm2[{j}]"] for j in range(3)]
        return ordered

    def slack(self) -> dict:
        assert self._events is not None and self._slack_steps is not None  # after a first add_slack
        dt = self._times[1] - self._times[0] if len(self._times) > 1 else 0.0
        time_s = self._slack_steps * dt
        return {"slack_events": int(self._events.sum()), "slack_time_s": float(time_s.sum()),
                "slack_events_per_cable": self._events.astype(int).tolist(), "slack_time_s_per_cable": time_s.tolist()}


def slack_metrics(channels: dict[str, np.ndarray]) -> dict:
    """The slack counts of one log (MetricsAccumulator.add_slack)."""
    acc = MetricsAccumulator()
    acc.add_slack(channels)
    return acc.slack()


def compute_metrics(channels: dict[str, np.ndarray]) -> dict:
    """The figures of merit of a whole log, {name: value}, in one pass."""
    acc = MetricsAccumulator()
    acc.add(channels)
    return acc.result()
