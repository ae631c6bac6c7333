"""Controller section of a scenario. Defaults are the paper's Section V values where it gives them;
the cable-level and quadrotor-level gains, which the paper does not give, are the ones the shared
feasibility study found stable (cable kq 100; attitude 2500 J and 100 J, about 50 rad/s), except the
cable damping kw: 20 there left the group A scenario marginal under small disturbances (it diverged
at 5.5 s when the quadrotor moments saturated); kw = 30 (damping ratio 1.5) does not saturate."""

from __future__ import annotations

from typing import Annotated, Any, Literal

import msgspec

from sandbox.config.types import NonNegativeFloat, PositiveFloat, PositiveVec3, Strict



class ReferenceModel(Strict, frozen=True):
    """The controller's own payload model m0', J0' (never the plant's true values)."""

    payload_mass_kg: PositiveFloat = 1.0
    payload_inertia_kgm2: PositiveVec3 = (0.125, 0.125, 1.0 / 6.0)


class PayloadGains(Strict, frozen=True):
    """First level, Eqs. 7-8, and the Q_j of the Lyapunov equation for P_j."""

    kp: PositiveVec3 = (20.0, 20.0, 1000.0)
    kd: PositiveVec3 = (10.0, 10.0, 200.0)
    kR: PositiveFloat = 20.0
    kOmega: PositiveFloat = 10.0
    # Diagonals of Q_1, Q_2, Q_3 (each 2x2 diagonal).
    Q: tuple[tuple[PositiveFloat, PositiveFloat], tuple[PositiveFloat, PositiveFloat],
             tuple[PositiveFloat, PositiveFloat]] = ((0.05, 0.05), (0.05, 0.05), (1.0, 1.0))
    # Eq. 8 as printed has no Omega x J Omega term; Lee 2018 has it. Off = the paper's reading.
    gyroscopic_compensation: bool = False


class IntegralGains(Strict, frozen=True):
    """Integral compensations, Eqs. 13-16."""

    enabled: bool = True
    h_x0: NonNegativeFloat = 1.0
    h_R0: NonNegativeFloat = 0.1
    h_xi: NonNegativeFloat = 0.1
    # No effect: c_q weights e_qi in a term of the Delta_bar_xi law that the (q_i q_i^T) projection
    # annihilates, so the code leaves the term out
    # (docs/reference/equations.md#a3-the-second-and-third-terms-of-eq-16). Accepted so that the paper's gain
    # list reads as a scenario.
    c_q: NonNegativeFloat = 0.01


class AllocationConfig(Strict, frozen=True):
    """Tension allocation (Eq. 3 plus an internal force; sandbox/control/allocation.py)."""

    # Hover angle of every cable from the vertical, set by an internal null-space force (Eq. 3 + N).
    # The system starts at rest in the equilibrium this allocation defines.
    cable_angle_deg: Annotated[float, msgspec.Meta(ge=0, lt=80)] = 30.0
    # Keep every commanded cable force inside bounds: the nominal answer when it is inside them,
    # the closest feasible wrench (a small QP) otherwise. Off = Eq. 3 unbounded, as Lee 2018.
    bounded: bool = True
    # Lower bound on each cable's vertical pull, as a fraction of the static share m0' g / n.
    min_tension_fraction: Annotated[float, msgspec.Meta(ge=0, le=1)] = 0.1
    # Upper bound on each cable's pull, N; None: none (the thrust limit acts at the attitude level).
    max_tension_N: PositiveFloat | None = None
    # Half-angle of the cone about the vertical that holds every commanded cable direction q_d.
    max_cable_angle_deg: Annotated[float, msgspec.Meta(gt=0, lt=90)] = 75.0
    # When the bounds are active, how much more a vertical force error counts than a horizontal one.
    vertical_weight: Annotated[float, msgspec.Meta(ge=1, le=1000)] = 1.0


