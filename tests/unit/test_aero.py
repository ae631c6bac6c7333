"""Aerodynamics and wind on their own: terminal velocity, rotor drag against RotorPy's expression,
the downwash jet's momentum, the Dryden spectrum of a long sample, frozen-field advection, gusts,
seeds, and compiled against uncompiled kernels."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from sandbox.aero import WindField
from sandbox.aero.drag import add_downwash, aero_step
from sandbox.aero.wind import wind_at
from sandbox.config.aero import WindConfig
from sandbox.config.load import convert
from tests.support.aero_cases import HUBS, K_F, aero, random_aero_inputs, realistic_model, rot_x, run_aero
from tests.support.paths import REPO

RHO, G = 1.225, 9.81


# ------------------------------------------------------------------------------ body drag
@pytest.mark.parametrize("body, updraft", [("payload", 0.0), ("quadrotor", 0.0), ("payload", 1.5)])
def test_falling_body_reaches_its_analytic_terminal_velocity(body, updraft):
    """m dv/dt = -m g + F_drag, integrated here (RK4, 1 ms) for 20 time constants. At terminal
    velocity the drag on the air-relative speed carries the weight: v_t = sqrt(2 m g / (rho C_D A))."""
    m = 1.0 if body == "payload" else 0.755
    # The quadrotor falls on its side (R = Rx(90 deg)): its body y axis is vertical, so A_y counts.
    R = np.eye(3) if body == "payload" else rot_x(math.pi / 2)
    cfg = {"payload": {"area_m2": [0.2, 0.2, 1.0], "drag_coefficient": [1.05, 1.05, 1.05]},
           "quadrotor": {"area_m2": [0.02, 0.05, 0.1], "drag_coefficient": [1.1, 0.9, 1.2]},
           "rotor_drag": {"enabled": False}}
    model = aero(aero_cfg=cfg, wind_cfg={"mean_mps": [0.0, 0.0, updraft]})
    cd_area = 1.05 * 1.0 if body == "payload" else 0.9 * 0.05
    v_terminal = math.sqrt(2 * m * G / (RHO * cd_area))
    far = np.array([[100.0, 0.0, 0.0]])  # the other body, out of the way

    def accel(v):
        zero, eye = np.zeros((1, 3)), np.eye(3)[None]
        if body == "payload":
            _, pw = model.step(0.0, np.zeros(3), v, R, far, zero, eye, zero, np.zeros(1))
            force = R @ pw[:3]
        else:
            qw, _ = model.step(0.0, far[0], np.zeros(3), np.eye(3), np.zeros((1, 3)), v[None], R[None], zero,
                               np.zeros(1))
            force = R @ qw[0, :3]
        return force / m - np.array([0, 0, G])

    v, dt = np.zeros(3), 1e-3
    for _ in range(int(20 * v_terminal / G / dt)):
        k1 = accel(v)
        k2 = accel(v + 0.5 * dt * k1)
        k3 = accel(v + 0.5 * dt * k2)
        k4 = accel(v + dt * k3)
        v = v + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    # air-relative terminal speed; over ground the updraft slows the fall by its own speed
    assert abs((updraft - v[2]) - v_terminal) / v_terminal < 0.01, (v, v_terminal)


# ------------------------------------------------------------------------------ rotor drag
def rotorpy_rotor_drag(v_body_air, omega_body, speeds, k_d, k_z):
    """The rotor-drag part of RotorPy's Multirotor.compute_body_wrench (spencerfolk/rotorpy,
    rotorpy/vehicles/multirotor.py), in its own vectorised form, as the reference."""
    def hat_map(s):  # RotorPy's: one (3, 3) per column of s.T, stacked as (3, 3, k)
        z = np.zeros(s.shape[0])
        return np.array([[z, -s[:, 2], s[:, 1]], [s[:, 2], z, -s[:, 0]], [-s[:, 1], s[:, 0], z]])
    local_airspeeds = v_body_air[:, np.newaxis] + hat_map(omega_body[None])[:, :, 0] @ HUBS.T
    H = -speeds * (np.diag([k_d, k_d, k_z]) @ local_airspeeds)
    M_force = -np.einsum("ijk, ik->j", hat_map(HUBS), H)
    return np.sum(H, axis=1), M_force


def test_rotor_drag_matches_rotorpy():
    rng = np.random.default_rng(2)
    model = aero(aero_cfg={"quadrotor": {"drag_coefficient": [0, 0, 0]}})
    for _ in range(20):
        angles = rng.uniform(-0.5, 0.5, 3)
        R = rot_x(angles[0]) @ np.array([[math.cos(angles[1]), 0, math.sin(angles[1])], [0, 1, 0],
                                         [-math.sin(angles[1]), 0, math.cos(angles[1])]])
        v, wind, Omega = rng.normal(0, 3, 3), rng.normal(0, 3, 3), rng.normal(0, 2, 3)
        speeds = rng.uniform(600, 1300, 4)
        model.wind_field.mean[:] = wind
        qw, _ = model.step(0.0, np.array([50.0, 0, 0]), np.zeros(3), np.eye(3), np.zeros((1, 3)), v[None],
                           R[None], Omega[None], np.zeros(1), speeds[None])
        force, moment = rotorpy_rotor_drag(R.T @ (v - wind), Omega, speeds, 1.19e-4, 2.32e-4)
        np.testing.assert_allclose(qw[0, :3], force, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(qw[0, 3:], moment, rtol=1e-12, atol=1e-15)


def test_wrench_actuator_rotor_drag_uses_equal_rotors_that_make_the_thrust():
    model = aero(aero_cfg={"quadrotor": {"drag_coefficient": [0, 0, 0]}}, wind_cfg={"mean_mps": [4.0, 0, 0]})
    thrust = 0.755 * G
    qw, _ = model.step(0.0, np.array([50.0, 0, 0]), np.zeros(3), np.eye(3), np.zeros((1, 3)), np.zeros((1, 3)),
                       np.eye(3)[None], np.zeros((1, 3)), np.array([thrust]))
    w = math.sqrt(thrust / (4 * K_F))
    np.testing.assert_allclose(qw[0, :3], [4 * w * 1.19e-4 * 4.0, 0, 0], rtol=1e-12)  # pushed downwind


# ------------------------------------------------------------------------------ downwash
def test_downwash_jet_carries_the_thrust_as_momentum_near_the_rotor():
    """Momentum theory: the wake's momentum flux rho * integral(u^2 dA) equals the thrust. Sum it
    over a plane below a hovering quadrotor (tilted, to check the jet follows -b3)."""
    T, radius = 20.0, 0.1
    area = 4 * math.pi * radius ** 2
    d0 = math.sqrt(2 * area / math.pi)
    R = rot_x(0.3)
    axis = -R[:, 2]
    x = np.array([[0.0, 0.0, 3.0]])
    e1 = np.cross(axis, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    for s, expected in ((0.5 * d0, 1.0), (30 * d0, 0.858)):
        h = 0.004 if s < 1 else 0.05
        grid = np.arange(-120, 121) * h
        gx, gy = np.meshgrid(grid, grid)
        points = x[0] + s * axis + gx.reshape(-1, 1) * e1 + gy.reshape(-1, 1) * e2
        air = np.zeros_like(points)
        add_downwash(x, R[None], np.array([T]), points, RHO, area, 5.8, 0.094, air, 0)
        along = air @ axis
        assert np.allclose(air, along[:, None] * axis, atol=1e-12)  # blowing along -b3 only
        flux = RHO * np.sum(along ** 2) * h * h
        assert abs(flux / T - expected) < 0.01, (s, flux / T)
    # Centre line in the core: U_0 = sqrt(2 T / (rho A)); nothing above the rotor; no self-wake.
    air = np.zeros((3, 3))
    targets = np.array([x[0], x[0] + 0.2 * axis, x[0] - 0.2 * axis])
    add_downwash(x, R[None], np.array([T]), targets, RHO, area, 5.8, 0.094, air, 1)
    np.testing.assert_allclose(air[1], math.sqrt(2 * T / (RHO * area)) * axis, rtol=1e-12)
    np.testing.assert_array_equal(air[[0, 2]], 0.0)


def test_downwash_pushes_a_payload_below_down():
    model = aero(aero_cfg={"downwash": {"enabled": True}, "rotor_drag": {"enabled": False}})
    _, pw = model.step(0.0, np.zeros(3), np.zeros(3), np.eye(3), np.array([[0.0, 0.0, 0.8]]), np.zeros((1, 3)),
                       np.eye(3)[None], np.zeros((1, 3)), np.array([15.0]))
    u0 = math.sqrt(2 * 15.0 / (RHO * 4 * math.pi * 0.01))
    np.testing.assert_allclose(pw[:3], [0, 0, -0.5 * RHO * 1.05 * 1.0 * u0 ** 2], rtol=1e-12)


# ------------------------------------------------------------------------------ Dryden turbulence
FT, KT = 0.3048, 1852 / 3600


def standard_parameters(h_m: float, w20_kt: float):
    """MIL-F-8785C low-altitude scales and intensities, written from the standard (h in ft)."""
    h = h_m / FT
    L_uv = h / (0.177 + 0.000823 * h) ** 1.2 * FT
    sigma_w = 0.1 * w20_kt * KT
    sigma_uv = sigma_w / (0.177 + 0.000823 * h) ** 0.4
    return [(L_uv, sigma_uv), (L_uv, sigma_uv), (h_m, sigma_w)]


def standard_band_power(axis, L, sigma, omega_a, omega_b):
    omega = np.geomspace(omega_a, omega_b, 4001)
    x = L * omega
    if axis == 0:
        phi = sigma ** 2 * 2 * L / math.pi / (1 + x ** 2)
    else:
        phi = sigma ** 2 * L / math.pi * (1 + 3 * x ** 2) / (1 + x ** 2) ** 2
    return np.trapezoid(phi, omega)


def welch(x, fs, segment):
    """One-sided PSD by Welch's method (Hann window, 50 % overlap)."""
    window = np.hanning(segment)
    step = segment // 2
    starts = range(0, x.size - segment + 1, step)
    spectra = [np.abs(np.fft.rfft(window * (x[s: s + segment] - x[s: s + segment].mean()))) ** 2 for s in starts]
    psd = np.mean(spectra, axis=0) / (fs * np.sum(window ** 2))
    psd[1:-1] *= 2
    return np.fft.rfftfreq(segment, 1 / fs), psd


