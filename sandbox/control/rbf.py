"""Radial basis function networks 2-l-1 of the paper (Sec. III-A).

phi_bar^[j] = W_bar_j^T hbar(x_j)                          (Eq. 7)
hbar^[k](x) = exp(-|x - c_k|^2 / (2 b_k^2)),  k = 1..l     (Eq. 6)

One network per axis j; inputs are 2-vectors. Plain floats: l is small (5 in the paper).
"""

from __future__ import annotations

import math


class RBFNetwork:
    def __init__(self, centers: list[tuple[float, float]], widths: list[float]):
        if len(centers) != len(widths):
            raise ValueError("one width per centre")
        self.centers = [(float(a), float(b)) for a, b in centers]
        self.inv_two_b2 = [1.0 / (2.0 * float(b) ** 2) for b in widths]
        self.weights = [0.0] * len(self.centers)  # W_bar_j, zero at start: no pre-training (Sec. I)

    def hidden(self, x0: float, x1: float) -> list[float]:
        """hbar(x) (Eq. 6)."""
        return [math.exp(-((x0 - c0) ** 2 + (x1 - c1) ** 2) * k)
                for (c0, c1), k in zip(self.centers, self.inv_two_b2)]

    @staticmethod
    def output(weights: list[float], hidden: list[float]) -> float:
        """W^T hbar (Eq. 7)."""
        return sum(w * h for w, h in zip(weights, hidden))

    def step_weights(self, rate_scale: float, hidden: list[float], dt: float, leak: float = 0.0) -> None:
        """Explicit Euler on W_bar_dot = rate_scale * hbar (Eqs. 12-13 with rate_scale = gamma * signal).

        leak > 0 (a deviation, sigma-modification): W_bar_dot = rate_scale * hbar - leak * W_bar, with
        leak = gamma * sigma (Eqs. 12-13 plus -gamma sigma W_bar). leak = 0 is the paper's law, computed
        exactly as before."""
        if leak == 0.0:
            self.weights = [w + dt * rate_scale * h for w, h in zip(self.weights, hidden)]  # Eqs. 12-13
        else:
            self.weights = [w + dt * (rate_scale * h - leak * w)
                            for w, h in zip(self.weights, hidden)]  # Eqs. 12-13 with sigma-modification


def default_centers(neurons: int) -> list[tuple[float, float]]:
    """Centres k (1, 1) spread symmetrically about 0, k = -(l-1)/2 .. (l-1)/2 (the shared notes'
    reading; the paper does not give them)."""
    half = (neurons - 1) / 2.0
    return [(k - half, k - half) for k in range(neurons)]


def default_widths(neurons: int) -> list[float]:
    """Widths evenly spread over the paper's b_k in [1, 2]."""
    if neurons == 1:
        return [1.5]
    return [1.0 + k / (neurons - 1) for k in range(neurons)]
