"""Estimation errors of a run: the estimate against the truth, both logged in the state layout.

A pure function of two dicts of channels ({field name: (K, ...) array}, as `Layout.unpack` gives
them), so any saved log can be scored again. Angles are geodesic (the angle of R_true^T R_est, the
angle between q_true and q_est) and reported in degrees like sandbox.run.metrics; vector errors are
Euclidean norms per step (and per cable for q_i and omega_i), then RMS and max over all of them.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.conventions import rotation_angle


def _angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle (rad) between unit vectors over the last axis, atan2(|a x b|, a . b): exact near 0."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))


def estimation_series(truth: dict[str, np.ndarray], estimate: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per-step error values of each estimated quantity, {metric stem: values}: payload position
    (m), attitude (deg), velocity (m/s) and angular velocity (rad/s), the quadrotors' velocity (m/s)
    and attitude (deg), the cable direction (deg) and the cable rate |omega_i - omega_i_est| (rad/s).
    The stem carries the unit: "est_pos_m" gives the metrics est_pos_rms_m and est_pos_max_m."""
    t, e = truth, estimate
    return {
        "est_pos_m": np.linalg.norm(e["x0"] - t["x0"], axis=-1),
        "est_att_deg": np.rad2deg(rotation_angle(t["R0"], e["R0"])),
        "est_vel_mps": np.linalg.norm(e["v0"] - t["v0"], axis=-1),
        "est_Omega0_rad_s": np.linalg.norm(e["Omega0"] - t["Omega0"], axis=-1),
        "est_quad_vel_mps": np.linalg.norm(e["v"] - t["v"], axis=-1),
        "est_quad_att_deg": np.rad2deg(rotation_angle(t["R"], e["R"])),
        "est_cable_dir_deg": np.rad2deg(_angle_between(t["q"], e["q"])),
        "est_cable_rate_rad_s": np.linalg.norm(e["omega"] - t["omega"], axis=-1),
    }


def split_stem(stem: str) -> tuple[str, str]:
    """"est_pos_m" -> ("est_pos", "m"); "est_Omega0_rad_s" -> ("est_Omega0", "rad_s")."""
    for unit in ("rad_s", "mps", "deg", "m"):
        if stem.endswith("_" + unit):
            return stem[: -len(unit) - 1], unit
    raise ValueError(stem)


def estimation_errors(truth: dict[str, np.ndarray], estimate: dict[str, np.ndarray]) -> dict[str, float | None]:
    """RMS and max of each error of `estimation_series` over every step (and cable); a non-finite
    step is left out (None if all are)."""
    out: dict[str, float | None] = {}
    for stem, values in estimation_series(truth, estimate).items():
        name, unit = split_stem(stem)
        values = np.ravel(values)
        values = values[np.isfinite(values)]
        out[f"{name}_rms_{unit}"] = float(np.sqrt(np.mean(values**2))) if values.size else None
        out[f"{name}_max_{unit}"] = float(values.max()) if values.size else None
    return out
