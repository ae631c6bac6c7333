"""Payload references: analytic derivatives against finite differences, and the physics of each shape.

Finite-difference tolerances: a central difference with step h has truncation error
h^2/6 * |f'''| and round-off about eps * |f| / h. With h = 1e-4 s and the test trajectories'
derivatives of order 10 (SI), that is ~2e-8 and ~1e-11, so 1e-6 leaves a 50x margin while a wrong
factor or sign in any derivative (errors of order 1) still fails. Sample times keep 2h away from the
instants where a higher derivative jumps (ramp or motion start/end), where the estimate is only O(h).
"""

import msgspec
import numpy as np
import pytest
import yaml

from sandbox.config.trajectory import TrajectoryConfig
from sandbox.core.conventions import hat, rotation_from_rpy
from sandbox.references import build_trajectory

H = 1e-4
FD_TOL = 1e-6

HOVER = """
type: hover
position_m: [0.5, -1.0, 1.5]
"""
MIN_JERK = """
type: min_jerk
start_m: [0.0, 0.0, 1.0]
goal_m: [2.0, -1.0, 1.5]
start_time_s: 1.0
duration_s: 4.0
"""
CIRCLE = """
type: circle
center_m: [1.0, 2.0, 1.2]
radius_m: 0.8
period_s: 5.0
start_time_s: 0.5
ramp_s: 2.0
"""
LISSAJOUS = """
type: lissajous
center_m: [0.0, 0.0, 1.0]
amplitude_m: [1.0, 0.5, 0.2]
period_s: 8.0
frequency_ratio: [1, 2, 3]
ramp_s: 3.0
attitude:
  base_rpy_deg: [10, -20, 30]
  axis: [1, 1, 0]
  amplitude_deg: 25
  period_s: 3.0
  start_time_s: 0.5
  ramp_s: 1.5
"""
# Instants where a higher derivative is discontinuous, per example.
KINKS = {HOVER: [], MIN_JERK: [1.0, 5.0], CIRCLE: [0.5, 2.5], LISSAJOUS: [0.0, 3.0, 0.5, 2.0]}


def load(text: str) -> TrajectoryConfig:
    return msgspec.convert(yaml.safe_load(text), TrajectoryConfig)


def times_away_from(kinks, t_end=12.0, n=3001):
    t = np.linspace(2 * H, t_end, n)
    for kink in kinks:
        t = t[np.abs(t - kink) > 2 * H]
    return t


def central_difference(traj, t, field):
    return (getattr(traj.sample(t + H), field) - getattr(traj.sample(t - H), field)) / (2 * H)


# --- translation derivatives -----------------------------------------------------------------------


@pytest.mark.parametrize("text", [HOVER, MIN_JERK, CIRCLE, LISSAJOUS], ids=["hover", "min_jerk", "circle", "lissajous"])
def test_translation_derivatives_match_finite_differences(text):
    traj = build_trajectory(load(text))
    t = times_away_from(KINKS[text])
    ref = traj.sample(t)
    for field, derivative in (("x", ref.v), ("v", ref.a), ("a", ref.j)):
        np.testing.assert_allclose(central_difference(traj, t, field), derivative, rtol=0, atol=FD_TOL, err_msg=field)
    # guard against a vacuous pass: the moving examples really move
    if text != HOVER:
        assert np.abs(ref.j).max() > 0.1


def test_hover_is_constant():
    ref = build_trajectory(load(HOVER)).sample(np.linspace(0, 5, 11))
    np.testing.assert_array_equal(ref.x, np.tile([0.5, -1.0, 1.5], (11, 1)))
    for field in (ref.v, ref.a, ref.j, ref.Omega, ref.Omega_dot):
        np.testing.assert_array_equal(field, 0.0)


# --- min jerk --------------------------------------------------------------------------------------


