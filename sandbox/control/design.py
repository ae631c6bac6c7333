"""The gain-design rules of the geometric controllers: values the scenario may leave to a rule,
derived from the gains it does give and from the controller's own model.

- `lyapunov_matrix`: P_j of the translational error dynamics (Sec. IV-B), which Eqs. 9 and 11 and
  the dead zone read;
- `dead_zone_levels`: the Lyapunov levels below which the estimate and weight laws stop;
- `mass_rates`: eta_m per axis (Eq. 9);
- `network_rings`, `network_layout`: the RBF centres and widths (Eq. 5);
- `allocation_bounds`: the bounded allocation's tensions, cone and weights;
- `butterworth_biquad`: the indi law's low-pass (indi.py).

Each rule's evidence is in docs/results/reproduction.md. Everything here runs once, when a controller is
built; nothing is compiled.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.control import allocation
from sandbox.control.lyapunov import solve_lyapunov, translational_lambda
from sandbox.control.rbf import default_centers, default_widths, ring_centers, ring_for_gain

HORIZONTAL_ETA_M = 0.1  # the _cable groups' evidence: 0.03 diverged group B, 0.2 lost its ratio
RULE_WIDTH = 1.0  # the rule's ring widths: the lower end of the paper's b_k in [1, 2]


def lyapunov_matrix(pay, j: int) -> np.ndarray:
    """P_j from Lambda_j^T P_j + P_j Lambda_j = -Q_j (Sec. IV-B, Lambda_j of Eq. 20), axis j."""
    return solve_lyapunov(translational_lambda(pay.kp[j], pay.kd[j]), np.diag(pay.Q[j]))


def dead_zone_levels(cfg) -> tuple[np.ndarray, np.ndarray]:
    """(DZ_X, DZ_R) per axis: the Lyapunov levels of the errors an unmodelled acceleration leaves
    through the PD law (e = a0 / kp, e_dot = a0 / kd). Translational: E_xj^T P_j E_xj with
    a0 = adaptation.dead_zone_acceleration_mps2; rotational: kR0 e_R^2 + e_Omega^2 with
    a0 = adaptation.dead_zone_angular_acceleration_radps2 (first_level.outside_dead_zone)."""
    pay, ad = cfg.payload, cfg.adaptation
    level_x, level_R = np.zeros(3), np.zeros(3)
    for j in range(3):
        P = lyapunov_matrix(pay, j)
        e0, v0 = ad.dead_zone_acceleration_mps2 / pay.kp[j], ad.dead_zone_acceleration_mps2 / pay.kd[j]
        level_x[j] = P[0, 0] * e0 * e0 + P[1, 1] * v0 * v0
        r0, w0 = ad.dead_zone_angular_acceleration_radps2 / pay.kR, ad.dead_zone_angular_acceleration_radps2 / pay.kOmega
        level_R[j] = pay.kR * r0 * r0 + w0 * w0
    return level_x, level_R


def mass_rates(cfg, gravity: float) -> np.ndarray:
    """eta_m per axis: the scenario's (one value for all three axes, or three), or the rule.

    The rule keeps the horizontal axes at HORIZONTAL_ETA_M and derives the vertical one: near hover
    U_z = m_bar g, so Eq. 9 integrates E_z^T P B with the gain k = (m0' g)^2 / eta_z, which adds k P_22
    of stiffness to kp_z (like a network, network_rings); eta_z is the smallest value that keeps
    k P_22 <= adaptation.vertical_stiffness_fraction kp_z. Horizontally U_x carries no weight to learn
    from; a faster law there ratchets the estimate up on any error (docs/results/reproduction.md)."""
    ad, pay = cfg.adaptation, cfg.payload
    if ad.eta_m is not None:
        return np.broadcast_to(np.asarray(ad.eta_m, dtype=float), (3,)).copy()
    P = lyapunov_matrix(pay, 2)
    weight = cfg.reference.payload_mass_kg * gravity  # m0' g, with the controller model's g
    eta_z = weight ** 2 * P[1, 1] / (ad.vertical_stiffness_fraction * pay.kp[2])
    return np.array([HORIZONTAL_ETA_M, HORIZONTAL_ETA_M, eta_z])


def network_rings(cfg) -> tuple[tuple[list, list], tuple[list, list]]:
    """((centres, widths) translational, (centres, widths) rotational) by the centre rule.

    Near zero error hbar(x) ~ hbar(0), so a network with rate gamma integrates its drive with the
    gain k = gamma sum_k hbar_k(0)^2. Translational (drive E_x^T P B = P_12 e + P_22 e_dot): k P_22
    adds stiffness to kp and k P_12 puts an integral pole near k P_12 / kp; the rule keeps
    k P_22 <= f kp and k P_12 / kp <= f p_slow (p_slow the PD's slower pole). Rotational (drive
    e_Omega, so phi ~ k e_R): k adds stiffness to kR0; the rule keeps k <= f kR0. f is
    networks.stiffness_fraction_x / _R; the most restrictive axis sets each family's ring."""
    net, pay = cfg.networks, cfg.payload
    l = net.neurons
    radius_x = 0.0
    for j in range(3):
        P = lyapunov_matrix(pay, j)
        p12, p22 = P[0, 1], P[1, 1]
        disc = max(pay.kd[j] ** 2 - 4.0 * pay.kp[j], 0.0)
        slow = (pay.kd[j] - math.sqrt(disc)) / 2.0
        f = net.stiffness_fraction_x
        limit = min(f * pay.kp[j] / p22, f * slow * pay.kp[j] / p12)
        if net.gamma_x[j] > 0.0:
            radius_x = max(radius_x, ring_for_gain(l, RULE_WIDTH, limit / net.gamma_x[j]))
    radius_R = 0.0
    for j in range(3):
        if net.gamma_R[j] > 0.0:
            radius_R = max(radius_R, ring_for_gain(l, RULE_WIDTH, net.stiffness_fraction_R * pay.kR / net.gamma_R[j]))
    widths = [RULE_WIDTH] * l
    return (ring_centers(l, radius_x), widths), (ring_centers(l, radius_R), widths)


def network_layout(cfg) -> tuple[np.ndarray, np.ndarray]:
    """(centres (2, l, 2), widths (2, l)), rows [NET_X, NET_R]: the scenario's where it gives them,
    else the rule's rings (network_rings) or, with networks.layout: grid, the default grid. Explicit
    centres or widths given once serve both families (the paper gives one list)."""
    net = cfg.networks
    rule_x, rule_R = network_rings(cfg)
    if net.layout == "grid":
        rule_x = rule_R = (default_centers(net.neurons), default_widths(net.neurons))
    centers = net.centers if net.centers is not None else rule_x[0]
    widths = net.widths if net.widths is not None else rule_x[1]
    if net.rotational_centers is not None:
        centers_R = net.rotational_centers
    else:
        centers_R = centers if net.centers is not None else rule_R[0]
    if net.rotational_widths is not None:
        widths_R = net.rotational_widths
    else:
        widths_R = widths if net.widths is not None else rule_R[1]
    return np.array([centers, centers_R], dtype=float), np.array([widths, widths_R], dtype=float)


def allocation_bounds(alloc, model, reference_mass: float) -> np.ndarray:
    """The bounded allocation's parameters (allocation.py docstring) from the controller's model.

    t_min: a fraction of the static share m0' g / n of the controller's reference payload; t_max:
    the scenario's value or none (the thrust limit is enforced at the attitude level: a bound
    derived from it, 32.6 N here, made group B diverge at 8 s when it shifted the pull of the
    overloaded cable onto the others; docs/results/reproduction.md). Both act on the vertical component
    mu_z; the upper one as t_max cos(hover angle), so a cable at its hover angle may pull t_max."""
    n = model.rho.shape[0]
    bounds = np.zeros(allocation.N_BOUNDS)
    bounds[allocation.BOUNDED] = float(alloc.bounded)
    bounds[allocation.T_MIN] = alloc.min_tension_fraction * reference_mass * model.gravity / n
    theta = math.radians(alloc.max_cable_angle_deg)
    t_max = math.inf if alloc.max_tension_N is None else alloc.max_tension_N
    bounds[allocation.T_MAX_Z] = max(t_max * math.cos(math.radians(alloc.cable_angle_deg)), bounds[allocation.T_MIN])
    bounds[allocation.CONE_SLOPE] = math.tan(theta) * math.cos(math.pi / allocation.POLYGON_SIDES)
    radius = float(np.max(np.linalg.norm(model.rho, axis=1)))
    bounds[allocation.MOMENT_WEIGHT] = 1.0 / max(radius, 1e-3) ** 2
    bounds[allocation.VERTICAL_WEIGHT] = alloc.vertical_weight
    return bounds


def butterworth_biquad(cutoff_hz: float, dt: float) -> np.ndarray:
    """[b0, b1, b2, a1, a2] of the second-order Butterworth low-pass at cutoff_hz for the sample
    period dt, by the bilinear transform prewarped at the cut-off: H(z) = (b0 + b1 z^-1 + b2 z^-2) /
    (1 + a1 z^-1 + a2 z^-2), unit gain at zero frequency (docs/reference/indi.md)."""
    nyquist = 0.5 / dt
    if not 0.0 < cutoff_hz < nyquist:
        raise ValueError(f"the cut-off {cutoff_hz} Hz must lie in (0, {nyquist:g}) Hz, below half the control rate")
    k = math.tan(math.pi * cutoff_hz * dt)
    norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
    b0 = k * k * norm
    return np.array([b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - math.sqrt(2.0) * k + k * k) * norm])