def test_dryden_psd_matches_the_standard_per_octave():
    U, h, fs = 4.0, 2.0, 100.0
    wind = convert({"mean_mps": [0.0, U, 0.0], "turbulence": {"intensity": "light", "altitude_m": h}}, WindConfig)
    field = WindField(wind, seed=4, max_frequency_hz=25.0)
    n = 2 ** 19  # 87 min at 100 Hz
    t = np.arange(n) / fs
    samples = field.sample(t, np.zeros((n, 3))) - field.mean
    # axes: longitudinal is along the mean wind (+y here), lateral e3 x e_u = -x, vertical +z
    components = [samples[:, 1], -samples[:, 0], samples[:, 2]]
    L_max = max(L for L, _ in standard_parameters(h, 15))
    freqs, _ = welch(components[0], fs, 2 ** 16)
    df = freqs[1]
    checked = 0
    for axis, ((L, sigma), signal) in enumerate(zip(standard_parameters(h, 15), components)):
        _, psd = welch(signal, fs, 2 ** 16)
        for m in range(-6, 12):  # octaves [2^m, 2^(m+1)] / L_max of spatial frequency
            omega_a, omega_b = 2.0 ** m / L_max, 2.0 ** (m + 1) / L_max
            f_a, f_b = U * omega_a / (2 * math.pi), U * omega_b / (2 * math.pi)
            if f_a < 16 * df or f_b > 20.0:
                continue  # under 16 bins, or near the synthesis cut-off
            band = (freqs >= f_a) & (freqs < f_b)
            measured = np.sum(psd[band]) * df
            expected = standard_band_power(axis, L, sigma, omega_a, omega_b)
            assert abs(measured / expected - 1) < 0.10, (axis, m, measured / expected)
            checked += 1
    assert checked >= 3 * 8  # eight octaves or more per axis, across both corner frequencies


