"""`CableTransportEnv`: a gymnasium.Env over the same Runner, plant, stages, disturbances and
metrics as every `sandbox run` (docs/guides/envs.md is the user's page).

One env step holds the action for `action_repeat` control steps of the Runner. Each episode is a
new assembly of the scenario (plant, controller, sources), with the episode's seed as the
scenario's `seed` and the `randomize:` draws as field overrides, so `sandbox run SCENARIO --seed S
--set ...` replays it. The observation after a step is what the controller reads at the next
control step (the estimate when sensing is on; the runner's observe phase, read once, keeps the run bit for bit the same),
followed by the reference of that step and, on request, the true cable tensions.

An episode ends where the Runner ends: `terminated` when it diverges (the runner's divergence
reasons) or stops (a broken cable with on_break: stop), `truncated` at the scenario's duration.
The Runner finds a divergence at the step after the one that caused it; the env looks at the state
each control step ends in with the runner's own check, and on a hit runs that next step at once,
so the episode ends on the step that caused it, with the runner's reason in `info["reason"]`.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from sandbox.run.assembly import assemble, attachment_points
from sandbox.config.load import find_scenario, load_scenario, read_yaml_mapping
from sandbox.control.geometric import GeometricController
from sandbox.control.registry import is_builtin
from sandbox.core.conventions import STANDARD_GRAVITY
from sandbox.envs.options import EnvOptions, parse_options
from sandbox.envs.randomize import draw_overrides
from sandbox.envs.reward import clip_action, step_costs
from sandbox.envs.stages import ActionCommand, SpeedDrivenRotors
from sandbox.core.errors import ConfigError
from sandbox.core.layout import Layout
from sandbox.references import REFERENCE_LAYOUT
from sandbox.run.runner import ExitStatus, Runner
from sandbox.run.kernels import divergence
from sandbox.core.state import state_layout

SEEN_FIELDS = ("x0", "v0", "R0", "Omega0", "x", "v", "R", "Omega", "q", "omega")  # state_layout minus tension, stretch
RESIDUAL_FRACTION = 0.25  # default residual scale: this fraction of the reference payload weight


def observation_layout(n: int, tensions: bool) -> Layout:
    """The flat observation: the state the controller reads, the reference, then the tensions."""
    state = state_layout(n)
    fields = [(name, state.slices[name][1]) for name in SEEN_FIELDS] + list(REFERENCE_LAYOUT.fields)
    return Layout(fields + ([("tension", (n,))] if tensions else []))


class CableTransportEnv(gym.Env):
    """Quadrotors carrying a cable-suspended payload, from any scenario file (docs/guides/envs.md).

    scenario: a YAML path (looked up as `sandbox run` does) or a mapping; controller, overrides:
    as for sandbox.api.make_runner. The other keyword arguments are sandbox.envs.options.EnvOptions
    (action residual | wrench | rotors, observation flat | dict, tensions, action_repeat, the
    residual scales, record, reward weights). Bad input raises ConfigError naming the field."""

    metadata = {"render_modes": []}

    def __init__(self, scenario="hover.yaml", *, controller: str | None = None, overrides: dict | None = None,
                 render_mode=None, **options):
        if render_mode is not None:
            raise ConfigError("render_mode", f"this environment draws nothing live (use `sandbox render` on a saved "
                              f"episode); allowed: None; got {render_mode!r}")
        self.options: EnvOptions = parse_options(options)
        # Read once: every episode is built from the same fields even if the file changes meanwhile.
        self._source = scenario if isinstance(scenario, dict) else read_yaml_mapping(find_scenario(scenario), "scenario")
        self._overrides = dict(overrides or {})
        if controller is not None:
            self._overrides["controller.name"] = controller
        self.scenario = load_scenario(self._source, self._overrides)  # the nominal scenario, checked once here
        s, opt = self.scenario, self.options
        self.n = n = s.quadrotors.count
        self._check_mode(s)
        self.observation_layout = observation_layout(n, opt.tensions)
        self._seen_size = state_layout(n).slices["omega"][0].stop
        self._action_shape = (6,) if opt.action == "residual" else (n, 4)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (math.prod(self._action_shape),), dtype=np.float32)
        if opt.observation == "flat":
            self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.observation_layout.size,), dtype=np.float64)
        else:
            self.observation_space = gym.spaces.Dict({name: gym.spaces.Box(-np.inf, np.inf, shape, dtype=np.float64)
                                                      for name, shape in self.observation_layout.fields})
        self.residual_scale = self._residual_scale(s)
        self.runner: Runner | None = None
        self.hover_action = np.zeros(self.action_space.shape, dtype=np.float32)
        self._started = False
        self._terms = np.zeros(4)
        self._action = np.zeros(self._action_shape)
        self._obs = np.zeros(self.observation_layout.size)
        self.episode_seed: int | None = None
        self.randomized: dict = {}

    # ------------------------------------------------------------------ set-up
    def _check_mode(self, s) -> None:
        mode = self.options.action
        if mode != "residual" and s.plant.type == "payload_only":
            raise ConfigError("action", f"'{mode}' commands the quadrotors; plant.type 'payload_only' has none "
                              "(allowed here: 'residual')")
        if mode == "rotors" and s.actuation.model != "rotors":
            raise ConfigError("action", "'rotors' needs actuation.model 'rotors' in the scenario (it has "
                              f"'{s.actuation.model}'); allowed here: 'residual', 'wrench'")

    def _residual_scale(self, s) -> np.ndarray:
        """[F (world, N) x3, M (payload body, N m) x3] per unit of action."""
        opt = self.options
        weight = RESIDUAL_FRACTION * s.controller.reference.payload_mass_kg * STANDARD_GRAVITY
        radius = float(np.max(np.linalg.norm(attachment_points(s), axis=1)))
        force = opt.residual_force_N if opt.residual_force_N is not None else weight
        moment = opt.residual_moment_Nm if opt.residual_moment_Nm is not None else weight * radius
        return np.array([force] * 3 + [moment] * 3)

    def _assemble(self, seed: int):
        drawn = draw_overrides(self.scenario, seed)
        s = load_scenario(self._source, {**self._overrides, "seed": seed, **drawn})
        a = assemble(s)
        mode = self.options.action
        if mode == "residual":
            if not is_builtin(s.controller.name):  # the geometric controllers take the residual (wrench_offset)
                a.plant.close()
                raise ConfigError("controller.name", f"'{s.controller.name}' takes no residual wrench; the "
                                  "residual action needs a geometric controller (baseline, adaptive_neuro)")
        else:
            a.controller = command = ActionCommand(self.n, speeds=mode == "rotors")
            if mode == "rotors":
                assert command.speeds is not None  # speeds=True
                a.actuator = SpeedDrivenRotors(a.actuator, command.speeds)
        return a, drawn

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is None and not self._started:
            seed = self.scenario.seed  # the first episode is the scenario's own run, as `sandbox run` gives it
        super().reset(seed=seed)
        self._started = True
        if seed is None:
            seed = int(self.np_random.integers(0, 2**31 - 1))
        self._close_run()
        a, self.randomized = self._assemble(seed)
        self.episode_seed = int(seed)
        self.runner = runner = Runner(a, log=self.options.record)
        d = a.scenario.divergence
        self._limits = (float(d.max_position_error_m), float(np.cos(np.deg2rad(d.max_attitude_error_deg))),
                        float(np.cos(np.deg2rad(d.max_tilt_deg))))
        layout = a.controller.telemetry_layout
        self._cmd_thrust = layout.view(a.controller.telemetry, "thrust_cmd")
        self._cmd_moment = layout.view(a.controller.telemetry, "moment_cmd")
        self._stop_on_break = a.scenario.cables.on_break == "stop"
        self._ended = False
        runner.observe()  # the state and the estimate of step 0: the runner's first step reads them
        self._truth = truth = runner.truth
        tension = state_layout(self.n).view(truth, "tension")
        self._tension_floor = self.options.reward.tension_floor_fraction * np.maximum(tension, 0.0)
        self._set_limits(a)
        self.hover_action = self._hover_action(a)
        return self._observe(), self._info()

    def step(self, action):
        if self.runner is None or self._ended:
            raise RuntimeError("step() after the episode ended: call reset() first")
        a = self._action
        flat = np.asarray(action).reshape(-1)
        if flat.size != a.size:
            raise ValueError(f"action: expected {a.size} numbers (action_space {self.action_space.shape}); got {flat.size}")
        clip_action(flat.astype(np.float64, copy=False), a)
        self._act(a)
        runner, w = self.runner, self.options.reward
        total, steps, terms, step_terms = 0.0, 0, np.zeros(4), self._terms
        with np.errstate(all="ignore"):  # a diverging plant overflows before the check reports it (runner.run)
            for _ in range(self.options.action_repeat):
                if not runner.step():
                    break
                runner.observe()
                truth, k = runner.truth, runner.k
                if self._stop_on_break and runner.plant.events:
                    runner.step()  # the runner logs the state after the break, then stops
                    break
                done = k >= runner.total_steps  # the state at the end of the last step: the runner checks no more
                if not done and divergence(truth, self._reference(k), self._cmd_thrust, self._cmd_moment,
                                           *self._limits)[0]:
                    runner.step()  # the runner's own check at the next step: its status and reason
                    break
                step_costs(truth, self._reference(k), a, self._tension_floor, self.n, step_terms)
                terms += step_terms
                reward = w.alive - float(step_terms @ self._weights)
                total += reward if w.floor is None else max(w.floor, reward)
                steps += 1
                if done:
                    runner.step()  # completed
                    break
        terminated = runner.status in (ExitStatus.DIVERGED, ExitStatus.STOPPED)
        truncated = runner.status is ExitStatus.COMPLETED
        self._ended = terminated or truncated
        reward = w.termination if terminated else (total / steps if steps else 0.0)
        info = self._info()
        info["reward_terms"] = dict(zip(("position", "attitude", "effort", "tension"), (terms / max(steps, 1)).tolist()))
        return self._observe(), float(reward), terminated, truncated, info

    def close(self):
        self._close_run()

    # ------------------------------------------------------------------ saving an episode
    def save(self, out_dir):
        """log.npz and metrics.json of the episode so far, exactly as `sandbox run` writes them
        (needs record=True). Returns the RunResult."""
        if self.runner is None or self.runner.log is None:
            raise ConfigError("record", "save() needs the episode's log: make the env with record=True")
        return self.runner.save(out_dir, extra_meta={"env": {"action": self.options.action,
                                                             "episode_seed": self.episode_seed,
                                                             "randomized": self.randomized}})

    # ------------------------------------------------------------------ internals
    def _close_run(self):
        if self.runner is not None:
            self.runner.close()
        self.runner = None

    def _set_limits(self, a) -> None:
        """The affine maps from [-1, 1] to the actuator's ranges (docs/guides/envs.md)."""
        lo, hi, m_max = a.actuator.limits()
        self._thrust_mid, self._thrust_half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        self._moment_max = np.array(m_max)
        if self.options.action == "rotors":
            w_lo, w_hi = a.actuator.speed_min, a.actuator.speed_max
            self._speed_mid, self._speed_half = 0.5 * (w_lo + w_hi), 0.5 * (w_hi - w_lo)
            self._A = a.actuator.A
        w = self.options.reward
        self._weights = np.array([w.position, w.attitude, w.effort, w.tension])

    @property
    def _run(self) -> Runner:
        """The episode's runner: reset() builds it, close() drops it."""
        if self.runner is None:
            raise RuntimeError("no episode: call reset() first")
        return self.runner

    def _act(self, a: np.ndarray) -> None:
        mode = self.options.action
        controller = self._run.controller
        if mode == "residual":
            assert isinstance(controller, GeometricController)  # _assemble accepts only the built-in ones
            np.multiply(a, self.residual_scale, out=controller.wrench_offset)
        elif mode == "wrench":
            self._cmd_thrust[:] = self._thrust_mid + self._thrust_half * a[:, 0]
            self._cmd_moment[:] = self._moment_max * a[:, 1:]
        else:
            assert isinstance(controller, ActionCommand) and controller.speeds is not None  # _assemble's
            speeds = controller.speeds
            speeds[:] = self._speed_mid + self._speed_half * a
            wrench = (speeds * speeds) @ self._A.T  # the steady wrench of these speeds, logged as the command
            self._cmd_thrust[:] = wrench[:, 0]
            self._cmd_moment[:] = wrench[:, 1:]

    def _hover_action(self, a) -> np.ndarray:
        """The action that commands the rest state (rest thrust, zero moment, or the rest rotor speeds)."""
        mode = self.options.action
        if mode == "residual":
            out = np.zeros(6)
        elif mode == "wrench":
            out = np.zeros((self.n, 4))
            out[:, 0] = (np.asarray(a.plant.rest_thrust) - self._thrust_mid) / self._thrust_half
        else:
            out = (a.actuator.rotor_speeds - self._speed_mid) / self._speed_half
        return out.reshape(-1).astype(np.float32)

    def _reference(self, k: int) -> np.ndarray:
        """The reference row of step k: the runner's own schedule (the same samples)."""
        return self._run.schedule.reference(k)

    def _observe(self):
        runner = self._run
        truth = self._truth
        k = runner.k
        seen = runner.observe()  # what the controller reads at step k, measured once
        obs = self._obs
        m = self._seen_size
        obs[:m] = seen[:m]
        obs[m:m + REFERENCE_LAYOUT.size] = self._reference(k)
        if self.options.tensions:
            obs[m + REFERENCE_LAYOUT.size:] = truth[m:m + self.n]
        out = obs.copy()
        if self._ended and not np.isfinite(out).all():
            out[~np.isfinite(out)] = 0.0  # a diverged state: keep the learner's arithmetic finite (docs/guides/envs.md)
        if self.options.observation == "dict":
            return {name: self.observation_layout.view(out, name).copy() for name, _ in self.observation_layout.fields}
        return out

    def _info(self) -> dict:
        r = self._run
        return {"t": r.t, "step": r.k, "status": r.status.value, "reason": r.reason, "seed": self.episode_seed,
                "randomized": dict(self.randomized)}
