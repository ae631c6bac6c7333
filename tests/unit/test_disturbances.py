"""Disturbance schema and sources: values, windows, noise statistics and determinism, shapes."""

import msgspec
import numpy as np
import pytest
import yaml

from sandbox.config.disturbance import DisturbanceConfig, NoiseTerm, SineTerm
from sandbox.disturbances import build_disturbances
from sandbox.core.errors import ConfigError

N_QUADS = 3


def load(text: str) -> DisturbanceConfig:
    return msgspec.convert(yaml.safe_load(text), DisturbanceConfig)


def build(text: str, seed: int = 1, n_quads: int = N_QUADS):
    return build_disturbances(load(text), n_quads, seed)


PAPER_YAML = """
payload_force:   # group B, world frame, N
  - "15 sin(sin(0.02t)t)+cos(0.5t)"
  - "15 sin(cos(0.04t+pi)t)+5cos(0.5t)"
  - "-25 sin(1.5t)+cos(0.5t)"
payload_moment:  # group C, payload body frame, N m: on body x from t = 5 s
  - [{type: expression, expr: "10 sin(t-5)", window: [5, .inf]}]
  - 0
  - 0
"""


def test_paper_disturbances_from_yaml():
    t = np.linspace(0.0, 30.0, 3001)
    d = build(PAPER_YAML).sample(t)
    expected_force = np.stack(
        [
            15 * np.sin(np.sin(0.02 * t) * t) + np.cos(0.5 * t),
            15 * np.sin(np.cos(0.04 * t + np.pi) * t) + 5 * np.cos(0.5 * t),
            -25 * np.sin(1.5 * t) + np.cos(0.5 * t),
        ],
        axis=-1,
    )
    np.testing.assert_allclose(d.payload_force, expected_force, rtol=0, atol=1e-12)
    expected_moment_x = np.where(t >= 5.0, 10 * np.sin(t - 5), 0.0)
    np.testing.assert_allclose(d.payload_moment[:, 0], expected_moment_x, rtol=0, atol=1e-12)
    assert not d.payload_moment[:, 1:].any()


def test_shapes_absent_channels_and_active_flags():
    source = build("quadrotor_moment: [0, 0, 0.5]\npayload_force: [0, 0, 0]")
    assert (source.active.payload_force, source.active.payload_moment) == (False, False)
    assert (source.active.quad_force, source.active.quad_moment) == (False, True)
    d = source.sample(np.arange(7) * 0.01)
    assert d.payload_force.shape == (7, 3) and d.payload_moment.shape == (7, 3)
    assert d.quad_force.shape == (7, N_QUADS, 3) and d.quad_moment.shape == (7, N_QUADS, 3)
    assert not d.payload_force.any() and not d.payload_moment.any() and not d.quad_force.any()
    np.testing.assert_array_equal(d.quad_moment[..., 2], 0.5)
    np.testing.assert_array_equal(d.quad_moment[..., :2], 0.0)
    empty = build_disturbances(DisturbanceConfig(), N_QUADS, seed=0).sample(np.array([0.0, 1.0]))
    assert empty.quad_force.shape == (2, N_QUADS, 3) and not empty.quad_force.any()


