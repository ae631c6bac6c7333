"""Mixer: from the controller's (f, M) to four rotor speed commands, with prioritised saturation.

With u_j = w_j^2, rotor j at hub (x_j, y_j, z_j) with spin s_j (+1 counter-clockwise about +b3)
gives thrust k_f u_j along b3 and a drag torque -s_j k_m u_j about b3 (the reaction to the torque
that turns it counter-clockwise points clockwise). Summed over the rotors:

    [f, M_x, M_y, M_z]^T = A u,    A = [[k_f,      ...],      f   = sum k_f u_j
                                        [k_f y_j,  ...],      M_x = sum  y_j k_f u_j   (r_j x T_j b3)
                                        [-k_f x_j, ...],      M_y = sum -x_j k_f u_j
                                        [-s_j k_m, ...]]      M_z = sum -s_j k_m u_j

so u = B [f, M]^T with B = A^-1. Each u_j must lie in [u_lo, u_hi] = [w_min^2, w_max^2]. Write the
rotor command as u = f' b + alpha d + beta e, with b = B[:, 0] (pure thrust), d the roll/pitch part
and e the yaw part of B [0, M]. A request that fits is delivered exactly (alpha = beta = 1, f' = f).
One that does not gives way in this order of priority (docs/reference/actuation-and-wind.md):

- `thrust_first`: f' = f (clipped to what the rotors can make with no moment at all), then the
  largest tilt factor alpha <= 1, then the largest yaw factor beta <= 1;
- `tilt_first`: the largest alpha <= 1 for which some thrust fits, then the f' closest to f, then
  the largest beta <= 1 (PX4's mixer, too, lets thrust make room for roll and pitch).

Yaw always goes last, but it may keep a part of its request that relieves a saturated rotor:
alpha is maximised over every beta in [0, 1], so a request that fits only thanks to its yaw is
still delivered exactly. Shrinking roll and pitch by one factor keeps the tilt axis; yaw is never
pushed beyond its request. Each stage is a lexicographic maximum over a polygon in two unknowns
(at most 16 sides), so `_lexmax` tries every pair of sides: no iteration, no tuning.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit
from sandbox.actuation.layout import RotorLayout
from sandbox.core.errors import ConfigError

# Reported per quadrotor: which parts of the request the mixer had to give up.
THRUST, TILT, YAW = 0, 1, 2
# A rotor within this fraction of u_hi of a limit is reported at that limit.
LIMIT_TOLERANCE = 1e-9


def allocation_matrix(layout: RotorLayout, k_f: float, k_m: float) -> np.ndarray:
    """A (4, 4) with [f, M_x, M_y, M_z] = A u, u_j = w_j^2 (module docstring)."""
    x, y = layout.positions[:, 0], layout.positions[:, 1]
    return np.array([k_f * np.ones(4), k_f * y, -k_f * x, -layout.spin * k_m])


def mixer_matrix(allocation: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """B = A^-1, refusing layouts that cannot make every (f, M) or that need a negative u for pure
    thrust (the thrust column of B must be positive, or f alone could saturate one rotor low)."""
    if np.linalg.cond(allocation) > 1e12:
        raise ConfigError("urdf: sandbox_rotor", f"rotors {', '.join(names)} cannot make every thrust and "
                          "moment (the allocation is singular: check xyz and spin)")
    inverse = np.linalg.inv(allocation)
    if not (inverse[:, 0] > 0).all():
        raise ConfigError("urdf: sandbox_rotor", "pure thrust needs a negative rotor thrust on this layout "
                          "(place the rotors around the centre of mass)")
    return inverse


@jit
def _lexmax(cx, cy, r, count, x_lo, x_hi):
    """Largest x, then largest y, over {cx_k x + cy_k y <= r_k for k < count, x_lo <= x <= x_hi,
    0 <= y <= 1}, a convex polygon: its lexicographic maximum is a vertex, the meeting point of two
    sides. Returns (x, y), or (nan, nan) if the polygon is empty."""
    # The box as four more sides: x <= x_hi, -x <= -x_lo, y <= 1, -y <= 0.
    cx[count], cy[count], r[count] = 1.0, 0.0, x_hi
    cx[count + 1], cy[count + 1], r[count + 1] = -1.0, 0.0, -x_lo
    cx[count + 2], cy[count + 2], r[count + 2] = 0.0, 1.0, 1.0
    cx[count + 3], cy[count + 3], r[count + 3] = 0.0, -1.0, 0.0
    m = count + 4
    best_x, best_y = math.nan, math.nan
    for p in range(m):
        for q in range(p + 1, m):
            det = cx[p] * cy[q] - cx[q] * cy[p]
            if abs(det) <= 1e-12 * (abs(cx[p] * cy[q]) + abs(cx[q] * cy[p])):
                continue  # parallel sides do not meet
            x = (r[p] * cy[q] - r[q] * cy[p]) / det
            y = (cx[p] * r[q] - cx[q] * r[p]) / det
            tol = 1e-12 * (1.0 + abs(x))
            if not math.isnan(best_x) and (x < best_x - tol or (x <= best_x + tol and y <= best_y)):
                continue  # no better than the best vertex so far: skip the feasibility check
            inside = True
            for k in range(m):  # on every side's inner half-plane, up to round-off
                slack = r[k] - cx[k] * x - cy[k] * y
                if slack < -1e-9 * (abs(r[k]) + abs(cx[k] * x) + abs(cy[k] * y)):
                    inside = False
                    break
            if inside:
                best_x, best_y = x, y
    if math.isnan(best_x):
        return best_x, best_y
    return min(max(best_x, x_lo), x_hi), min(max(best_y, 0.0), 1.0)


@jit
def _box_rows(base, d, e, lo, hi, cx, cy, r):
    """Rows k = 0..7 of `_lexmax` for lo <= base_j + x d_j + y e_j <= hi, j = 0..3."""
    for j in range(4):
        cx[2 * j], cy[2 * j], r[2 * j] = d[j], e[j], hi - base[j]
        cx[2 * j + 1], cy[2 * j + 1], r[2 * j + 1] = -d[j], -e[j], base[j] - lo


@jit
def _pair_rows(b, d, e, lo, hi, cx, cy, r):
    """Rows k = 0..11 of `_lexmax` in (alpha, beta) for "some f' puts f' b + alpha d + beta e inside":
    max_j (lo - alpha d_j - beta e_j)/b_j <= min_k (hi - alpha d_k - beta e_k)/b_k, one row per
    pair j != k (b > 0): alpha (d_k/b_k - d_j/b_j) + beta (e_k/b_k - e_j/b_j) <= hi/b_k - lo/b_j."""
    row = 0
    for j in range(4):
        for k in range(4):
            if j != k:
                cx[row] = d[k] / b[k] - d[j] / b[j]
                cy[row] = e[k] / b[k] - e[j] / b[j]
                r[row] = hi / b[k] - lo / b[j]
                row += 1


@jit
def _interval(base, e, lo, hi):
    """[y_min, y_max]: the y in [0, 1] with lo <= base_j + y e_j <= hi for every j (empty if
    y_min > y_max; base + 0 e need not fit). A rotor that e leaves alone must fit as it is, up
    to round-off."""
    y_min, y_max = 0.0, 1.0
    tolerance = LIMIT_TOLERANCE * hi
    for j in range(4):
        if e[j] > 0.0:
            y_min = max(y_min, (lo - base[j]) / e[j])
            y_max = min(y_max, (hi - base[j]) / e[j])
        elif e[j] < 0.0:
            y_min = max(y_min, (hi - base[j]) / e[j])
            y_max = min(y_max, (lo - base[j]) / e[j])
        elif not lo - tolerance <= base[j] <= hi + tolerance:
            return 1.0, 0.0
    return y_min, y_max


@jit
def mix(f, M, B, u_lo, u_hi, tilt_first, w_cmd, reduced, limit):
    """Rotor speed commands for n quadrotors. Inputs: f (n,) N, M (n, 3) N m body frame, B (4, 4)
    = A^-1, u_lo/u_hi the squared speed limits, tilt_first the desaturation order. Outputs, written
    in place: w_cmd (n, 4) rad/s; reduced (n, 3) bool, True where thrust / tilt / yaw was given
    up; limit (n, 4) int8, +1 for a rotor at its top speed, -1 at its bottom speed, 0 between."""
    n = f.shape[0]
    b = B[:, 0].copy()  # u per newton of collective thrust
    d = np.empty(4)  # roll/pitch part of u
    e = np.empty(4)  # yaw part of u
    u = np.empty(4)
    cx, cy, r = np.empty(16), np.empty(16), np.empty(16)  # sides of the polygons
    f_top = u_hi / b.max()  # the most thrust the rotors make with no moment
    f_bottom = u_lo / b.min()
    f_tolerance = LIMIT_TOLERANCE * f_top
    for i in range(n):
        for j in range(4):
            d[j] = B[j, 1] * M[i, 0] + B[j, 2] * M[i, 1]
            e[j] = B[j, 3] * M[i, 2]
            u[j] = f[i] * b[j] + d[j] + e[j]
        thrust, alpha, beta = f[i], 1.0, 1.0
        fits = True
        for j in range(4):
            fits = fits and u_lo <= u[j] <= u_hi
        if not fits:  # does thrust and tilt fit with less yaw? (the cheap, common case)
            for j in range(4):
                u[j] = thrust * b[j] + d[j]
            y_min, y_max = _interval(u, e, u_lo, u_hi)
            if y_min <= y_max:
                fits, beta = True, y_max
        if not fits and not tilt_first:
            thrust = min(max(thrust, f_bottom), f_top)
            for j in range(4):
                u[j] = thrust * b[j]
            _box_rows(u, d, e, u_lo, u_hi, cx, cy, r)
            alpha, beta = _lexmax(cx, cy, r, 8, 0.0, 1.0)
            if math.isnan(alpha):  # at a thrust limit only (0, 0) fits, and round-off can lose it
                alpha, beta = 0.0, 0.0
        elif not fits:
            _pair_rows(b, d, e, u_lo, u_hi, cx, cy, r)
            alpha = _lexmax(cx, cy, r, 12, 0.0, 1.0)[0]
            # The thrusts that fit with this alpha and some beta: [low, high] (x = f', then x = -f').
            for j in range(4):
                u[j] = alpha * d[j]
            _box_rows(u, b, e, u_lo, u_hi, cx, cy, r)
            high, beta_high = _lexmax(cx, cy, r, 8, -10.0 * f_top, 10.0 * f_top)
            for j in range(4):
                u[j] = -b[j]
            _box_rows(alpha * d, u, e, u_lo, u_hi, cx, cy, r)
            low, beta_low = _lexmax(cx, cy, r, 8, -10.0 * f_top, 10.0 * f_top)
            low = -low
            if thrust > high + f_tolerance:
                thrust, beta = high, beta_high
            elif thrust < low - f_tolerance:
                thrust, beta = low, beta_low
            else:
                for j in range(4):
                    u[j] = thrust * b[j] + alpha * d[j]
                beta = max(_interval(u, e, u_lo, u_hi)[1], 0.0)
        reduced[i, THRUST] = abs(thrust - f[i]) > f_tolerance or math.isnan(f[i])
        # a part that was not asked for (zero) is not reported as given up
        reduced[i, TILT] = alpha < 1.0 - LIMIT_TOLERANCE and (M[i, 0] != 0.0 or M[i, 1] != 0.0)
        reduced[i, YAW] = beta < 1.0 - LIMIT_TOLERANCE and M[i, 2] != 0.0
        tolerance = LIMIT_TOLERANCE * u_hi
        for j in range(4):
            # clip only round-off: every stage above kept u inside [u_lo, u_hi]
            uj = min(max(thrust * b[j] + alpha * d[j] + beta * e[j], u_lo), u_hi)
            w_cmd[i, j] = math.sqrt(uj)
            limit[i, j] = 1 if uj >= u_hi - tolerance else (-1 if uj <= u_lo + tolerance else 0)
