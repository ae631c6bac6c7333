"""What a picture of a run is made of: body sizes, cable colours, attachment points from a log.

One home for the geometry that the live web scene (web/scene.py), the offscreen video
(`sandbox render`) and the standalone HTML export (`sandbox export --html`) all draw, so the three
show the same bodies. Nothing here draws; everything is numpy.
"""

from __future__ import annotations

import re

import numpy as np

from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf

# Quadrotor as drawn (a picture, not the plant: the plant is a point mass with inertia). The arm is
# the URDF's centre-to-rotor distance (quad_arm_length), laid on the diagonals (an X frame).
QUAD_BODY_M = (0.12, 0.12, 0.05)
ROTOR_RADIUS_M = 0.06
ROTOR_DIRECTIONS = ((1, 1), (-1, 1), (-1, -1), (1, -1))  # body x-y signs of the four rotors
FRONT_ROTORS = 2  # the first two (+x side) are drawn red, so the heading shows

PAYLOAD_RGB = (200, 150, 60)
REFERENCE_RGB = (90, 140, 255)
TRAIL_RGB = (40, 40, 40)
SLACK = np.array([255, 0, 255], dtype=np.uint8)  # warning colour: cable tension <= 0 or slack
LOW, HIGH = np.array([60, 200, 80.0]), np.array([230, 60, 20.0])  # tension 0 -> 2 x hover share


def payload_box_size(scenario) -> tuple[float, float, float]:
    """The payload URDF's visual box (the picture shows what PyBullet simulates)."""
    try:
        text = resolve_urdf(scenario.payload.urdf, "payload.urdf").read_text()
        m = re.search(r'<box\s+size="([^"]+)"', text)
        if m:  # three sizes, or the fallback below (a malformed size is a display detail too)
            sx, sy, sz = (float(v) for v in m.group(1).split())
            return (sx, sy, sz)
    except Exception:  # a display detail: never stop a picture for it
        pass
    return (1.0, 1.0, 0.2)


def tension_scale(scenario) -> float:
    """Tension drawn fully red: twice each cable's share of the payload's weight (N)."""
    return 2.0 * scenario.payload.mass_kg * scenario.plant.gravity_mps2 / scenario.quadrotors.count


def tension_colors(tension: np.ndarray, scale: float, taut=None) -> np.ndarray:
    """(n, 2, 3) uint8: green (slack-ish) to red (high); magenta when tension <= 0 or the cable is
    slack (`taut` 0: a slack cable reads a tension of about 0 N, of either sign)."""
    frac = np.clip(np.asarray(tension, dtype=float) / max(scale, 1e-6), 0.0, 1.0)[:, None]
    rgb = (LOW + frac * (HIGH - LOW)).astype(np.uint8)
    rgb[~(np.asarray(tension) > 0.0)] = SLACK  # also NaN
    if taut is not None:
        rgb[np.asarray(taut) < 0.5] = SLACK
    return np.repeat(rgb[:, None, :], 2, axis=1)


def box_corners(size) -> np.ndarray:
    """(8, 3) corners of a box centred at the origin, corner j having signs of bits (x, y, z) of j."""
    half = np.asarray(size, dtype=float) / 2.0
    signs = np.array([[(j >> 0) & 1, (j >> 1) & 1, (j >> 2) & 1] for j in range(8)]) * 2 - 1
    return signs * half


BOX_FACES = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5))
BOX_EDGES = ((0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7))


def quad_arm_length(scenario) -> float:
    """The centre-to-rotor distance of the scenario's quadrotor URDF (its <sandbox_actuator>), so a
    replay or a video of a run draws the quadrotor that flew it, as the live scene does."""
    return float(read_quadrotor(resolve_urdf(scenario.quadrotors.urdf)).arm_length)


def rotor_offsets(arm_length: float) -> np.ndarray:
    """(4, 3) rotor centres in the quadrotor's body frame."""
    arm = arm_length / np.sqrt(2.0)
    return np.array([(sx * arm, sy * arm, 0.03) for sx, sy in ROTOR_DIRECTIONS])


def attachment_world(x0: np.ndarray, R0: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """World attachment points x0 + R0 rho_i: (..., 3) and (..., 3, 3) with rho (n, 3) -> (..., n, 3)."""
    return x0[..., None, :] + np.einsum("...jk,ik->...ij", R0, rho)


def cable_segments(x: np.ndarray, attach: np.ndarray, broken=None) -> np.ndarray:
    """(n, 2, 3) quadrotor -> attachment segments; a broken cable collapses to its quadrotor (not drawn)."""
    segments = np.stack([x, attach], axis=-2).astype(float)
    if broken is not None:
        gone = np.asarray(broken) > 0.5
        segments[gone, 1] = x[gone]
    return segments
