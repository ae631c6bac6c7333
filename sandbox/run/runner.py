"""The fixed-rate loop: the one place where simulated time advances.

A control step runs four phases, each a method a front end (the learning environment) may call:

- `observe()`: the truth (the plant's read-out) -> sensors -> estimator: what the controller reads;
- `act(seen, ref, push)`: controller (`decide`) -> command delay -> actuators -> the plant's inputs
  (`actuate`: the actuators' wrench plus the disturbances and the drag);
- `record(command, ref)`: the divergence check and the log row;
- `advance()`: physics_hz / control_hz physics steps holding those inputs.

The stages are chosen once, in `__init__` (sandbox/run/assembly.py builds them): an ideal stage is
None and its phase is not called at all, so the ideal path pays nothing for it. References and
disturbances are pure functions of time, sampled a block at a time by the `Schedule`. The
arithmetic of every stage is compiled (sandbox/core/jit.py); what runs in Python per step is the
PyBullet calls and the glue between kernels (docs/results/performance.md has the split).
"""

from __future__ import annotations

import copy
import math
import time
from pathlib import Path

import msgspec
import numpy as np

from sandbox.config.scenario import log_every
from sandbox.core.errors import ConfigError
from sandbox.core.layout import Layout
from sandbox.core.state import state_layout, state_views
from sandbox.core.tunables import Tunable, TunableSet, slot_getter, slot_setter
from sandbox.plant.inputs import payload_wrench, plant_wrenches, scaled_disturbances
from sandbox.references import REFERENCE_LAYOUT
from sandbox.run.assembly import Assembly
from sandbox.run.doors import door
from sandbox.run.kernels import ATTITUDE, NON_FINITE, POSITION, TILT, divergence, write_row
from sandbox.run.log import RunLog
from sandbox.run.metrics import MetricsAccumulator
from sandbox.run.result import ExitStatus, RunResult, Timings
from sandbox.run.schedule import BLOCK_STEPS, Schedule

END_KINDS = {NON_FINITE: "non_finite", POSITION: "position", ATTITUDE: "attitude", TILT: "tilt"}  # and "cable"

__all__ = ["BLOCK_STEPS", "ExitStatus", "RunResult", "Runner", "Timings"]

PROGRESS_EVERY = 50  # control steps between progress calls: a bar redrawn 10 times a simulated second at 500 Hz


def pacing_tunables(values: dict[str, float]) -> TunableSet:
    """A front end's pacing, recorded in the log but outside the physics: the speed (0 = as fast
    as possible) and pause (1 = paused)."""
    def tunable(name: str, what: str) -> Tunable:
        return Tunable(name, name, what, 0.0, math.inf, getter=slot_getter(values, name),
                       setter=slot_setter(values, name))
    return TunableSet([tunable("speed", "simulated seconds per wall second; 0: as fast as possible"),
                       tunable("pause", "1: paused, 0: running")])