def test_sine_term_amplitude_frequency_phase_offset():
    source = build("""
payload_force:
  - [{type: sine, amplitude: 2.0, frequency_hz: 0.5, phase_rad: 0.3, offset: 1.5}]
  - [{type: sine, amplitude: 3.0, frequency_hz: 2.0}]
  - [{type: constant, value: 4}, {type: sine, amplitude: 1.0, frequency_hz: 0}]
""")
    t = np.array([0.0, 0.25, 0.5, 1.0, 1.7])
    f = source.sample(t).payload_force
    np.testing.assert_allclose(f[:, 0], 2.0 * np.sin(2 * np.pi * 0.5 * t + 0.3) + 1.5, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f[:, 1], 3.0 * np.sin(2 * np.pi * 2.0 * t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(f[:, 2], 4.0, rtol=0, atol=1e-12)  # sin(0) = 0 at 0 Hz without phase
    np.testing.assert_allclose(f[1, 0], 2.0 * np.sin(0.25 * np.pi + 0.3) + 1.5, rtol=0, atol=1e-12)


def test_window_is_zero_outside_and_unchanged_inside():
    t = np.linspace(0.0, 10.0, 1001)
    windowed = build("quadrotor_force: [[{type: sine, amplitude: 2, frequency_hz: 1, offset: 3, window: [2, 4.5]}], 0, 0]")
    plain = build("quadrotor_force: [[{type: sine, amplitude: 2, frequency_hz: 1, offset: 3}], 0, 0]")
    w, p = windowed.sample(t).quad_force[..., 0], plain.sample(t).quad_force[..., 0]
    inside = (t >= 2.0) & (t < 4.5)
    assert inside.sum() == 250
    np.testing.assert_array_equal(w[inside], p[inside])
    np.testing.assert_array_equal(w[~inside], 0.0)
    assert np.abs(p[~inside]).min() > 0.9  # the unwindowed term is non-zero there, so the check bites


def test_windowed_expression_is_only_evaluated_inside_its_window():
    d = build("payload_force: [[{type: expression, expr: 'log(t - 5)', window: [6, .inf]}], 0, 0]").sample(
        np.array([0.0, 5.0, 6.0, 8.0])
    )
    np.testing.assert_allclose(d.payload_force[:, 0], [0.0, 0.0, 0.0, np.log(3.0)], rtol=0, atol=1e-15)


NOISE_YAML = """
payload_force: [[{type: noise, std: 0.8, bandwidth_hz: 2.0}], 0, 0]
quadrotor_force: [0, [{type: noise, std: 1.5, bandwidth_hz: 5.0}], 0]
"""


def test_noise_standard_deviation_and_mean():
    # 15 %: the realisation is a finite sum of 32 sinusoids with random frequencies, so over a finite
    # window the slowest components (and the beat between close frequencies) are not averaged out and
    # the sample std wanders around the nominal value; in practice it is within a few percent.
    t = np.arange(0.0, 2000.0, 0.01)
    d = build(NOISE_YAML, seed=42).sample(t)
    assert abs(d.payload_force[:, 0].std() / 0.8 - 1.0) < 0.15
    assert abs(d.payload_force[:, 0].mean()) < 0.15 * 0.8
    for quad in range(N_QUADS):
        assert abs(d.quad_force[:, quad, 1].std() / 1.5 - 1.0) < 0.15
    # Band limit: nothing above bandwidth_hz in the spectrum (beyond leakage).
    spectrum = np.abs(np.fft.rfft(d.payload_force[:, 0]))
    frequencies = np.fft.rfftfreq(t.size, 0.01)
    assert spectrum[frequencies > 2.5].max() < 0.01 * spectrum.max()


def test_noise_is_deterministic_across_builds_and_block_splits():
    t = np.arange(0.0, 30.0, 0.01)
    first, second = build(NOISE_YAML, seed=7), build(NOISE_YAML, seed=7)
    whole = first.sample(t)
    again = second.sample(t)
    np.testing.assert_array_equal(whole.payload_force, again.payload_force)
    np.testing.assert_array_equal(whole.quad_force, again.quad_force)
    blocks = [first.sample(t[i : i + 997]) for i in range(0, t.size, 997)]  # uneven block split
    np.testing.assert_array_equal(np.concatenate([b.quad_force for b in blocks]), whole.quad_force)
    np.testing.assert_array_equal(np.concatenate([b.payload_force for b in blocks]), whole.payload_force)
    singles = np.concatenate([first.sample(t[i]).quad_force for i in range(0, 400)])
    np.testing.assert_array_equal(singles, whole.quad_force[:400])
    assert np.abs(whole.payload_force[:, 0]).max() > 0.5  # not trivially zero


def test_noise_differs_per_quadrotor_seed_and_seed_offset():
    t = np.arange(0.0, 200.0, 0.01)
    q = build(NOISE_YAML, seed=7).sample(t).quad_force[:, :, 1]
    correlation = np.corrcoef(q.T)
    assert np.abs(correlation[np.triu_indices(N_QUADS, 1)]).max() < 0.3
    other_seed = build(NOISE_YAML, seed=8).sample(t).quad_force[:, :, 1]
    assert np.abs(other_seed - q).max() > 1.0
    offset = build(NOISE_YAML.replace("bandwidth_hz: 5.0", "bandwidth_hz: 5.0, seed_offset: 1"), seed=7)
    assert np.abs(offset.sample(t).quad_force[:, :, 1] - q).max() > 1.0
    # Negative seeds are valid and distinct from their absolute value.
    minus = build(NOISE_YAML, seed=-7).sample(t).quad_force[:, :, 1]
    assert np.abs(minus - q).max() > 1.0


@pytest.mark.parametrize(
    "text, field",
    [
        ("payload_force: [[{type: constant, value: 1}, {type: expression, expr: 'sin(t'}], 0, 0]",
         "disturbances.payload_force[0][1].expr"),
        ("payload_force: [0, 0, 't.__class__']", "disturbances.payload_force[2]"),
        ("quadrotor_moment: [0, '__import__(1)', 0]", "disturbances.quadrotor_moment[1]"),
        ("payload_moment: [.nan, 0, 0]", "disturbances.payload_moment[0]"),
    ],
)
def test_build_errors_name_the_field(text, field):
    with pytest.raises(ConfigError) as info:
        build(text)
    assert info.value.field == field
    assert str(info.value).startswith(field + ": ") and "\n" not in str(info.value)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("payload_force: [[{type: constant, value: 1, window: [3, 2]}], 0, 0]", "window start_s must be less than end_s"),
        ("payload_force: [[{type: sine, amplitude: 1, frequency_hz: -1}], 0, 0]", "frequency_hz"),
        ("payload_force: [[{type: noise, std: -1}], 0, 0]", "std"),
        ("payload_force: [[{type: noise, std: 1, bandwidth_hz: 0}], 0, 0]", "bandwidth_hz"),
        ("payload_force: [[{type: noise, std: 1, seed_offset: 0.5}], 0, 0]", "seed_offset"),
        ("payload_force: [[{type: sine, amplitude: 1}], 0, 0]", "frequency_hz"),
        ("payload_force: [[{type: sine, amplitude: 1, frequency_hz: 1, phase: 1}], 0, 0]", "unknown field `phase`"),
        ("payload_force: [[{type: wind, speed: 1}], 0, 0]", "type"),
        ("payload_force: [0, 0]", "length 3"),
        ("payload_forces: [0, 0, 0]", "unknown field `payload_forces`"),
        ("payload_force: [[{type: constant, value: .inf}], 0, 0]", "value must be finite"),
    ],
)
def test_schema_rejects_bad_configs(text, fragment):
    with pytest.raises(msgspec.ValidationError) as info:
        load(text)
    assert fragment in str(info.value)
    assert "$.payload_force" in str(info.value) or "payload_forces" in fragment


def test_schema_parses_inf_window_and_defaults():
    cfg = load("quadrotor_force: [[{type: noise, std: 0.1, window: [1, .inf]}, {type: sine, amplitude: 1, frequency_hz: 2}], 0, 0]")
    noise, sine = cfg.quadrotor_force[0]
    assert noise == NoiseTerm(std=0.1, bandwidth_hz=2.0, seed_offset=0, window=(1.0, float("inf")))
    assert sine == SineTerm(amplitude=1.0, frequency_hz=2.0, phase_rad=0.0, offset=0.0, window=None)
    assert cfg.payload_force is None and cfg.quadrotor_force[1] == 0.0
