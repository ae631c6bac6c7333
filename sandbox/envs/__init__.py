"""Learning environments over the sandbox's Runner (docs/guides/envs.md): `CableTransportEnv`
(gymnasium, registered as "sandbox/CableTransport-v0") and `CableTransportParallelEnv`
(PettingZoo, one agent per quadrotor). Needs the optional extra: pip install -e '.[rl]'."""

from __future__ import annotations

import gymnasium as gym

from sandbox.envs.cable_transport import CableTransportEnv, observation_layout

ENV_ID = "sandbox/CableTransport-v0"

if ENV_ID not in gym.registry:
    # No max_episode_steps: the env truncates at the scenario's duration itself.
    gym.register(ENV_ID, entry_point="sandbox.envs.cable_transport:CableTransportEnv")


def __getattr__(name):  # PettingZoo is imported only by those who use it
    if name == "CableTransportParallelEnv":
        from sandbox.envs.multi import CableTransportParallelEnv

        return CableTransportParallelEnv
    raise AttributeError(name)


__all__ = ["ENV_ID", "CableTransportEnv", "CableTransportParallelEnv", "observation_layout"]