class CableGains(Strict, frozen=True):
    """Cable direction control u_i_perp of Lee 2018 (Sec. IV-C)."""

    kq: PositiveFloat = 100.0
    kw: PositiveFloat = 30.0
    # Saturation of the direction correction -kq e_q - kw e_w as a vector, rad/s^2; 0 = none. The
    # default 5 (about g/2 of lateral acceleration asked of a quadrotor on a 1 m cable) keeps a light
    # payload's quadrotors from turning over when it is pushed: without it a steady 2 N push on
    # hover's 1 kg payload diverged the baseline in 2.1 s (docs/results/reproduction.md, the cable level).
    max_correction: NonNegativeFloat = 5.0
    # Fastest turn of the commanded cable direction q_d, rad/s; 0 = none (q_d follows mu_d at once).
    max_direction_rate: NonNegativeFloat = 0.0
    # Lee 2018's feed-forward of the desired cable rate omega_d: `none`, `difference` (the turn of q_d
    # in the last step).
    omega_feedforward: Literal["none", "difference"] = "none"


class IndiConfig(Strict, frozen=True):
    """The incremental law (`attitude.law: indi`; docs/reference/indi.md): M = M_f + J (alpha_d -
    alpha_f), where alpha_d is the tilt-prioritized law's angular acceleration, alpha_f the
    derivative of the body rates and M_f the moment the rotors give (from their measured speeds
    through the URDF's rotor layout), both through one low-pass filter so that they stay in step
    (Smeur, Chu & de Croon 2016)."""

    # Cut-off of the second-order Butterworth low-pass on the body rates and on the rotors' moment;
    # 12 Hz as Zeng et al. (CoRL 2025) match theirs: 20 Hz let the gyro's noise through to the
    # rotors (docs/reference/indi.md).
    filter_hz: Annotated[float, msgspec.Meta(gt=0, le=200)] = 12.0
    # The force observer: each quadrotor's thrust vector is corrected by the force across its cable
    # that its measured acceleration shows and its model does not (drag, a push). Off by default: on
    # the estimated state of the realistic stages it destabilizes the rotors' loop (docs/reference/indi.md).
    force: bool = False
    # Cut-off of the force observer's low-pass (on the velocity estimate and on the thrust vector):
    # lower than the law's, because a motion-capture correction steps the velocity estimate.
    force_filter_hz: Annotated[float, msgspec.Meta(gt=0, le=200)] = 5.0


class AttitudeGains(Strict, frozen=True):
    """Lee 2010 attitude control of each quadrotor. Moments are J_i * (-kR e_R - kOmega e_Omega),
    so these gains are in 1/s^2 and 1/s and the same numbers suit any quadrotor inertia."""

    kR: PositiveVec3 = (2500.0, 2500.0, 2500.0)
    kOmega: PositiveVec3 = (100.0, 100.0, 100.0)
    yaw_deg: float = 0.0
    # Lee 2010 tracks Omega_c; on: from a first difference of R_c at the control rate.
    rate_feedforward: bool = False
    # `lee`: Lee 2010 on SO(3). `tilt_prioritized`: Brescianini & D'Andrea 2018, tilt before yaw.
    # `indi`: the tilt-prioritized law's angular acceleration, reached incrementally (`indi` below).
    law: Literal["lee", "tilt_prioritized", "indi"] = "tilt_prioritized"
    indi: IndiConfig = IndiConfig()
    # Square-root shaping of large tilt/yaw errors (tilt_prioritized law): the fraction of the
    # actuator's angular acceleration M_max / J it plans to brake with; 0 = off (a plain PD law).
    brake_fraction: Annotated[float, msgspec.Meta(ge=0, le=1)] = 0.5
    # Fastest turn of the commanded thrust axis b3c, rad/s; 0 = none (b3c follows u at once).
    max_axis_rate: NonNegativeFloat = 0.0
    # How the controller fits its command into the actuator limits: `none` leaves it to the
    # actuators (which clip per axis), `per_axis` clips, `vector` keeps the roll-pitch direction.
    saturation: Literal["none", "per_axis", "vector"] = "vector"