def test_min_jerk_boundaries_and_holds():
    traj = build_trajectory(load(MIN_JERK))
    start, goal = np.array([0.0, 0.0, 1.0]), np.array([2.0, -1.0, 1.5])
    ref = traj.sample(np.array([0.0, 1.0, 5.0, 9.0]))
    np.testing.assert_allclose(ref.x, [start, start, goal, goal], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ref.v, 0.0, atol=1e-12)
    np.testing.assert_allclose(ref.a, 0.0, atol=1e-12)
    np.testing.assert_array_equal(traj.initial_position(), start)


def test_min_jerk_peak_speed_is_1p875_distance_over_duration():
    traj = build_trajectory(load(MIN_JERK))
    distance, duration = np.linalg.norm([2.0, -1.0, 0.5]), 4.0
    expected = 1.875 * distance / duration
    speed_mid = np.linalg.norm(traj.sample(np.array([1.0 + duration / 2])).v[0])
    assert speed_mid == pytest.approx(expected, rel=1e-12)
    speeds = np.linalg.norm(traj.sample(np.linspace(0.0, 6.0, 6001)).v, axis=1)
    assert speeds.max() == pytest.approx(expected, rel=1e-12)


# --- circle ----------------------------------------------------------------------------------------


def test_circle_starts_at_rest_on_the_plus_x_point():
    traj = build_trajectory(load(CIRCLE))
    np.testing.assert_allclose(traj.initial_position(), [1.8, 2.0, 1.2], atol=1e-15)
    ref = traj.sample(np.array([0.0, 0.5]))  # before and at the start time
    for field in (ref.v, ref.a, ref.j):
        np.testing.assert_array_equal(field, 0.0)


def test_circle_after_ramp_has_constant_radius_and_speed():
    cfg = load(CIRCLE)
    t = np.linspace(2.5, 20.0, 500)
    ref = build_trajectory(cfg).sample(t)
    offset = ref.x - np.array(cfg.center_m)
    np.testing.assert_allclose(np.linalg.norm(offset[:, :2], axis=1), 0.8, rtol=1e-12)
    np.testing.assert_allclose(offset[:, 2], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(ref.v, axis=1), 2 * np.pi * 0.8 / 5.0, rtol=1e-12)
    # uniform motion: acceleration is purely centripetal, v^2 / r towards the center
    np.testing.assert_allclose(ref.a, -((2 * np.pi / 5.0) ** 2) * offset, atol=1e-12)
    # the smooth ramp costs exactly half the ramp time of phase: angle = w (t - start - ramp/2)
    angle = 2 * np.pi / 5.0 * (t - 0.5 - 1.0)
    np.testing.assert_allclose(offset[:, :2], 0.8 * np.stack([np.cos(angle), np.sin(angle)], 1), atol=1e-12)


def test_circle_is_continuous_across_ramp_end():
    traj = build_trajectory(load(CIRCLE))
    before, after = traj.sample(np.array([2.5 - 1e-9])), traj.sample(np.array([2.5 + 1e-9]))
    for field in ("x", "v", "a", "j"):
        # each quantity is C1 or better here, so a 2e-9 s gap changes it by O(1e-8)
        np.testing.assert_allclose(getattr(before, field), getattr(after, field), atol=1e-7, err_msg=field)


# --- lissajous -------------------------------------------------------------------------------------