def test_turbulence_variance_and_altitude_scales():
    wind = convert({"mean_mps": [3.0, 0, 0], "turbulence": {"intensity": "moderate", "altitude_m": 10.0}}, WindConfig)
    field = WindField(wind, seed=1)
    for (L, sigma), got_L, got_sigma in zip(standard_parameters(10.0, 30), field.scales, field.intensities):
        assert got_L == pytest.approx(L, rel=1e-12) and got_sigma == pytest.approx(sigma, rel=1e-12)
    # the synthesised lines carry the spectrum's power from 2^-6 / L_u up: 98-99.5 % of sigma^2
    power = 0.5 * np.sum(field.lines[:, 1] ** 2, axis=1)
    assert np.all((power / field.intensities ** 2 > 0.98) & (power / field.intensities ** 2 < 1.0))


def test_same_seed_same_bits_other_seed_other_bits():
    cfg = convert({"mean_mps": [2.0, 1.0, 0], "turbulence": {"intensity": "light"}}, WindConfig)
    t = np.linspace(0, 30, 3001)
    points = np.random.default_rng(0).normal(0, 2, (t.size, 3))
    first = WindField(cfg, seed=7).sample(t, points)
    assert first.tobytes() == WindField(cfg, seed=7).sample(t, points).tobytes()
    assert not np.any(first == WindField(cfg, seed=8).sample(t, points))
    other = convert({"mean_mps": [2.0, 1.0, 0], "turbulence": {"intensity": "light", "seed_offset": 1}}, WindConfig)
    assert not np.any(first == WindField(other, seed=7).sample(t, points))


