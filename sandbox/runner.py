"""The fixed-rate loop: the one place where simulated time advances.

Each control step: read the state, hand it and the reference to the controller, check for
divergence, log, hold the commanded wrench, and advance the plant by physics_hz / control_hz
physics steps. References and disturbances are pure functions of time, sampled a block of steps
at a time so that no per-step Python evaluates expressions; each block is turned into per-step
Python lists once, so that a step only indexes them. The per-step path makes no numpy call: on
this machine one costs ~1-4 us on a small array, more than the float arithmetic it would replace
(docs/performance.md).
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field
from itertools import chain
from pathlib import Path

import msgspec
import numpy as np

from sandbox.build import Assembly
from sandbox.control.first_level import PayloadReference
from sandbox.layout import Layout
from sandbox.log import RunLog, write_log
from sandbox.metrics import compute_metrics

BLOCK_STEPS = 1000
REFERENCE_LAYOUT = Layout([("x0_ref", (3,)), ("v0_ref", (3,)), ("a0_ref", (3,)), ("R0_ref", (3, 3)),
                           ("Omega0_ref", (3,)), ("Omega0_dot_ref", (3,))])  # PayloadReference.from_row order


class ExitStatus(str, enum.Enum):
    RUNNING = "running"
    COMPLETED = "completed"
    DIVERGED = "diverged"
    STOPPED = "stopped"  # a cable broke and cables.on_break is "stop"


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


class Runner:
    def __init__(self, assembly: Assembly, duration_s: float | None = None, log: bool = True,
                 log_keep_s: float | None = None):
        """log_keep_s: keep only about the last that many simulated seconds in the log (at least
        that, at most twice): bounded memory for open-ended runs such as the web app's."""
        self.a = assembly
        s = assembly.scenario
        self.control_dt = 1.0 / s.rates.control_hz
        self.substeps = s.rates.physics_hz // s.rates.control_hz
        self.duration = float(duration_s if duration_s is not None else s.duration_s)
        self.total_steps = int(round(self.duration * s.rates.control_hz))
        self.k = 0
        self.status = ExitStatus.RUNNING
        self.reason = ""
        n = s.quadrotors.count
        self.layouts = {
            "time": Layout([("t", ())]),
            "state": assembly.plant.layout,
            "reference": REFERENCE_LAYOUT,
            "telemetry": assembly.controller.telemetry_layout,
            "applied": Layout([("thrust", (n,)), ("moment", (n, 3)), ("payload_mass_true", ())]),
            "disturbance": Layout([("dist_payload_force", (3,)), ("dist_payload_moment", (3,)),
                                   ("dist_quad_force", (n, 3)), ("dist_quad_moment", (n, 3))]),
            "cable": Layout([("taut", (n,)), ("broken", (n,))]),
        }
        keep = int(log_keep_s * s.rates.control_hz) if log_keep_s else None
        self.log = RunLog(self.layouts, self.total_steps + 1, keep=keep) if log else None
        self._zeros = {"payload_force": [0.0] * 3, "payload_moment": [0.0] * 3,
                       "quad_force": [0.0] * (3 * n), "quad_moment": [0.0] * (3 * n)}
        self.timings = Timings()
        self.wall_s = 0.0
        self.max_err = s.divergence.max_position_error_m
        self.n = s.quadrotors.count
        self.min_tilt_cos = float(np.cos(np.deg2rad(s.divergence.max_tilt_deg)))
        # Where the divergence check finds x0 and each R_i[2][2] (b3 . e3) in the state row.
        state_slices = assembly.plant.layout.slices
        self._x0_cols = state_slices["x0"][0]
        self._R0_cols = state_slices["R0"][0]
        self.min_att_cos = math.cos(math.radians(s.divergence.max_attitude_error_deg))
        r_cols = state_slices["R"][0]
        self._tilt_cols = slice(r_cols.start + 8, r_cols.stop, 9)
        # The web app scales the scenario's disturbances live; 1.0 everywhere is the scenario itself.
        self.disturbance_scale = {"payload_force": 1.0, "payload_moment": 1.0, "quad_force": 1.0, "quad_moment": 1.0}
        self._block_start = -1
        self.last_state = None
        # A plant without cable status (payload-only, analytic) has taut, unbreakable cables.
        self._all_taut, self._none_broken = [1.0] * n, [0.0] * n
        self._events_seen = 0
        self._stop_reason = None  # set when a cable breaks and on_break is "stop"

    @property
    def t(self) -> float:
        return self.k * self.control_dt

    def _refill(self) -> None:
        self._block_start = self.k
        times = (self.k + np.arange(BLOCK_STEPS)) * self.control_dt
        r = self.a.trajectory.sample(times)
        self._ref_rows = np.concatenate([r.x, r.v, r.a, r.R.reshape(-1, 9), r.Omega, r.Omega_dot], axis=1)
        self._ref_lists = self._ref_rows.tolist()  # one conversion per block, not one per step
        d = self.a.disturbances.sample(times)
        self._dist_rows = {"payload_force": d.payload_force, "payload_moment": d.payload_moment,
                           "quad_force": d.quad_force, "quad_moment": d.quad_moment}
        self._split_disturbances(0)

    def _split_disturbances(self, first: int) -> None:
        """This block's disturbances, scaled, as per-step Python lists from step `first` of the block on:
        (payload force, payload moment, n quadrotor forces, n quadrotor moments, the logged row), with
        None for a channel that is off or scaled to zero (logged as zeros). Called at each refill and
        again when `disturbance_scale` changes; the values are those of scaling each step's numpy row."""
        active, scale = self.a.disturbances.active, self.disturbance_scale
        self._scale_used = dict(scale)
        steps = BLOCK_STEPS - first
        per_channel, logged = [], []
        for name, rows in self._dist_rows.items():
            k = scale[name]
            if getattr(active, name) and k != 0.0:
                scaled = rows[first:] * k
                per_channel.append(scaled.tolist())  # (steps, 3) or (steps, n, 3) nested lists
                logged.append(scaled.reshape(steps, -1))
            else:
                per_channel.append([None] * steps)
                logged.append(np.zeros((steps, len(self._zeros[name]))))
        split = list(zip(*per_channel, np.concatenate(logged, axis=1).tolist()))
        self._dist_steps = [None] * first + split

    def step(self) -> bool:
        """One control step; False once the run has ended (completed, diverged or stopped)."""
        if self.status is not ExitStatus.RUNNING:
            return False
        if self.k >= self.total_steps and self._stop_reason is None:
            self.status = ExitStatus.COMPLETED
            return False
        clock = time.perf_counter
        t0 = clock()
        i = self.k - self._block_start
        if self._block_start < 0 or i >= BLOCK_STEPS:
            self._refill()
            i = 0
        ref_row = self._ref_lists[i]
        ref = PayloadReference.from_row(ref_row)
        plant = self.a.plant
        state = plant.read_state()
        self.last_state = state
        t1 = clock()
        out = self.a.controller.update(state, ref)
        t2 = clock()
        if self.disturbance_scale != self._scale_used:  # the web app moved a slider
            self._split_disturbances(i)
        pf, pm, qf, qm, dist_row = self._dist_steps[i]
        st = state.lists()
        plant.hold(out.command, st.R if qf is not None else None, st.R0, pf, pm, qf, qm,
                   wrench=out.wrench, cable_forces=out.cable_forces)
        row = state.row
        diverged = self._check(state, row, ref, out)
        if self.log is not None:
            applied = list(plant.thrust)
            for m in plant.moment:
                applied += m
            # groups in `self.layouts` order: time, state, reference, telemetry, applied, disturbance, cable
            self.log.append_values(state.t, *row, *ref_row, *out.telemetry, *applied, plant.payload_mass, *dist_row,
                                   *getattr(plant, "cable_taut", self._all_taut),
                                   *getattr(plant, "cable_broken", self._none_broken))
        t3 = clock()
        timings = self.timings
        timings.readout += t1 - t0
        timings.controller += t2 - t1
        timings.logging += t3 - t2
        if self._stop_reason is not None:  # a cable broke in the last step: this row shows the plant after it
            self.status, self.reason = ExitStatus.STOPPED, self._stop_reason
            return False
        if diverged:
            return False
        plant.step(self.substeps)
        timings.physics += clock() - t3
        self.k += 1
        if len(getattr(plant, "events", ())) > self._events_seen:
            self._cable_broke(plant.events)
        return True

    def _cable_broke(self, events: list) -> None:
        """New break events from the plant. With on_break "stop" the run ends after logging the next
        row (the state after the break), so the log shows the cable carrying nothing."""
        new = events[self._events_seen:]
        self._events_seen = len(events)
        if self.a.scenario.cables.on_break == "stop" and self._stop_reason is None:
            e = new[0]
            self._stop_reason = (f"t = {e['t_s']:.3f} s: cable {e['cable']} broke at {e['tension_N']:.2f} N > "
                                 f"cables.max_tension_N = {e['max_tension_N']:g} N")

    def _check(self, state, row, ref, out) -> bool:
        """Divergence: a NaN or Inf anywhere in the state or the command, the payload position error,
        the quadrotor tilt. On Python floats from the state row; numpy only to word a divergence."""
        cmd = out.command
        # hypot(all) < 1e300 means every value is finite and below 1e300, so the sum below is finite
        # whatever its order; otherwise decide exactly as before, with the numpy sum.
        if not math.hypot(*row, *cmd.thrust, *chain.from_iterable(cmd.moment)) < 1e300:
            # A NaN or Inf anywhere makes the sum non-finite: one test covers every number read and sent.
            if not math.isfinite(float(state.flat.sum()) + math.fsum(cmd.thrust) + math.fsum(map(sum, cmd.moment))):
                return self._diverge("non-finite state or command (NaN or Inf)")
        error = math.dist(row[self._x0_cols], ref.x)
        if error > self.max_err:
            return self._diverge(f"payload position error {error:.3f} m exceeds divergence.max_position_error_m "
                                 f"= {self.max_err} m")
        # tr(R0d^T R0) = sum of elementwise products; the geodesic angle passes the bound when
        # (tr - 1) / 2 < cos(bound): a payload turned over has not "completed" whatever its position.
        a0, a1, a2, a3, a4, a5, a6, a7, a8 = row[self._R0_cols]
        (b0, b1, b2), (b3, b4, b5), (b6, b7, b8) = ref.R
        # written out, in the order a sum over the pairs adds them (a generator cost ~4 us a step)
        trace = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3 + a4 * b4 + a5 * b5 + a6 * b6 + a7 * b7 + a8 * b8
        if (trace - 1.0) / 2.0 < self.min_att_cos:
            angle = math.degrees(math.acos(max(-1.0, min(1.0, (trace - 1.0) / 2.0))))
            return self._diverge(f"payload attitude error {angle:.1f} deg exceeds divergence.max_attitude_error_deg "
                                 f"= {self.a.scenario.divergence.max_attitude_error_deg} deg")
        if min(row[self._tilt_cols]) < self.min_tilt_cos:  # b3 . e3 of each quadrotor
            tilt_cos = state.R[:, 2, 2]
            i = int(np.argmin(tilt_cos))
            return self._diverge(f"quadrotor {i} tilted {np.rad2deg(np.arccos(np.clip(tilt_cos[i], -1, 1))):.1f} deg, "
                                 f"past divergence.max_tilt_deg")
        return False

    def _diverge(self, reason: str) -> bool:
        self.status = ExitStatus.DIVERGED
        self.reason = f"t = {self.t:.3f} s: {reason}"
        return True

    def run(self, progress=None) -> RunResult:
        start = time.perf_counter()
        # A diverging run overflows before the divergence check sees the NaN one step later; that check
        # is the report, so numpy's warnings would only repeat it on the terminal.
        with np.errstate(all="ignore"):
            while self.step():
                if progress is not None and self.k % 50 == 0:
                    progress(self.k, self.total_steps)
        self.wall_s += time.perf_counter() - start
        return self.result()

    def result(self) -> RunResult:
        metrics = compute_metrics(self.log.channels()) if self.log is not None and self.log.size else {}
        # The break events are the plant's (the log has the broken flags, not the tension at the break).
        metrics["cable_events"] = [dict(e) for e in getattr(self.a.plant, "events", ())]
        return RunResult(self.status, self.reason, self.t, self.k, self.wall_s, metrics, self.timings)

    def save(self, out_dir: Path) -> RunResult:
        """Write log.npz and metrics.json to out_dir (also after a divergence or a stop)."""
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        result = self.result()
        s = self.a.scenario
        meta = {"scenario": msgspec.to_builtins(s), "controller": s.controller.name, "seed": s.seed,
                "status": result.status.value, "reason": result.reason, "n_quadrotors": s.quadrotors.count,
                "control_hz": s.rates.control_hz, "physics_hz": s.rates.physics_hz}
        if self.log is not None:
            write_log(out_dir / "log.npz", self.log.channels(), meta)
        summary = {"status": result.status.value, "reason": result.reason, "t_end": result.t_end,
                   "controller": s.controller.name, "scenario": s.name, "seed": s.seed, **result.metrics,
                   "final_estimates": self._final_estimates(), "wall_s": result.wall_s,
                   "realtime_factor": result.realtime_factor}
        (out_dir / "metrics.json").write_text(msgspec.json.format(msgspec.json.encode(summary), indent=2).decode() + "\n")
        return result

    def _final_estimates(self) -> dict:
        if self.log is None or not self.log.size:
            return {}
        return {name: self.log.last(name).tolist() for name in ("m_bar", "J_bar", "delta_x0_bar", "delta_R0_bar")
                if name in self.log}
