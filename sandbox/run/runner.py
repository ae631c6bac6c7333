"""The fixed-rate loop: the one place where simulated time advances.

Each control step runs the stages of sandbox/core/protocols.py once, in this order:
truth (the plant's read-out) -> sensors -> estimator -> controller -> command delay -> actuators
-> plant inputs (actuator wrench plus disturbances) -> divergence check -> log row, then the plant
advances physics_hz / control_hz physics steps holding those inputs. Ideal sensing, estimation and
delay are not called at all: the pipeline is assembled once (sandbox/run/assembly.py), so the ideal path
pays nothing for the stages it does not use.

References and disturbances are pure functions of time, sampled a block of steps at a time as
numpy arrays; a step takes its rows by index. The arithmetic of every stage is compiled
(sandbox/core/jit.py); what runs in Python per step is the PyBullet calls and the glue between kernels
(docs/results/performance.md has the split).
"""

from __future__ import annotations

import copy
import enum
import time
from dataclasses import dataclass, field
from pathlib import Path

import msgspec
import numpy as np

from sandbox.run.assembly import Assembly
from sandbox.config.scenario import log_every
from sandbox.core.errors import ConfigError
from sandbox.core.layout import Layout
from sandbox.run.log import RunLog
from sandbox.run.metrics import MetricsAccumulator
from sandbox.plant.inputs import payload_wrench, plant_wrenches, scaled_disturbances
from sandbox.references import REFERENCE_LAYOUT, reference_rows
from sandbox.run.kernels import ATTITUDE, NON_FINITE, POSITION, TILT, divergence, write_row
from sandbox.core.state import state_layout, state_views

BLOCK_STEPS = 1000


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


