"""`CableTransportParallelEnv`: PettingZoo's ParallelEnv with one agent per quadrotor, over one
CableTransportEnv (the same Runner, episode, seeds and reward; docs/guides/envs.md).

Agent "quad_i" acts on its own quadrotor: `wrench` [thrust, M_x, M_y, M_z] or `rotors` (its four
rotor speeds), normalised as in the single-agent env. It observes the payload (x0, v0, R0, Omega0),
the reference, its own quadrotor (x, v, R, Omega, q, omega of i) and, with tensions=True, its own
cable's tension: `agent_layout`. `state()` is the single-agent env's full observation, for a
centralised critic. The reward is the team's (every agent gets the env's reward), and all agents
end together. The `residual` action is one payload wrench for the whole team, so it has no
per-quadrotor form here: use CableTransportEnv for it.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
from pettingzoo import ParallelEnv

from sandbox.envs.cable_transport import CableTransportEnv
from sandbox.core.errors import ConfigError
from sandbox.core.layout import Layout
from sandbox.references import REFERENCE_LAYOUT

PAYLOAD_FIELDS = ("x0", "v0", "R0", "Omega0")
OWN_FIELDS = ("x", "v", "R", "Omega", "q", "omega")


def agent_layout(tensions: bool) -> Layout:
    """One agent's observation (quadrotor fields without the leading n axis)."""
    own = {"x": (3,), "v": (3,), "R": (3, 3), "Omega": (3,), "q": (3,), "omega": (3,)}
    fields = [(name, (3, 3) if name == "R0" else (3,)) for name in PAYLOAD_FIELDS] + list(REFERENCE_LAYOUT.fields)
    fields += [(name, own[name]) for name in OWN_FIELDS] + ([("tension", ())] if tensions else [])
    return Layout(fields)


class CableTransportParallelEnv(ParallelEnv):
    metadata = {"name": "sandbox_cable_transport_v0", "render_modes": []}

    def __init__(self, scenario="hover.yaml", *, action: str = "wrench", **kwargs):
        if action == "residual":
            raise ConfigError("action", "'residual' is one payload wrench for the whole team, not a per-quadrotor "
                              "action; allowed here: 'wrench', 'rotors' (or use CableTransportEnv)")
        if kwargs.get("observation", "flat") != "flat":
            raise ConfigError("observation", "each agent gets a flat Box (agent_layout); allowed here: 'flat'")
        self.env = CableTransportEnv(scenario, action=action, **kwargs)
        n = self.env.n
        self.possible_agents = [f"quad_{i}" for i in range(n)]
        self.agents: list[str] = []
        self.agent_layout = agent_layout(self.env.options.tensions)
        self._index = [self._indices(i) for i in range(n)]
        self._obs_space = gym.spaces.Box(-np.inf, np.inf, (self.agent_layout.size,), dtype=np.float64)
        self._act_space = gym.spaces.Box(-1.0, 1.0, (4,), dtype=np.float32)
        self.state_space = self.env.observation_space

    def _indices(self, i: int) -> np.ndarray:
        """Where agent i's observation entries sit in the env's flat observation."""
        full = self.env.observation_layout
        picks = []
        for name in PAYLOAD_FIELDS + tuple(name for name, _ in REFERENCE_LAYOUT.fields):
            picks.append(np.arange(full.slices[name][0].start, full.slices[name][0].stop))
        for name in OWN_FIELDS:
            sl, shape = full.slices[name]
            per = int(np.prod(shape[1:]))
            picks.append(sl.start + i * per + np.arange(per))
        if self.env.options.tensions:
            picks.append(np.array([full.slices["tension"][0].start + i]))
        return np.concatenate(picks)

    @functools.lru_cache(maxsize=None)  # noqa: B019 (the spaces are fixed: PettingZoo asks for the same object)
    def observation_space(self, agent):
        return self._obs_space

    @functools.lru_cache(maxsize=None)  # noqa: B019
    def action_space(self, agent):
        return self._act_space

    def _split(self, obs: np.ndarray) -> dict:
        self._state = obs
        return {agent: obs[self._index[i]] for i, agent in enumerate(self.possible_agents)}

    def reset(self, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.agents = list(self.possible_agents)
        return self._split(obs), {agent: dict(info) for agent in self.agents}

    def step(self, actions: dict):
        missing = [agent for agent in self.agents if agent not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}; every live agent acts each step")
        joint = np.concatenate([np.asarray(actions[agent], dtype=np.float64).reshape(4)
                                for agent in self.possible_agents])
        obs, reward, terminated, truncated, info = self.env.step(joint)
        agents = self.agents
        out = self._split(obs), {a: reward for a in agents}, {a: terminated for a in agents}, \
            {a: truncated for a in agents}, {a: dict(info) for a in agents}
        if terminated or truncated:
            self.agents = []
        return out

    def state(self) -> np.ndarray:
        return self._state.copy()

    @property
    def hover_actions(self) -> dict:
        """Each agent's action that commands its rest state (CableTransportEnv.hover_action)."""
        h = self.env.hover_action.reshape(-1, 4)
        return {agent: h[i].copy() for i, agent in enumerate(self.possible_agents)}

    def close(self):
        self.env.close()
