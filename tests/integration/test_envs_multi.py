"""The PettingZoo ParallelEnv: one agent per quadrotor over the single-agent env's run."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from sandbox.envs import CableTransportParallelEnv
from sandbox.core.errors import ConfigError

SHORT = {"duration_s": 0.2}


def test_pettingzoo_parallel_api_test_passes():
    env = CableTransportParallelEnv("four_quads_uneven.yaml", overrides=SHORT, tensions=True)
    parallel_api_test(env, num_cycles=150)  # more cycles than the episode's 100 steps: it ends inside
    env.close()


def test_each_agent_sees_the_payload_the_reference_and_its_own_quadrotor_and_drives_only_it():
    env = CableTransportParallelEnv("four_quads_uneven.yaml", overrides=SHORT, tensions=True, record=True)
    obs, _ = env.reset(seed=3)
    actions = env.hover_actions
    actions["quad_2"] = np.array([1.0, 0.0, 0.0, 0.0])  # full thrust on quadrotor 2 alone
    obs, rewards, *_ = env.step(actions)
    full, agent = env.env.observation_layout, env.agent_layout
    state = env.state()
    for i, name in enumerate(env.possible_agents):
        o = obs[name]
        for field in ("x0", "R0", "x0_ref", "R0_ref", "j0_ref"):
            np.testing.assert_array_equal(agent.view(o, field), full.view(state, field))
        for field in ("x", "v", "R", "Omega", "q", "omega", "tension"):
            np.testing.assert_array_equal(agent.view(o, field), full.view(state, field)[i], err_msg=f"{name} {field}")
    assert len(set(rewards.values())) == 1  # the team's reward
    thrust = env.env.runner.log.channels()["thrust_cmd"][0]
    hi = env.env.runner.a.actuator.limits()[1]
    np.testing.assert_allclose(thrust, env.env.runner.a.plant.rest_thrust * (np.arange(4) != 2) + hi * (np.arange(4) == 2),
                               rtol=1e-6)
    env.close()


def test_the_team_residual_is_refused_with_the_modes_allowed():
    with pytest.raises(ConfigError) as err:
        CableTransportParallelEnv("hover.yaml", action="residual")
    assert err.value.field == "action" and "allowed here: 'wrench', 'rotors'" in err.value.message