class Runner:
    def __init__(self, assembly: Assembly, duration_s: float | None = None, log: bool = True,
                 log_keep_s: float | None = None):
        """log_keep_s: keep only about the last that many simulated seconds in the log (at least
        that, at most a chunk more): bounded memory for open-ended runs such as the web app's."""
        self.a = assembly
        s = assembly.scenario
        self.control_dt = 1.0 / s.rates.control_hz
        self.substeps = s.rates.physics_hz // s.rates.control_hz
        self.duration = float(duration_s if duration_s is not None else s.duration_s)
        self.total_steps = int(round(self.duration * s.rates.control_hz))
        self.k = 0
        self.status = ExitStatus.RUNNING
        self.reason = ""
        self.n = n = s.quadrotors.count
        plant, controller = assembly.plant, assembly.controller
        self.layouts = {
            "time": Layout([("t", ())]),
            "state": state_layout(n),
            "reference": REFERENCE_LAYOUT,
            "telemetry": controller.telemetry_layout,
            "applied": Layout([("thrust", (n,)), ("moment", (n, 3)), ("payload_mass_true", ())]),
            "disturbance": Layout([("dist_payload_force", (3,)), ("dist_payload_moment", (3,)),
                                   ("dist_quad_force", (n, 3)), ("dist_quad_moment", (n, 3))]),
            "cable": Layout([("taut", (n,)), ("broken", (n,))]),
        }
        sensors, estimator, actuator, aero = assembly.sensors, assembly.estimator, assembly.actuator, assembly.aerodynamics
        if sensors is not None:  # the log holds both the truth and what the controller read
            self.layouts["estimate"] = Layout([(f"est_{name}", shape) for name, shape in state_layout(n).fields])
        if actuator is not None and actuator.rotor_speeds is not None:
            self.layouts["actuation"] = Layout([("rotor_speed", (n, 4)), ("rotor_at_limit", (n, 4)),
                                                ("mixer_reduced", (n, 3))])
        if aero is not None:
            self.layouts["air"] = Layout([("wind_velocity", (n + 1, 3))])  # quadrotors, then the payload
        tunables = controller.tunables.names()
        self.layouts["tunables"] = Layout([(f"tune_{name}", ()) for name in tunables])
        self.tunable_names = tunables
        self.tunable_row = np.array([controller.tunables.get(name) for name in tunables], dtype=float)
        every = log_every(s)
        keep = int(log_keep_s * s.rates.control_hz / every) if log_keep_s else None
        self.metrics = MetricsAccumulator()  # sees every control step, whatever the log keeps
        self.log = None
        if log:
            select = None if s.log.channels is None else ["t"] + [c for c in s.log.channels if c != "t"]
            try:  # the log shows every full chunk to the metrics before it decimates or selects
                self.log = RunLog(self.layouts, keep=keep, select=select, every=every,
                                  observe=lambda rows: self.metrics.add(self.log.full_layout.unpack(rows)))
            except KeyError as exc:
                raise ConfigError("log.channels", exc.args[0]) from None
        self.timings = Timings()
        self.wall_s = 0.0
        d = s.divergence
        self._limits = (float(d.max_position_error_m), float(np.cos(np.deg2rad(d.max_attitude_error_deg))),
                        float(np.cos(np.deg2rad(d.max_tilt_deg))))
        # Per-step buffers: the applied command, the plant's body wrenches, the mass channel.
        self.truth = plant.truth
        self._viewed, self._views = None, None  # the array state_views was made of, and its views
        self.applied_thrust = np.zeros(n)
        self.applied_moment = np.zeros((n, 3))
        # One wrench for the whole control step unless the actuator's output varies per physics step.
        varying = actuator is not None and actuator.rotor_speeds is not None
        self.wrench = np.zeros((self.substeps if varying else 1, n + 1, 6))
        self._plant_wrench = self.wrench if varying else self.wrench[0]
        self.dist_row = np.zeros(6 + 6 * n)
        self._quad_aero, self._payload_aero = np.zeros((n, 6)), np.zeros(6)  # still air: nothing added
        self._mass = np.zeros(1)
        self._drives_payload = plant.drives == "payload"
        self.events: list[dict] = []  # live changes applied at step boundaries (apply_event)
        self._scheduled: list[dict] = []  # events to apply at their steps (a replay)
        self._block_start = -1
        self._events_seen = 0
        self._stop_reason = None  # set when a cable broke and on_break is "stop"

    @property
    def t(self) -> float:
        return self.k * self.control_dt

    @property
    def last_state(self) -> np.ndarray:
        """The true state row read at the last step (the plant's own buffer)."""
        return self.truth

    def _refill(self) -> None:
        self._block_start = self.k
        times = (self.k + np.arange(BLOCK_STEPS)) * self.control_dt
        self._ref_rows = reference_rows(self.a.trajectory, times)
        self._dist_rows = np.ascontiguousarray(self.a.disturbances.sample_rows(times))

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
        while self._scheduled and self._scheduled[0]["step"] <= self.k:  # a replay's live changes, in order
            event = self._scheduled.pop(0)
            self.apply_event(event["kind"], event["name"], event["value"])
        ref = self._ref_rows[i]
        a = self.a
        plant = a.plant
        truth = plant.read()
        seen = truth  # what the controller reads: the truth, or the estimate from the sensors
        if a.sensors is not None:
            seen = a.estimator.estimate(truth, a.sensors.measure(self.k, truth))
        t1 = clock()
        command = a.controller.update(self.t, seen, ref)
        if a.estimator is not None:
            a.estimator.observe_command(command.thrust)
        t2 = clock()
        n = self.n
        scaled_disturbances(self._dist_rows[i], a.disturbances.scales, self.dist_row)
        if truth is not self._viewed:  # the plant refills one buffer: its views are made once (5 us a step)
            self._viewed, self._views = truth, state_views(truth, n)
        x0, v0, R0, Omega0, x, v, R, Omega, q, omega = self._views
        if self._drives_payload:
            payload_wrench(command.F_d, command.M_d, R0, q, a.rho, self.dist_row, self.wrench[0])
            plant.apply(self.wrench[0], cable_forces=command.mu_d)
            self.applied_thrust[:] = command.thrust
            self.applied_moment[:] = command.moment
        else:
            applied = command if a.delay is None else a.delay.push(command)
            if a.aerodynamics is not None:  # drag from the state at the start of the step, held over it
                self._quad_aero, self._payload_aero = a.aerodynamics.step(
                    self.t, x0, v0, R0, x, v, R, Omega, a.actuator.applied[:, 0], a.actuator.rotor_speeds)
            table = a.actuator.step(applied.thrust, applied.moment)
            plant_wrenches(table, R0, R, self.dist_row, self._quad_aero, self._payload_aero, a.actuator.applied,
                           self.wrench, self.applied_thrust, self.applied_moment)
            plant.apply(self._plant_wrench)
        code, value, index = divergence(truth, ref, command.thrust, command.moment, *self._limits)
        if self.log is not None:
            log = self.log
            self._mass[0] = plant.payload_mass
            parts = [truth, ref, a.controller.telemetry, self.applied_thrust, self.applied_moment.reshape(-1),
                     self._mass, self.dist_row, plant.taut, plant.broken]
            if a.sensors is not None:
                parts.append(seen)
            if "actuation" in self.layouts:
                act = a.actuator
                parts += [act.rotor_speeds.reshape(-1), act.rotor_limit.reshape(-1).astype(float),
                          act.reduced.reshape(-1).astype(float)]
            if a.aerodynamics is not None:
                parts.append(a.aerodynamics.wind.reshape(-1))
            parts.append(self.tunable_row)
            write_row(log.table, log.slot(), self.t, tuple(parts))
            log.commit()
        t3 = clock()
        timings = self.timings
        timings.readout += t1 - t0
        timings.controller += t2 - t1
        timings.logging += t3 - t2
        if self._stop_reason is not None:  # a cable broke in the last step: this row shows the plant after it
            self.status, self.reason = ExitStatus.STOPPED, self._stop_reason
            return False
        if code:
            return self._diverge(code, value, index)
        plant.step(self.substeps)
        timings.physics += clock() - t3
        self.k += 1
        if len(plant.events) > self._events_seen:
            self._cable_broke(plant.events)
        return True

    # ------------------------------------------------------------------ live changes
    def apply_event(self, kind: str, name: str, value: float) -> float:
        """A live change at this step boundary, through each stage's documented door, recorded in
        `events` (saved in the log's metadata, so the run can be replayed bit for bit):
        "payload_mass" (the plant's true payload, kg), "tunable" (a controller tunable by name),
        "disturbance" (a disturbance channel's live factor), "noise_scale" (every sensor's noise),
        "wind_speed" (the mean wind's magnitude, m/s), "turbulence" (Dryden W20, m/s), "motor_tau"
        (name up, down or both: the motors' time constants, s); "speed" and "pause" are a front
        end's pacing (0 = as fast as possible; 1 = paused), recorded only: the physics do not change.
        Raises ValueError with the allowed values for a refused change; returns the value applied."""
        a = self.a
        if kind == "payload_mass":
            value = float(value)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"payload mass: must be a finite number > 0 kg; got {value}")
            a.plant.set_payload_mass(value)
        elif kind == "tunable":
            value = a.controller.tunables.set(name, value)
            self.tunable_row[self.tunable_names.index(name)] = value
        elif kind == "disturbance":
            a.disturbances.set_scale(name, value)
        elif kind == "noise_scale":
            if a.sensors is None:
                raise ValueError("noise_scale: this scenario has no sensors (sensing.model: ideal)")
            value = float(value)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"noise_scale: must be a finite number >= 0; got {value}")
            a.sensors.noise_scale = value
        elif kind in ("wind_speed", "turbulence"):
            if a.aerodynamics is None:
                raise ValueError(f"{kind}: this scenario has no wind (aerodynamics.enabled: false)")
            wind = a.aerodynamics.wind_field
            value = wind.set_mean_speed(value) if kind == "wind_speed" else wind.set_turbulence_w20(value)
        elif kind == "motor_tau":
            if a.actuator is None or a.actuator.model != "rotors":
                raise ValueError("motor_tau: this scenario has no motors (actuation.model: wrench)")
            if name not in ("up", "down", "both"):
                raise ValueError(f"motor_tau: unknown name '{name}'; allowed: up, down, both")
            up, down = a.actuator.set_time_constants(None if name == "down" else value, None if name == "up" else value)
            value = down if name == "down" else up
        elif kind in ("speed", "pause"):
            value = float(value)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{kind}: must be a finite number >= 0; got {value}")
        else:
            raise ValueError(f"unknown event kind '{kind}'; allowed: payload_mass, tunable, disturbance, noise_scale, "
                             f"wind_speed, turbulence, motor_tau, speed, pause")
        self.events.append({"step": self.k, "t": self.t, "kind": kind, "name": name, "value": float(value)})
        return float(value)

    def schedule(self, events: list[dict]) -> None:
        """Events to apply at their `step` (a replay of a saved interactive run), in order."""
        self._scheduled = sorted((dict(e) for e in events), key=lambda e: e["step"])

    def _cable_broke(self, events: list) -> None:
        """New break events from the plant. With on_break "stop" the run ends after logging the next
        row (the state after the break), so the log shows the cable carrying nothing."""
        new = events[self._events_seen:]
        self._events_seen = len(events)
        if self.a.scenario.cables.on_break == "stop" and self._stop_reason is None:
            e = new[0]
            self._stop_reason = (f"t = {e['t_s']:.3f} s: cable {e['cable']} broke at {e['tension_N']:.2f} N > "
                                 f"cables.max_tension_N = {e['max_tension_N']:g} N")

    def _diverge(self, code: int, value: float, index: int) -> bool:
        d = self.a.scenario.divergence
        if code == NON_FINITE:
            reason = "non-finite state or command (NaN or Inf)"
        elif code == POSITION:
            reason = (f"payload position error {value:.3f} m exceeds divergence.max_position_error_m "
                      f"= {d.max_position_error_m} m")
        elif code == ATTITUDE:
            reason = (f"payload attitude error {value:.1f} deg exceeds divergence.max_attitude_error_deg "
                      f"= {d.max_attitude_error_deg} deg")
        elif code == TILT:
            reason = f"quadrotor {index} tilted {value:.1f} deg, past divergence.max_tilt_deg = {d.max_tilt_deg} deg"
        else:
            reason = f"divergence code {code}"
        self.status = ExitStatus.DIVERGED
        self.reason = f"t = {self.t:.3f} s: {reason}"
        return False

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
        metrics = self._metrics()
        metrics["events"] = len(self.events)
        # The break events are the plant's (the log has the broken flags, not the tension at the break).
        metrics["cable_events"] = [dict(e) for e in self.a.plant.events]
        return RunResult(self.status, self.reason, self.t, self.k, self.wall_s, metrics, self.timings)

    def save(self, out_dir: Path, status: ExitStatus | None = None, extra_meta: dict | None = None) -> RunResult:
        """Write log.npz and metrics.json to out_dir (also after a divergence or a stop). `status`
        overrides the recorded status (the web app saves a running run as "interactive")."""
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        result = self.result()
        recorded = (status or result.status).value
        s = self.a.scenario
        # An open-ended run's log keeps only its newest rows: say where the saved log starts.
        log_start = float(self.log.channel("t")[0]) if self.log is not None and self.log.size else 0.0
        meta = {"scenario": msgspec.to_builtins(s), "controller": s.controller.name, "seed": s.seed,
                "status": recorded, "reason": result.reason, "n_quadrotors": s.quadrotors.count,
                "control_hz": s.rates.control_hz, "physics_hz": s.rates.physics_hz, "log_start_s": log_start,
                "log_rate_hz": s.rates.control_hz / self.log.every if self.log is not None else None,
                "events": self.events, **(extra_meta or {})}
        if self.log is not None:
            self.log.write(out_dir / "log.npz", meta)
        summary = {"status": recorded, "reason": result.reason, "t_end": result.t_end,
                   "controller": s.controller.name, "scenario": s.name, "seed": s.seed, "log_start_s": log_start,
                   **result.metrics, "final_estimates": self._final_estimates(), "wall_s": result.wall_s,
                   "realtime_factor": result.realtime_factor if result.wall_s > 0 else None}
        (out_dir / "metrics.json").write_text(msgspec.json.format(msgspec.json.encode(summary), indent=2).decode() + "\n")
        return result

    def _metrics(self) -> dict:
        """The whole run's figures: the accumulated chunks and the rows not yet in one."""
        if self.log is None or not (self.log.rows_written + self.log.filled):
            return {}
        acc = copy.deepcopy(self.metrics)
        acc.add(self.log.full_layout.unpack(self.log.table[: self.log.filled]))
        return acc.result()

    def _final_estimates(self) -> dict:
        if self.log is None or not (self.log.rows_written + self.log.filled):
            return {}
        return {name: self.log.last(name).tolist() for name in ("m_bar", "J_bar", "delta_x0_bar", "delta_R0_bar")
                if name in self.log.full_layout.slices}