class Runner:
    def __init__(self, assembly: Assembly, duration_s: float | None = None, log: bool = True,
                 log_keep_s: float | None = None):
        """log_keep_s: keep only about the last that many simulated seconds in the log (at least
        that, at most a chunk more): bounded memory for open-ended runs such as the web app's."""
        self.a = assembly
        s = assembly.scenario
        # What a front end reads of the run (never writes): the scenario it was built from, the truth
        # stage, the controller and the URDF's vehicle parameters.
        self.scenario, self.plant, self.controller, self.quad = s, assembly.plant, assembly.controller, assembly.quad
        self.control_dt = 1.0 / s.rates.control_hz
        self.substeps = s.rates.physics_hz // s.rates.control_hz
        self.duration = float(duration_s if duration_s is not None else s.duration_s)
        self.total_steps = int(round(self.duration * s.rates.control_hz))
        self.k = 0
        self.status = ExitStatus.RUNNING
        self.reason = ""
        # What ended the run, for a reader that explains it (sandbox/report/diagnose.py): (kind, value,
        # index) with kind one of END_KINDS, value the quantity that crossed its limit and index the
        # quadrotor or cable it concerns (-1: the payload); None unless the run diverged or a cable broke.
        self.end_cause: tuple[str, float, int] | None = None
        self.n = n = s.quadrotors.count
        plant, controller = assembly.plant, assembly.controller
        sensors, estimator, actuator, aero = assembly.sensors, assembly.estimator, assembly.actuator, assembly.aerodynamics
        self.schedule = Schedule(assembly.trajectory, assembly.disturbances, self.control_dt)
        self.pacing = pacing_tunables({"speed": 1.0, "pause": 0.0})
        self.tunables = self.pacing  # the runner's own tunables: the "pacing" stage of apply_event
        self.stages: dict[str, object] = {
            "plant": plant, "sensors": sensors, "estimator": estimator, "controller": controller,
            "delay": assembly.delay, "actuator": actuator, "aerodynamics": aero,
            "disturbances": assembly.disturbances, "rotor_telemetry": assembly.rotor_telemetry, "pacing": self}
        rotors = actuator.rotor_speeds is not None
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
        if sensors is not None:  # the log holds both the truth and what the controller read
            self.layouts["estimate"] = Layout([(f"est_{name}", shape) for name, shape in state_layout(n).fields])
        if rotors:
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
        self.log: RunLog | None = None
        if log:
            select = None if s.log.channels is None else ["t"] + [c for c in s.log.channels if c != "t"]
            run_log: RunLog  # read by `observe` only after the log exists
            try:  # the log shows every full chunk to the metrics before it decimates or selects
                self.log = run_log = RunLog(self.layouts, keep=keep, select=select, every=every,
                                            observe=lambda rows: self.metrics.add(run_log.full_layout.unpack(rows)))
            except KeyError as exc:
                raise ConfigError("log.channels", exc.args[0]) from None
        self.timings = Timings()
        self.wall_s = 0.0
        d = s.divergence
        self._limits = (float(d.max_position_error_m), float(np.cos(np.deg2rad(d.max_attitude_error_deg))),
                        float(np.cos(np.deg2rad(d.max_tilt_deg))))
        # Per-step buffers: the applied command, the plant's body wrenches, the rows the log reads.
        self.truth = plant.truth
        self._views = state_views(self.truth, n)  # the plant refills this one buffer: its views are made once
        self.applied_thrust = np.zeros(n)
        self.applied_moment = np.zeros((n, 3))
        # One wrench for the whole control step unless the actuator's output varies per physics step.
        self.wrench = np.zeros((self.substeps if rotors else 1, n + 1, 6))
        self._plant_wrench = self.wrench if rotors else self.wrench[0]
        self.dist_row = np.zeros(6 + 6 * n)
        self._quad_aero, self._payload_aero = np.zeros((n, 6)), np.zeros(6)  # still air: nothing added
        self._mass = np.zeros(1)
        self._ref = np.zeros(REFERENCE_LAYOUT.size)
        self._seen_row = np.zeros(self.truth.shape[0])
        self.events: list[dict] = []  # live changes applied at step boundaries (apply_event)
        self._scheduled: list[dict] = []  # events to apply at their steps (a replay)
        self._events_seen = 0
        self._stop_reason: str | None = None  # set when a cable broke and on_break is "stop"
        self._observed_at = -1  # the step whose observation `_seen` holds
        self._seen = self.truth
        # The phases' variants, chosen once.
        self._measure = sensors is not None
        # A controller that reads the rotor speeds (the indi law) is handed them before each update:
        # the ESC telemetry's reading, or the true speeds without it.
        self._feed_rotors = None
        if getattr(controller, "needs_rotor_speeds", False) and actuator.rotor_speeds is not None:
            self._feed_rotors = controller.observe_rotor_speeds  # type: ignore[attr-defined]
        self._drive = self._drive_payload if plant.drives == "payload" else self._drive_quadrotors
        parts = [self.truth, self._ref, controller.telemetry, self.applied_thrust, self.applied_moment.reshape(-1),
                 self._mass, self.dist_row, plant.taut, plant.broken]
        if sensors is not None:
            parts.append(self._seen_row)
        self._rotor_rows: tuple[np.ndarray, np.ndarray] | None = None
        if actuator.rotor_speeds is not None:  # `rotors`
            self._rotor_rows = (np.zeros(4 * n), np.zeros(3 * n))  # the limit flags and reductions as floats
            parts += [actuator.rotor_speeds.reshape(-1), *self._rotor_rows]
        if aero is not None:
            parts.append(aero.wind.reshape(-1))
        parts.append(self.tunable_row)
        self._log_parts = tuple(parts)

    def close(self) -> None:
        """Release the plant (PyBullet's physics client); the log and the result stay readable."""
        self.a.plant.close()

    @property
    def t(self) -> float:
        return self.k * self.control_dt

    @property
    def last_state(self) -> np.ndarray:
        """The true state row read at the last step (the plant's own buffer)."""
        return self.truth

    # ------------------------------------------------------------------ the phases
    def observe(self) -> np.ndarray:
        """What the controller reads at this step: the truth, or the estimate from this step's
        measurements. Read once per step: a second call (a front end that looked ahead) returns
        the same row without reading or measuring again."""
        if self._observed_at != self.k:
            a = self.a
            truth = a.plant.read()
            if self._measure:
                assert a.estimator is not None and a.sensors is not None  # the assembly builds both or neither
                self._seen = a.estimator.estimate(truth, a.sensors.measure(self.k, truth))
            else:
                self._seen = truth
            self._observed_at = self.k
        return self._seen

    def act(self, seen: np.ndarray, ref: np.ndarray, push: np.ndarray):
        """The controller's command for this step, delayed and actuated into the plant's inputs.
        Returns the command (what the controller asked for, before the delay)."""
        command = self.decide(seen, ref)
        self.actuate(command, push)
        return command

    def decide(self, seen: np.ndarray, ref: np.ndarray):
        """The controller's command from what it reads; the estimator is told the thrusts."""
        a = self.a
        if self._feed_rotors is not None:
            speeds = a.actuator.rotor_speeds
            assert speeds is not None  # fed only with rotors (__init__)
            if a.rotor_telemetry is not None:
                speeds = a.rotor_telemetry.measure(self.k, speeds)
            self._feed_rotors(speeds)
        command = a.controller.update(self.t, seen, ref)
        if a.estimator is not None:
            a.estimator.observe_command(command.thrust)
        return command

    def actuate(self, command, push: np.ndarray) -> None:
        """This step's disturbances, then the command delayed and actuated into the plant's inputs."""
        scaled_disturbances(push, self.a.disturbances.scales, self.dist_row)
        self._drive(command)

    def _drive_payload(self, command) -> None:
        """Payload-only plant: the controller's wrench and the cable forces act on the payload."""
        x0, v0, R0, Omega0, x, v, R, Omega, q, omega = self._views
        payload_wrench(command.F_d, command.M_d, R0, q, self.a.rho, self.dist_row, self.wrench[0])
        self.a.plant.apply(self.wrench[0], cable_forces=command.mu_d)
        self.applied_thrust[:] = command.thrust
        self.applied_moment[:] = command.moment

    def _drive_quadrotors(self, command) -> None:
        a = self.a
        x0, v0, R0, Omega0, x, v, R, Omega, q, omega = self._views
        applied = command if a.delay is None else a.delay.push(command)
        actuator = a.actuator
        if a.aerodynamics is not None:  # drag from the state at the start of the step, held over it
            self._quad_aero, self._payload_aero = a.aerodynamics.step(
                self.t, x0, v0, R0, x, v, R, Omega, actuator.applied[:, 0], actuator.rotor_speeds)
        table = actuator.step(applied.thrust, applied.moment)
        plant_wrenches(table, R0, R, self.dist_row, self._quad_aero, self._payload_aero, actuator.applied,
                       self.wrench, self.applied_thrust, self.applied_moment)
        a.plant.apply(self._plant_wrench)

    def record(self, command, ref: np.ndarray) -> tuple[int, float, int]:
        """The divergence check of this step's truth and command, and its log row."""
        truth = self.truth
        code, value, index = divergence(truth, ref, command.thrust, command.moment, *self._limits)
        log = self.log
        if log is not None:
            self._mass[0] = self.a.plant.payload_mass
            self._ref[:] = ref
            if self._measure:
                self._seen_row[:] = self._seen
            if self._rotor_rows is not None:
                act = self.a.actuator
                assert act.rotor_limit is not None  # rotors: limit flags too
                self._rotor_rows[0][:] = act.rotor_limit.reshape(-1)
                self._rotor_rows[1][:] = act.reduced.reshape(-1)
            write_row(log.table, log.slot(), self.t, self._log_parts)
            log.commit()
        return code, value, index

    def advance(self) -> None:
        """The physics steps of this control step, holding the inputs `act` applied."""
        self.a.plant.step(self.substeps)
        self.k += 1
        events = self.a.plant.events
        if len(events) > self._events_seen:
            self._cable_broke(events)

    def step(self) -> bool:
        """One control step; False once the run has ended (completed, diverged or stopped)."""
        if self.status is not ExitStatus.RUNNING:
            return False
        if self.k >= self.total_steps and self._stop_reason is None:
            self.status = ExitStatus.COMPLETED
            return False
        clock = time.perf_counter
        t0 = clock()
        ref, push = self.schedule.at(self.k)
        while self._scheduled and self._scheduled[0]["step"] <= self.k:  # a replay's live changes, in order
            event = self._scheduled.pop(0)
            self.apply_event(event["kind"], event["name"], event["value"])
        seen = self.observe()
        t1 = clock()
        command = self.decide(seen, ref)
        t2 = clock()
        self.actuate(command, push)
        code, value, index = self.record(command, ref)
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
        self.advance()
        timings.physics += clock() - t3
        return True

    # ------------------------------------------------------------------ live changes
    def apply_event(self, kind: str, name: str, value: float) -> float:
        """A live change at this step boundary through the stage's tunables (sandbox/run/doors.py),
        recorded in `events` (saved in the log's metadata, so the run can be replayed bit for bit).
        Raises ValueError with the allowed values for a refused change; returns the value applied."""
        tunables, key = door(self.stages, kind, name)
        value = tunables.set(key, value)
        if kind == "tunable":
            self.tunable_row[self.tunable_names.index(key)] = value
        self.events.append({"step": self.k, "t": self.t, "kind": kind, "name": name, "value": float(value)})
        return float(value)

    def schedule_events(self, events: list[dict]) -> None:
        """Events to apply at their `step` (a replay of a saved interactive run), in order."""
        self._scheduled = sorted((dict(e) for e in events), key=lambda e: e["step"])

    def _cable_broke(self, events: list) -> None:
        """New break events from the plant. With on_break "stop" the run ends after logging the next
        row (the state after the break), so the log shows the cable carrying nothing."""
        new = events[self._events_seen:]
        self._events_seen = len(events)
        if self.a.scenario.cables.on_break == "stop" and self._stop_reason is None:
            e = new[0]
            self.end_cause = ("cable", float(e["tension_N"]), int(e["cable"]))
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
        self.end_cause = (END_KINDS[code] if code in END_KINDS else "unknown", float(value), int(index))
        return False

    def run(self, progress=None) -> RunResult:
        start = time.perf_counter()
        # A diverging run overflows before the divergence check sees the NaN one step later; that check
        # is the report, so numpy's warnings would only repeat it on the terminal.
        with np.errstate(all="ignore"):
            while self.step():
                if progress is not None and self.k % PROGRESS_EVERY == 0:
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

