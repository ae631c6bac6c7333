"""Radial basis function networks 2-l-1 of the paper (Sec. III-A), compiled.

phi_bar^[j] = W_bar_j^T hbar(x_j)                          (Eq. 6)
hbar^[k](x) = exp(-|x - c_k|^2 / (2 b_k^2)),  k = 1..l     (Eq. 5)

One network per axis j; inputs are 2-vectors. The weights start at zero: no pre-training (Sec. I).
The paper gives neither centres nor widths (only b_k in [1, 2]); `default_centers`,
`default_widths` and the ring layouts are readings, documented in docs/results/reproduction.md.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit


@jit
def hidden_layer(x_a, x_b, centers, inv_two_b2):
    """Eq. 5: hbar^[k](x) = exp(-|x - c_k|^2 / (2 b_k^2)), k = 1..l, for the input x = (x_a, x_b)."""
    l = centers.shape[0]
    h = np.empty(l)
    for k in range(l):
        h[k] = math.exp(-((x_a - centers[k, 0]) ** 2 + (x_b - centers[k, 1]) ** 2) * inv_two_b2[k])
    return h


@jit
def network_output(w, h):
    """Eq. 6: phi_bar^[j] = W_bar_j^T hbar(x_j)."""
    s = 0.0
    for k in range(h.shape[0]):
        s += w[k] * h[k]
    return s


def default_centers(neurons: int) -> list[tuple[float, float]]:
    """Centres k (1, 1) spread symmetrically about 0, k = -(l-1)/2 .. (l-1)/2 (the paper does not
    give them: docs/reference/equations.md#a7-the-rbf-centres-and-widths-of-eq-5)."""
    half = (neurons - 1) / 2.0
    return [(k - half, k - half) for k in range(neurons)]


def default_widths(neurons: int) -> list[float]:
    """Widths evenly spread over the paper's b_k in [1, 2]."""
    if neurons == 1:
        return [1.5]
    return [1.0 + k / (neurons - 1) for k in range(neurons)]


def ring_centers(neurons: int, radius: float, start_deg: float = 45.0) -> list[tuple[float, float]]:
    """l centres evenly spaced on a circle: c_k = r (cos(start + 360 k / l), sin(start + 360 k / l))."""
    angles = np.deg2rad(start_deg + 360.0 * np.arange(neurons) / neurons)
    return [(float(radius * math.cos(a)), float(radius * math.sin(a))) for a in angles]


def ring_for_gain(neurons: int, width: float, gain: float) -> float:
    """The radius r of a ring of `neurons` centres of one `width` whose sum_k hbar_k(0)^2 =
    neurons exp(-r^2 / width^2) equals `gain` (0 when even centres at the origin give less)."""
    if gain >= neurons:
        return 0.0
    return width * math.sqrt(math.log(neurons / gain))


def gain_at_zero(centers, widths) -> float:
    """sum_k hbar_k(0)^2: near zero error a network with rate gamma adds gamma times this as an
    integral (translational) or stiffness (rotational) gain (docs/results/reproduction.md, the centre rule)."""
    return float(sum(math.exp(-(cx * cx + cy * cy) / (2.0 * b * b)) ** 2 for (cx, cy), b in zip(centers, widths)))