class NetworkConfig(Strict, frozen=True):
    """RBF networks of the adaptive-neuro controller (Eqs. 4-6, 11-12). Centres and widths are not
    given in the paper (only b_k in [1, 2]). `layout: rule` (the default) puts each family's
    centres on a ring whose radius follows from the first level's gains, so that near zero error a
    network adds at most `stiffness_fraction` of the PD loop's own stiffness (docs/results/reproduction.md,
    "the centre rule"); `layout: grid` is the reading of docs/reference/equations.md#a7-the-rbf-centres-and-widths-of-eq-5,
    centres k (1, 1) about 0 with widths spread over [1, 2]. Explicit `centers` / `widths` override
    both."""

    translational: bool = True  # the three networks phi_bar_x
    rotational: bool = True  # the three networks phi_bar_R
    neurons: Annotated[int, msgspec.Meta(ge=1, le=100)] = 5
    layout: Literal["rule", "grid"] = "rule"
    # The rule's fractions: gamma_x sum hbar(0)^2 P_22 <= fraction kp (and the integral pole below the
    # PD's slow pole by the same fraction); gamma_R sum hbar(0)^2 <= fraction kR0.
    stiffness_fraction_x: Annotated[float, msgspec.Meta(gt=0, le=1)] = 0.1
    stiffness_fraction_R: Annotated[float, msgspec.Meta(gt=0, le=1)] = 0.1
    centers: list[tuple[float, float]] | None = None
    widths: list[PositiveFloat] | None = None
    gamma_x: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat] = (5000.0, 5000.0, 1000.0)
    gamma_R: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat] = (1500.0, 1500.0, 100.0)
    # Centres and widths of the rotational networks phi_bar_R only; None = the same as `centers` /
    # `widths` (the paper gives one c_k, b_k list; choosing the centres is not a deviation).
    rotational_centers: list[tuple[float, float]] | None = None
    rotational_widths: list[PositiveFloat] | None = None
    # Deviation (not in the paper): sigma-modification leakage on the weight laws, per axis,
    # W_bar_dot = gamma (s hbar - sigma W_bar) (Eqs. 11-12 plus -gamma sigma W_bar). 0 = the paper.
    # The default 1e-4 (a time constant 1 / (gamma sigma) of 2-100 s at the default gammas) bounds
    # the weights' drift in long runs (docs/results/reproduction.md, "Long runs").
    sigma_x: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat] = (1e-4, 1e-4, 1e-4)
    sigma_R: tuple[NonNegativeFloat, NonNegativeFloat, NonNegativeFloat] = (1e-4, 1e-4, 1e-4)

    def __post_init__(self):
        for name, values in (("centers", self.centers), ("widths", self.widths),
                             ("rotational_centers", self.rotational_centers),
                             ("rotational_widths", self.rotational_widths)):
            if values is not None and len(values) != self.neurons:
                raise ValueError(f"{name} needs {self.neurons} entries (networks.neurons); got {len(values)}")


