"""Figures of merit computed from a run log (never from live objects), so any saved log can be
re-scored the same way."""

from __future__ import annotations

import numpy as np

from sandbox.conventions import rotation_angle


def attitude_error_deg(channels: dict[str, np.ndarray]) -> np.ndarray:
    """Geodesic angle between R0 and R0d at every step."""
    return np.rad2deg(rotation_angle(channels["R0_ref"], channels["R0"]))


def position_error_m(channels: dict[str, np.ndarray]) -> np.ndarray:
    return np.linalg.norm(channels["x0"] - channels["x0_ref"], axis=1)


def _finite(values: np.ndarray) -> np.ndarray:
    return values[np.isfinite(values)]


def _stat(values: np.ndarray, how) -> float | None:
    values = _finite(np.ravel(values))
    return float(how(values)) if values.size else None


def compute_metrics(channels: dict[str, np.ndarray]) -> dict:
    pos = position_error_m(channels)
    att = attitude_error_deg(channels)
    rms = lambda v: np.sqrt(np.mean(v**2))  # noqa: E731
    metrics = {
        "pos_rms_m": _stat(pos, rms),
        "pos_max_m": _stat(pos, np.max),
        "att_rms_deg": _stat(att, rms),
        "att_max_deg": _stat(att, np.max),
        "tension_min_N": _stat(channels["tension"], np.min),
        "tension_max_N": _stat(channels["tension"], np.max),
        "thrust_max_N": _stat(channels["thrust"], np.max),
        "cable_stretch_max_mm": _stat(np.abs(channels["stretch"]) * 1e3, np.max),
    }
    if "m_bar" in channels and len(channels["m_bar"]):
        # The paper's Fig. 3 bound: m_bar <= 6 kg and J_bar <= diag(0.75, 0.75, 1) throughout.
        metrics["m_bar_max_kg"] = _stat(channels["m_bar"], np.max)
        metrics["J_bar_max_kgm2"] = [_stat(channels["J_bar"][:, j], np.max) for j in range(3)]
    return metrics
