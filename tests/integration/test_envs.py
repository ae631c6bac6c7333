"""sandbox.envs: the Gymnasium environment is the same run as `sandbox run`, its observation is what
the controller reads, its actions mean what docs/guides/envs.md says, and its episodes are reproducible."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from sandbox.cli import main
from sandbox.config.load import load_scenario
from sandbox.envs import ENV_ID, CableTransportEnv
from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log

SHORT = {"duration_s": 0.3}  # 150 control steps: the circle's gusts and sensor noise already act
SENSING = {"sensing.model": "mocap_gyro", "estimation.model": "filter"}
RANDOMIZE = {"randomize": {"payload_mass_kg": [0.8, 1.6], "payload_inertia_scale": [0.7, 1.3],
                           "inertia_follows_mass": True, "cable_length_scale": [0.9, 1.1],
                           "disturbance_scale": [0.5, 3.0], "motor_time_constant_scale": [0.5, 4.0]},
             "actuation.model": "rotors"}
WALL_CLOCK = ("wall_s", "realtime_factor")  # the only metrics that depend on the machine
# The controller's model is a 0.1 kg payload and the plant's 6 kg, with no integral to find the
# difference: the quadrotors lift a sixtieth of the weight and the payload falls, whatever the gains.
# A payload the rotors cannot lift: 15 kg g = 147 N against 3 x 40 N of thrust (hover.yaml's URDF).
UNSTABLE = {"duration_s": 3.0, "payload.mass_kg": 15.0}


def episode(env, actions=None, seed=None):
    """Observations and rewards of one episode; actions(k) or zeros."""
    obs, info = env.reset(seed=seed)
    observations, rewards = [obs], []
    k = 0
    while True:
        action = np.zeros(env.action_space.shape) if actions is None else actions(k)
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        k += 1
        if terminated or truncated:
            return np.array(observations), np.array(rewards), info


@pytest.mark.parametrize("kwargs", [
    dict(),
    dict(action="wrench", observation="dict", tensions=True, overrides={**SHORT, **SENSING}),
    dict(action="rotors", action_repeat=5, overrides={**SHORT, "actuation.model": "rotors"}),
], ids=["residual-flat", "wrench-dict-sensing", "rotors-repeat"])
def test_gymnasium_env_checker_passes(kwargs):
    kwargs.setdefault("overrides", SHORT)
    env = gym.make(ENV_ID, scenario="circle.yaml", disable_env_checker=True, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("scenario, overrides", [("circle.yaml", {}), ("circle.yaml", SENSING),
                                                ("circle.yaml", RANDOMIZE), ("hover.yaml", UNSTABLE)],
                         ids=["ideal", "sensing", "randomized", "diverging"])
def test_zero_residual_reproduces_sandbox_run(scenario, overrides, tmp_path, capsys):
    """Log to 1e-12 and the same metrics as `sandbox run` with the episode's seed and the drawn values."""
    env = CableTransportEnv(scenario, overrides={**SHORT, **overrides}, record=True)
    _, _, info = episode(env, seed=7)  # completed or diverged: either way it must be sandbox run's episode
    env.save(tmp_path / "env")
    args = ["run", scenario, "--seed", "7", "--out", str(tmp_path / "run")]
    for field, value in {**SHORT, **overrides, **info["randomized"]}.items():
        if field != "randomize":
            args += ["--set", f"{field}={json.dumps(value)}"]
    if overrides is RANDOMIZE:
        assert set(info["randomized"]) == {"payload.mass_kg", "payload.inertia_kgm2", "cables.length_m",
                                           "disturbances.scale", "actuation.rotors.time_constant_up_s",
                                           "actuation.rotors.time_constant_down_s"}
    assert main(args) == (0 if info["status"] == "completed" else 1)
    ours, _ = read_log(tmp_path / "env" / "log.npz")
    theirs, _ = read_log(tmp_path / "run" / "log.npz")
    assert ours.keys() == theirs.keys() and len(ours["t"]) == len(theirs["t"]) > 10
    for name in theirs:
        np.testing.assert_allclose(ours[name], theirs[name], rtol=0, atol=1e-12, err_msg=name)
    m_env = json.loads((tmp_path / "env" / "metrics.json").read_text())
    m_run = json.loads((tmp_path / "run" / "metrics.json").read_text())
    for key in WALL_CLOCK:
        m_env.pop(key), m_run.pop(key)
    assert m_env == m_run