def test_lissajous_starts_at_center_at_rest():
    ref = build_trajectory(load(LISSAJOUS)).sample(np.array([0.0]))
    np.testing.assert_array_equal(ref.x[0], [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(ref.v[0], 0.0)
    np.testing.assert_array_equal(ref.a[0], 0.0)


def test_lissajous_default_is_planar_figure_eight():
    cfg = msgspec.convert(
        {"type": "lissajous", "center_m": [0, 0, 1], "amplitude_m": [1, 0.5, 0.3], "period_s": 4.0, "ramp_s": 1.0},
        TrajectoryConfig,
    )
    t = np.linspace(1.0, 9.0, 801)
    ref = build_trajectory(cfg).sample(t)
    np.testing.assert_array_equal(ref.x[:, 2], 1.0)  # fz = 0: the amplitude in z does nothing
    phase = 2 * np.pi / 4.0 * (t - 0.5)
    np.testing.assert_allclose(ref.x[:, 0], np.sin(phase), atol=1e-12)
    np.testing.assert_allclose(ref.x[:, 1], 0.5 * np.sin(2 * phase), atol=1e-12)


# --- attitude --------------------------------------------------------------------------------------


def test_attitude_is_orthonormal_and_rates_match_finite_differences():
    traj = build_trajectory(load(LISSAJOUS))
    t = times_away_from(KINKS[LISSAJOUS])
    ref = traj.sample(t)
    np.testing.assert_allclose(np.swapaxes(ref.R, 1, 2) @ ref.R, np.broadcast_to(np.eye(3), ref.R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(ref.R), 1.0, atol=1e-12)
    # body-frame rates: R_dot = R [Omega]_x
    np.testing.assert_allclose(central_difference(traj, t, "R"), ref.R @ hat(ref.Omega), atol=FD_TOL)
    np.testing.assert_allclose(central_difference(traj, t, "Omega"), ref.Omega_dot, atol=FD_TOL)
    assert np.abs(ref.Omega).max() > 0.5  # 25 deg at 3 s period: peak rate ~0.9 rad/s


def test_attitude_rotates_about_the_normalised_body_axis():
    cfg = load(LISSAJOUS)
    np.testing.assert_allclose(cfg.attitude.axis, [2**-0.5, 2**-0.5, 0.0], rtol=1e-15)
    ref = build_trajectory(cfg).sample(np.array([0.0, 0.5, 4.0]))
    base = rotation_from_rpy(*np.deg2rad([10, -20, 30]))
    np.testing.assert_allclose(ref.R[:2], [base, base], atol=1e-15)  # at rest before its start time
    np.testing.assert_array_equal(ref.Omega[:2], 0.0)
    # the relative rotation base^T R keeps the axis fixed (the axis is an eigenvector)
    np.testing.assert_allclose(base.T @ ref.R[2] @ cfg.attitude.axis, cfg.attitude.axis, atol=1e-12)
    np.testing.assert_allclose(np.cross(ref.Omega[2], cfg.attitude.axis), 0.0, atol=1e-15)


def test_constant_attitude_profiles():
    identity = build_trajectory(load(CIRCLE)).sample(np.linspace(0, 10, 21))
    np.testing.assert_array_equal(identity.R, np.broadcast_to(np.eye(3), (21, 3, 3)))
    tilted_cfg = msgspec.convert({"type": "hover", "attitude": {"base_rpy_deg": [0, 0, 90]}}, TrajectoryConfig)
    tilted = build_trajectory(tilted_cfg).sample(np.linspace(0, 10, 21))
    np.testing.assert_allclose(tilted.R, np.broadcast_to(rotation_from_rpy(0, 0, np.pi / 2), (21, 3, 3)), atol=1e-15)
    for ref in (identity, tilted):
        np.testing.assert_array_equal(ref.Omega, 0.0)
        np.testing.assert_array_equal(ref.Omega_dot, 0.0)


# --- purity and vectorisation ----------------------------------------------------------------------


@pytest.mark.parametrize("text", [MIN_JERK, CIRCLE, LISSAJOUS], ids=["min_jerk", "circle", "lissajous"])
def test_sampling_is_pure_and_independent_of_blocking(text):
    traj = build_trajectory(load(text))
    t = np.arange(3000) * 0.004
    whole, again = traj.sample(t), traj.sample(t)
    blocks = [traj.sample(chunk) for chunk in np.array_split(t, [1000, 1007, 2000, 2999])]
    for field in ("x", "v", "a", "j", "R", "Omega", "Omega_dot"):
        np.testing.assert_array_equal(getattr(whole, field), getattr(again, field), err_msg=field)
        np.testing.assert_array_equal(getattr(whole, field), np.concatenate([getattr(b, field) for b in blocks]))


def test_sample_rejects_non_vector_times():
    with pytest.raises(ValueError, match="1-D"):
        build_trajectory(load(HOVER)).sample(np.zeros((2, 2)))


# --- config validation -----------------------------------------------------------------------------

GOOD_CIRCLE = {"type": "circle", "center_m": [0, 0, 1], "radius_m": 1.0, "period_s": 5.0}


@pytest.mark.parametrize(
    "change, path",
    [
        ({"radius_mm": 1.0}, "radius_mm"),  # unknown key
        ({"attitude": {"amplitude": 5}}, "`$.attitude`"),  # unknown nested key
        ({"radius_m": -1.0}, "`$.radius_m`"),
        ({"period_s": 0.0}, "`$.period_s`"),
        ({"ramp_s": -0.1}, "`$.ramp_s`"),
        ({"center_m": [0, 0]}, "`$.center_m`"),
        ({"center_m": [0, float("nan"), 1]}, "`$.center_m[1]`"),
        ({"type": "spiral"}, "`$.type`"),
        ({"attitude": {"axis": [0, 0, 0]}}, "`$.attitude`"),
        ({"attitude": {"period_s": -3}}, "`$.attitude.period_s`"),
    ],
)
def test_bad_config_names_the_field(change, path):
    with pytest.raises(msgspec.ValidationError) as error:
        msgspec.convert({**GOOD_CIRCLE, **change}, TrajectoryConfig)
    assert path in str(error.value)


def test_missing_required_field_is_named():
    with pytest.raises(msgspec.ValidationError, match="duration_s"):
        msgspec.convert({"type": "min_jerk", "start_m": [0, 0, 1], "goal_m": [1, 0, 1]}, TrajectoryConfig)


def test_a_bare_hover_holds_the_payload_level_at_rest_1_m_up():
    """`type: hover` and nothing else: what the payload is asked to do, not which numbers are declared."""
    ref = build_trajectory(msgspec.convert({"type": "hover"}, TrajectoryConfig)).sample(np.linspace(0.0, 30.0, 61))
    np.testing.assert_array_equal(ref.x, np.tile([0.0, 0.0, 1.0], (61, 1)))
    np.testing.assert_array_equal(ref.R, np.tile(np.eye(3), (61, 1, 1)))  # level, no attitude motion
    for field in (ref.v, ref.a, ref.j, ref.Omega, ref.Omega_dot):
        np.testing.assert_array_equal(field, 0.0)


def test_a_circle_with_only_its_required_fields_starts_at_once_from_rest_and_is_at_speed_after_2_s():
    """r = 1 m, T = 5 s: it leaves at t = 0 from rest (no step in velocity for the cables to carry),
    speeds up smoothly, and from t = 2 s on runs at 2 pi r / T, half a ramp of phase behind."""
    traj = build_trajectory(msgspec.convert(GOOD_CIRCLE, TrajectoryConfig))
    w = 2 * np.pi / 5.0
    start = traj.sample(np.array([0.0]))
    np.testing.assert_array_equal(start.v, 0.0)
    np.testing.assert_array_equal(start.a, 0.0)
    ramp = traj.sample(np.linspace(0.01, 1.99, 199))
    speed = np.linalg.norm(ramp.v, axis=1)
    assert speed[0] > 0.0 and np.all(np.diff(speed) > 0.0) and speed[-1] < w * 1.0  # moving at once, speeding up
    t = np.linspace(2.0, 12.0, 101)
    after = traj.sample(t)
    np.testing.assert_allclose(np.linalg.norm(after.v, axis=1), w * 1.0, rtol=1e-12)
    angle = w * (t - 1.0)
    np.testing.assert_allclose(after.x[:, :2], np.stack([np.cos(angle), np.sin(angle)], 1), atol=1e-12)
    np.testing.assert_array_equal(after.R, np.tile(np.eye(3), (101, 1, 1)))  # no attitude motion either
