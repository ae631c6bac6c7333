"""Tension allocation: from the payload wrench {F_d, M_d} to the desired cable forces mu_id.

mu_id is the force cable i must exert ON THE PAYLOAD (world frame). Eq. 3 of the paper is the
minimum-norm solution. For symmetric attachment points it gives vertical cables at hover, which
puts the quadrotors straight above the attachment points; to let cables hang at an angle we add
an internal force that lies in the null space of the allocation matrix, so F_d and M_d are
reproduced exactly whatever its size (Lee 2018 Sec. IV; shared notes, ambiguity 2).
"""

from __future__ import annotations

import numpy as np

from sandbox.control import vec3 as v3
from sandbox.conventions import hat


def allocation_matrix(rho: np.ndarray) -> np.ndarray:
    """P = [I ... I; [rho_1]x ... [rho_n]x], shape (6, 3n), mapping body-frame cable forces to the
    body-frame wrench [R0^T F; M] (Eq. 3)."""
    n = rho.shape[0]
    return np.vstack([np.tile(np.eye(3), n), np.hstack(list(hat(rho)))])


class TensionAllocator:
    def __init__(self, rho: np.ndarray, cable_angle_rad: float):
        self.rho = np.asarray(rho, dtype=float)
        self.n = self.rho.shape[0]
        p = allocation_matrix(self.rho)
        # Rank 5 for two cables (or collinear points): the pseudoinverse then gives the least-squares
        # wrench, and the moment about the line through the attachment points is not produced.
        self.full_rank = bool(np.linalg.matrix_rank(p) == 6)
        self.p_pinv = np.linalg.pinv(p)  # (3n, 6), Eq. 3's dagger
        self.null_projector = np.eye(3 * self.n) - self.p_pinv @ p
        # Outward horizontal (body x-y) unit directions of the attachment points; the internal force
        # pushes each cable outward so the quadrotors spread apart.
        radial = self.rho * np.array([1.0, 1.0, 0.0])
        norm = np.linalg.norm(radial, axis=1, keepdims=True)
        self.radial = np.divide(radial, norm, out=np.zeros_like(radial), where=norm > 1e-9)
        self.tan_angle = float(np.tan(cable_angle_rad))
        # The internal force for vertical shares z_i is N (tan * z_i * radial_i), linear in z: one matrix.
        embed = np.zeros((3 * self.n, self.n))
        for i in range(self.n):
            embed[3 * i: 3 * i + 3, i] = self.radial[i]
        self.internal_gain = self.tan_angle * self.null_projector @ embed  # (3n, n)

    def allocate(self, R0, F_d, M_d) -> list[tuple[float, float, float]]:
        """mu_id in the world frame, one 3-tuple per cable. R0 is given as 3 row lists."""
        wrench_body = np.array((*v3.mat_t_vec(R0, F_d), *M_d))
        mu_body = self.p_pinv @ wrench_body  # Eq. 3, minimum norm, stacked (3n,)
        if self.tan_angle != 0.0:
            # Internal force proportional to each cable's vertical share, so the hover cable angle is
            # the configured one for any payload mass; projected so that it adds no net wrench.
            mu_body = mu_body + self.internal_gain @ np.maximum(mu_body[2::3], 0.0)
        flat = mu_body.tolist()
        return [v3.mat_vec(R0, flat[3 * i: 3 * i + 3]) for i in range(self.n)]