def test_frozen_turbulence_reaches_a_downwind_body_later():
    U = 3.0
    cfg = convert({"mean_mps": [U * 0.6, U * 0.8, 0], "turbulence": {"intensity": "moderate"}}, WindConfig)
    field = WindField(cfg, seed=3)
    e_u = np.array([0.6, 0.8, 0.0])
    t = np.linspace(5, 15, 1001)
    here = np.tile([0.3, -0.2, 1.5], (t.size, 1))
    upwind = field.sample(t, here)
    downwind = field.sample(t + 2.0 / U, here + 2.0 * e_u)  # 2 m downwind, 2/U s later: the same air
    np.testing.assert_allclose(downwind, upwind, rtol=0, atol=1e-12)
    across = field.sample(t, here + 1.0 * np.array([-0.8, 0.6, 0.0]) + [0, 0, 0.5])  # across the wind
    np.testing.assert_allclose(across, upwind, atol=1e-12)
    assert np.std(upwind[:, 2]) > 0.3  # it is turbulent at all


# ------------------------------------------------------------------------------ gusts
@pytest.mark.parametrize("shape, mean_factor", [("one_minus_cosine", 0.5), ("rectangle", 1.0), ("triangle", 0.5)])
def test_gust_shapes(shape, mean_factor):
    cfg = convert({"gusts": [{"start_s": 2.0, "duration_s": 4.0, "velocity_mps": [1.0, -2.0, 0.5],
                              "shape": shape}]}, WindConfig)
    field = WindField(cfg, seed=0)
    t = (np.arange(8000) + 0.5) / 1000.0  # midpoints over [0, 8) s
    w = field.sample(t, np.zeros((t.size, 3)))
    inside = (t >= 2) & (t < 6)
    np.testing.assert_array_equal(w[~inside], 0.0)
    np.testing.assert_allclose(w[inside].mean(axis=0), mean_factor * np.array([1.0, -2.0, 0.5]), rtol=1e-6)
    peak = field.sample(np.array([4.0]), np.zeros((1, 3)))[0]  # the middle of the gust
    np.testing.assert_allclose(peak, [1.0, -2.0, 0.5], rtol=1e-12)


# ------------------------------------------------------------------------------ compiled
def test_compiled_aero_kernels_match_the_python_source():
    """Each kernel's Python source (`.py_func`, the helpers it calls compiled) against the compiled
    kernel, on random states with every effect on; the subprocess test below runs all of it
    uncompiled."""
    for seed in range(4):
        inputs = random_aero_inputs(seed)
        model = realistic_model()
        fast = run_aero(model, inputs)
        wrench, air = np.empty((5, 6)), np.empty((2, 5, 3))
        state = [inputs[k] for k in ("t", "x", "v", "R", "Omega", "x0", "v0", "R0", "thrust", "rotor_speeds")]
        aero_step.py_func(*state, *model._args[:6], wrench, air)
        slow = np.concatenate([wrench[:4].ravel(), wrench[4], air[1].ravel()])
        np.testing.assert_allclose(fast, slow, rtol=1e-12, atol=1e-12 * np.abs(slow).max())
        f = model.wind_field
        for p in np.vstack([inputs["x"], inputs["x0"]]):
            np.testing.assert_allclose(wind_at(inputs["t"], *p, f.frame, f.speed, f.gusts, f.lines),
                                       wind_at.py_func(inputs["t"], *p, f.frame, f.speed, f.gusts, f.lines),
                                       rtol=1e-12, atol=1e-13)
        points = np.vstack([inputs["x"], inputs["x0"]])
        down_fast, down_slow = np.zeros((5, 3)), np.zeros((5, 3))
        add_downwash(inputs["x"], inputs["R"], inputs["thrust"], points, RHO, 0.1257, 5.8, 0.094, down_fast, 4)
        add_downwash.py_func(inputs["x"], inputs["R"], inputs["thrust"], points, RHO, 0.1257, 5.8, 0.094, down_slow, 4)
        np.testing.assert_allclose(down_fast, down_slow, rtol=1e-12, atol=1e-14)


_UNCOMPILED = """
import json, sys
sys.path.insert(0, {repo!r})
import tests.support.aero_cases as t
print(json.dumps(t.run_aero(t.realistic_model(), t.random_aero_inputs(0)).tolist()))
"""


def test_the_same_aero_source_runs_with_numba_disabled():
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(REPO)}
    result = subprocess.run([sys.executable, "-c", _UNCOMPILED.format(repo=str(REPO))], env=env, cwd=REPO,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    slow = np.array(json.loads(result.stdout))
    fast = run_aero(realistic_model(), random_aero_inputs(0))
    np.testing.assert_allclose(fast, slow, rtol=1e-12, atol=1e-12 * np.abs(slow).max())