def test_the_same_seed_and_actions_give_the_same_episode_bit_for_bit():
    env = CableTransportEnv("circle.yaml", overrides={**SHORT, **SENSING, **RANDOMIZE}, action="wrench")
    rng = np.random.default_rng(3)
    actions = rng.uniform(-0.1, 0.1, (150, *env.action_space.shape)) + env.hover_action
    runs = [episode(env, lambda k: actions[k], seed=11) for _ in range(2)]
    first, second = runs
    np.testing.assert_array_equal(first[0], second[0])
    np.testing.assert_array_equal(first[1], second[1])
    assert first[2]["randomized"] == second[2]["randomized"]
    # Another seed draws another payload, and the sensor noise differs from the first step on.
    other = episode(env, lambda k: actions[k], seed=12)
    assert other[2]["randomized"]["payload.mass_kg"] != first[2]["randomized"]["payload.mass_kg"]
    assert not np.array_equal(other[0][0], first[0][0])
    # Unseeded resets after a seeded one continue one deterministic sequence of episode seeds.
    seeds = []
    for _ in range(2):
        env.reset(seed=5)
        seeds.append([env.reset()[1]["seed"] for _ in range(3)])
    assert seeds[0] == seeds[1] and len(set(seeds[0])) == 3
    env.close()


@pytest.mark.parametrize("overrides", [{}, SENSING], ids=["ideal", "sensing"])
def test_observation_is_what_the_controller_reads_then_the_reference_then_the_tensions(overrides):
    env = CableTransportEnv("circle.yaml", overrides={**SHORT, **overrides}, tensions=True, record=True)
    rng = np.random.default_rng(0)
    obs, _ = env.reset()
    observations = [obs]
    for _ in range(40):
        observations.append(env.step(rng.uniform(-1, 1, 6))[0])
    log = env.runner.log.channels()
    layout = env.observation_layout
    seen = "est_" if overrides else ""
    for k, o in enumerate(observations[:-1]):  # the last observation is of a step not yet run
        for name in ("x0", "v0", "R0", "Omega0", "x", "v", "R", "Omega", "q", "omega"):
            np.testing.assert_array_equal(layout.view(o, name), log[seen + name][k], err_msg=f"{name} at step {k}")
        for name in ("x0_ref", "v0_ref", "a0_ref", "R0_ref", "Omega0_ref", "Omega0_dot_ref", "j0_ref"):
            np.testing.assert_array_equal(layout.view(o, name), log[name][k], err_msg=f"{name} at step {k}")
        np.testing.assert_array_equal(layout.view(o, "tension"), log["tension"][k])  # the truth, even with sensing
    assert layout.size == (18 + 24 * 3) + 27 + 3
    if overrides:  # the estimate is not the truth: the test would not see a swap otherwise
        assert not np.array_equal(log["est_x0"][10], log["x0"][10])


def first_row(env, action):
    env.reset(seed=0)
    env.step(action)
    return env.runner.log.channels()


def test_actions_are_clipped_at_the_bounds_and_scaled_as_documented():
    env = CableTransportEnv("circle.yaml", overrides=SHORT, record=True)
    zero = first_row(env, np.zeros(6))["F_d"][0], first_row(env, np.zeros(6))["M_d"][0]
    ch = first_row(env, np.array([3.0, -7.0, 0.5, 1.0, -1.0, 0.0]))
    scale = env.residual_scale  # a quarter of the 1 kg reference weight; that force at |rho_i| = |(0.5, 0, 0.1)| m
    np.testing.assert_allclose(scale, [0.25 * 9.81] * 3 + [0.25 * 9.81 * np.hypot(0.5, 0.1)] * 3, rtol=1e-15)
    np.testing.assert_allclose(ch["F_d"][0] - zero[0], scale[:3] * [1.0, -1.0, 0.5], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ch["M_d"][0] - zero[1], scale[3:] * [1.0, -1.0, 0.0], rtol=0, atol=1e-12)

    wrench = CableTransportEnv("circle.yaml", overrides=SHORT, action="wrench", record=True)
    lo, hi, m_max = wrench.runner.a.actuator.limits() if wrench.runner else (None, None, None)
    big = np.tile([5.0, -5.0, 1.0, 2.0], 3)
    ch = first_row(wrench, big)
    lo, hi, m_max = wrench.runner.a.actuator.limits()
    np.testing.assert_array_equal(ch["thrust_cmd"][0], [hi] * 3)
    np.testing.assert_array_equal(ch["moment_cmd"][0], [[-m_max[0], m_max[1], m_max[2]]] * 3)
    np.testing.assert_array_equal(ch["thrust"][0], [hi] * 3)  # and the plant got it
    ch = first_row(wrench, -np.ones(12))
    np.testing.assert_array_equal(ch["thrust_cmd"][0], [lo] * 3)
    # The hover action commands the rest thrust (what the scenario's start holds still).
    ch = first_row(wrench, wrench.hover_action)
    np.testing.assert_allclose(ch["thrust_cmd"][0], wrench.runner.a.plant.rest_thrust, rtol=1e-6)

    rotors = CableTransportEnv("circle.yaml", overrides={**SHORT, "actuation.model": "rotors"}, action="rotors",
                               record=True)
    ch = first_row(rotors, np.tile([9.0, -9.0, 1.0, -1.0], 3))
    act = rotors.runner.a.actuator
    np.testing.assert_array_equal(ch["speed_cmd"][0], [[act.speed_max, act.speed_min] * 2] * 3)
    np.testing.assert_array_equal(act.commanded_speeds, ch["speed_cmd"][0])  # what the motors were told
    for e in (env, wrench, rotors):
        e.close()