def attitude_loop_margins(kR: float, kOmega: float, motor_tau_s: float, delay_s: float) -> tuple[float, float, float]:
    """(crossover rad/s, phase margin deg, gain margin dB) of one axis of the attitude loop

        L(s) = (kR + kOmega s) e^(-s delay) / (s^2 (1 + motor_tau s)),

    the loop the PD law's angular acceleration closes through a first-order motor lag and a pure
    delay. Under the indi law with its filters in step this is the whole loop, whatever the
    filter (docs/reference/indi.md); under the other laws it is the loop of an exact model. A
    negative phase margin is an unstable loop; the gain margin is inf when the phase never
    reaches -180 deg."""
    def gain(w: float) -> float:
        return math.hypot(kR, kOmega * w) / (w * w * math.hypot(1.0, motor_tau_s * w))

    def phase_above_minus_pi(w: float) -> float:  # arg L + pi, unwrapped
        return math.atan2(kOmega * w, kR) - w * delay_s - math.atan(motor_tau_s * w)

    def bisect(above, lo: float, hi: float) -> float:  # in log w, `above` true at lo and false at hi
        for _ in range(200):
            mid = math.sqrt(lo * hi)
            lo, hi = (mid, hi) if above(mid) else (lo, mid)
        return math.sqrt(lo * hi)

    crossover = bisect(lambda w: gain(w) > 1.0, 1e-3, 1e6)  # |L| falls monotonically in w
    phase_margin = math.degrees(phase_above_minus_pi(crossover))
    # the phase first reaches -180 deg past the peak of the lead kOmega s + kR gives
    grid = np.geomspace(1e-2, 1e6, 4000)
    peak = float(grid[int(np.argmax([phase_above_minus_pi(w) for w in grid]))])
    if phase_above_minus_pi(1e6) > 0.0:
        return crossover, phase_margin, math.inf
    w180 = bisect(lambda w: phase_above_minus_pi(w) > 0.0, peak, 1e6)
    return crossover, phase_margin, -20.0 * math.log10(gain(w180))