class AdaptationConfig(Strict, frozen=True):
    """Adaptive laws of m0_bar and J0_bar (Eqs. 9-10). `bound: soft` is the paper's third branch (a
    decay at rate s m^2/eta above the maximum); `hard` also clips the estimate to [minimum, maximum]
    (docs/reference/equations.md#a4-the-upper-bound-of-eqs-9-and-10)."""

    enabled: bool = True
    # One value for the three axes, three values, or None: the rule of geometric.mass_rates.
    # (A list, not a tuple: msgspec 0.23 crashes the interpreter at garbage collection on a
    # `float | tuple[...]` field with a float default; a 6-line reproduction is in the git log.)
    eta_m: PositiveFloat | list[PositiveFloat] | None = None
    vertical_stiffness_fraction: Annotated[float, msgspec.Meta(gt=0, le=10)] = 0.5
    # `per_axis`: the paper's m0_bar^[j], one estimate per axis. `shared` (a deviation): one payload
    # mass, the vertical law's estimate, used on all three axes (the horizontal laws are dropped).
    mass_estimate: Literal["per_axis", "shared"] = "shared"
    eta_J: PositiveFloat = 1.0
    # Deviation (not in the paper): no adaptation while the errors are within what an unmodelled
    # acceleration of this size leaves through the PD law (geometric.py, first_level.outside_dead_zone).
    dead_zone: bool = True
    dead_zone_acceleration_mps2: Annotated[float, msgspec.Meta(gt=0, le=100)] = 2.0
    dead_zone_angular_acceleration_radps2: Annotated[float, msgspec.Meta(gt=0, le=100)] = 1.0
    # Deviation (not in the paper): no adaptation on a step after the allocation's bounds or the
    # attitude level's limits were active, when the commanded wrench was not delivered (first_level).
    freeze_when_saturated: bool = False
    # Deviation (not in the paper): the gate. No estimate or weight law moves while a cable pulls less
    # than gate_tension_fraction of its static share m0' g / n, or the allocation's bounds are active,
    # nor for gate_hold_s after (first_level.gate_closed).
    gate: bool = True
    gate_tension_fraction: Annotated[float, msgspec.Meta(ge=0, le=1)] = 0.3
    gate_hold_s: Annotated[float, msgspec.Meta(ge=0, le=60)] = 0.5
    # While the gate is closed the networks also keep their last output, instead of evaluating their
    # frozen weights at errors the model no longer explains. Off by default (docs/results/reproduction.md,
    # the ablation).
    gate_holds_output: bool = False
    # Deviation (not in the paper): pseudo-control hedging. The networks and estimate laws learn from
    # the error the achievable wrench leaves, not the part the allocation could not deliver
    # (first_level.hedged_errors). It changes nothing while the allocation's bounds stay inactive
    # (docs/results/reproduction.md, the ablation).
    hedging: bool = True
    s_m: NonNegativeFloat = 0.01
    s_J: NonNegativeFloat = 0.01
    m_max: PositiveFloat = 6.0
    J_max: PositiveVec3 = (0.75, 0.75, 1.0)
    bound: Literal["soft", "hard"] = "hard"
    m_min: PositiveFloat = 0.1
    J_min: PositiveVec3 = (0.01, 0.01, 0.01)

    def __post_init__(self):
        if isinstance(self.eta_m, list) and len(self.eta_m) != 3:
            raise ValueError(f"eta_m needs one value or 3 values (x, y, z); got {len(self.eta_m)}")

    # Deviation (not in the paper): sigma-modification leakage of the estimates toward the reference
    # model, m_bar_dot = (Eq. 9) - sigma_m (m_bar - m0'), J_bar_dot = (Eq. 10) - sigma_J (J_bar - J0')
    # (1/s). 0 = the paper. The default sigma_J 0.05 (20 s) keeps the inertia estimates off their
    # bounds in long runs (docs/results/reproduction.md, "Long runs").
    sigma_m: NonNegativeFloat = 0.0
    sigma_J: NonNegativeFloat = 0.05


class ControllerConfig(Strict, frozen=True):
    # A built-in (`baseline`, `adaptive_neuro`) or a declared or registered controller of your own,
    # by name or import path (sandbox/control/registry.py, docs/guides/your-controller.md).
    name: str = "baseline"
    # A controller of your own takes its settings here, validated by its Settings struct; the
    # built-ins take theirs from the sections below and refuse this one.
    settings: dict[str, Any] = {}
    reference: ReferenceModel = ReferenceModel()
    payload: PayloadGains = PayloadGains()
    integral: IntegralGains = IntegralGains()
    allocation: AllocationConfig = AllocationConfig()
    cable: CableGains = CableGains()
    attitude: AttitudeGains = AttitudeGains()
    networks: NetworkConfig = NetworkConfig()  # adaptive_neuro only
    adaptation: AdaptationConfig = AdaptationConfig()  # adaptive_neuro only