def test_an_unstable_scenario_terminates_with_the_runners_reason_where_sandbox_run_stops(tmp_path):
    env = CableTransportEnv("hover.yaml", overrides=UNSTABLE)
    observations, rewards, info = episode(env)
    assert info["status"] == "diverged"
    assert "divergence.max_" in info["reason"]  # which bound goes first is the plant's business, not the env's
    args = ["run", "hover.yaml", "--out", str(tmp_path)]
    for field, value in UNSTABLE.items():
        args += ["--set", f"{field}={json.dumps(value)}"]
    assert main(args) == 1
    run = json.loads((tmp_path / "metrics.json").read_text())
    assert info["reason"] == run["reason"] and info["t"] == pytest.approx(run["t_end"], abs=0)
    assert len(rewards) == round(run["t_end"] * 500)  # the env step that caused it is the last one
    assert rewards[-1] == 0.0 and np.isfinite(observations).all()


def test_async_vector_env_with_two_workers_gives_the_sequential_trajectories():
    make = lambda: CableTransportEnv("circle.yaml", overrides={**SHORT, **SENSING})  # noqa: E731
    actions = np.random.default_rng(1).uniform(-1, 1, (60, 2, 6))
    vec = gym.vector.AsyncVectorEnv([make, make])
    try:
        obs, _ = vec.reset(seed=[21, 22])
        together = [obs]
        for a in actions:
            together.append(vec.step(a)[0])
    finally:
        vec.close()
    for i, seed in enumerate((21, 22)):
        env = make()
        alone = [env.reset(seed=seed)[0]] + [env.step(a[i])[0] for a in actions]
        np.testing.assert_array_equal(np.array(together)[:, i], np.array(alone))
        env.close()
    assert not np.array_equal(np.array(together)[5, 0], np.array(together)[5, 1])  # the seeds matter


@pytest.mark.parametrize("kwargs, field, text", [
    (dict(action="torque"), "action", "allowed: 'residual', 'wrench', 'rotors'"),
    (dict(action="rotors"), "action", "needs actuation.model 'rotors'"),
    (dict(reward={"position": -1.0}), "reward.position", "expected float >= 0.0, got -1.0"),
    (dict(overrides={"randomize.payload_mass_kg": [2.0, 1.0]}), "randomize.payload_mass_kg", "low <= high"),
    (dict(overrides={"randomize.motor_time_constant_scale": [1, 2]}), "randomize.motor_time_constant_scale",
     "needs actuation.model 'rotors'"),
])
def test_bad_options_are_one_line_errors_naming_the_field(kwargs, field, text):
    with pytest.raises(ConfigError) as err:
        CableTransportEnv("hover.yaml", **kwargs)
    assert err.value.field == field and text in err.value.message and "\n" not in str(err.value)


def test_randomize_ranges_are_validated_in_the_scenario_file(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("randomize: {cable_length_scale: [0.9, .inf]}\n")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    assert err.value.field == "randomize.cable_length_scale[1]"


def test_bench_env_prints_and_writes_the_step_rates(tmp_path, capsys):
    assert main(["bench", "--env", "--duration", "0.2", "--json", str(tmp_path / "bench.json")]) == 0
    figures = json.loads((tmp_path / "bench.json").read_text())
    assert figures["steps"] == 100 and figures["workers"] >= 1
    for key in ("runner_steps_per_s", "env_steps_per_s", "vector_env_steps_per_s"):
        assert np.isfinite(figures[key]) and figures[key] > 0.0, key
    assert figures["env_to_runner"] == pytest.approx(figures["env_steps_per_s"] / figures["runner_steps_per_s"])
    assert figures["vector_per_worker_steps_per_s"] * figures["workers"] == pytest.approx(figures["vector_env_steps_per_s"])
    out = capsys.readouterr().out
    assert f"{figures['env_steps_per_s']:8.0f} env steps/s" in out  # the printed figure is the file's
