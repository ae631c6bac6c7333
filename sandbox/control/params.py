"""The geometric controllers' parameters, packed from the scenario into the arrays the compiled
pipeline (geometric.control_step) reads.

- `params`: one float array holding each level's scalar parameters as one block, in the order
  first level, cable, attitude, allocation; a block's start is `*_AT` below, its entries are named
  in the level's module (first_level.KR0, cable.KQ, ...);
- `p3` (first_level.N_VECTORS, 3): the first level's per-axis parameters;
- `quad` (n, attitude.N_QUAD_PARAMS): each quadrotor's row for the attitude level;
- the network centres and inverse widths, and the allocation's matrices.

The rules that derive values the scenario leaves open are in design.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sandbox.control import allocation, attitude, cable, first_level, indi
from sandbox.control.design import (allocation_bounds, butterworth_biquad, dead_zone_levels, lyapunov_matrix,
                                    mass_rates, network_layout)
from sandbox.control.first_level import (ADAPT_ON, DEAD_ZONE_ON, DZ_R, DZ_X, ETA_J, ETA_M, FREEZE_SATURATED,
                                         G, GAMMA_R, GAMMA_X, GATE_HOLD, GATE_HOLDS_OUTPUT, GATE_ON,
                                         GATE_TENSION, GYROSCOPIC, HARD_BOUND, HEDGE_ON, H_R0, H_X0, H_XI,
                                         INTEGRAL_ON, J_MAX, J_MIN, J_REF, KD, KOMEGA0, KP, KR0, M_MAX,
                                         M_MIN, M_REF, NETS_R_ON, NETS_X_ON, N_VECTORS, P11, PB_E, PB_V,
                                         SHARED_MASS, SIGMA_J, SIGMA_M, SIGMA_R, SIGMA_X, S_J, S_M)
from sandbox.control.slots import Slots

# ---- the levels' blocks in the one parameter array, each as long as its level's list of names
_blocks = Slots()
FIRST_LEVEL_AT = _blocks.take(first_level.N_SCALARS)
CABLE_AT = _blocks.take(cable.N_CABLE_PARAMS)
ATTITUDE_AT = _blocks.take(attitude.N_ATTITUDE_PARAMS)
ALLOCATION_AT = _blocks.take(allocation.N_BOUNDS)
N_PARAMS = _blocks.count


@dataclass
class KernelParameters:
    """The arrays geometric.control_step reads (besides the state, the reference and the memory)."""

    params: np.ndarray  # (N_PARAMS,): the four levels' blocks
    p3: np.ndarray  # (first_level.N_VECTORS, 3)
    centers: np.ndarray  # (2, l, 2): the networks' centres, [NET_X, NET_R]
    inv_two_b2: np.ndarray  # (2, l): 1 / (2 b_k^2) of Eq. 5
    rho: np.ndarray  # (n, 3): the attachment points, payload body frame
    p_pinv: np.ndarray  # the nominal allocation's pseudo-inverse (allocation.nominal_matrices)
    internal_gain: np.ndarray  # its internal-force map; (0, n) when the cables hang vertically
    normals: np.ndarray  # the cone's inner polygon (allocation.polygon_normals)
    quad: np.ndarray  # (n, attitude.N_QUAD_PARAMS)


def pack(cfg, model, control_dt: float, adaptive: bool) -> KernelParameters:
    """All parameter arrays of one controller: `cfg` its section of the scenario, `model` its
    ControllerModel; `adaptive` False switches off the laws the baseline does not have."""
    params = np.zeros(N_PARAMS)
    first_level_scalars(params[FIRST_LEVEL_AT:CABLE_AT], cfg, model, control_dt, adaptive)
    cable_scalars(params[CABLE_AT:ATTITUDE_AT], cfg, model, control_dt)
    attitude_scalars(params[ATTITUDE_AT:ALLOCATION_AT], cfg, control_dt, model.rotor_map is not None)
    params[ALLOCATION_AT:N_PARAMS] = allocation_bounds(cfg.allocation, model, cfg.reference.payload_mass_kg)
    centers, widths = network_layout(cfg)
    p_pinv, internal_gain, normals = allocation_matrices(cfg.allocation, model)
    return KernelParameters(params=params, p3=first_level_vectors(cfg, model), centers=centers,
                            inv_two_b2=1.0 / (2.0 * widths ** 2), rho=np.ascontiguousarray(model.rho, dtype=float),
                            p_pinv=p_pinv, internal_gain=internal_gain, normals=normals,
                            quad=quadrotor_table(cfg.attitude, model))


def first_level_scalars(p: np.ndarray, cfg, model, control_dt: float, adaptive: bool) -> None:
    """The first level's scalars (first_level.KR0 ...) into `p`."""
    pay, integ, ad, net = cfg.payload, cfg.integral, cfg.adaptation, cfg.networks
    n = model.rho.shape[0]
    p[KR0], p[KOMEGA0] = pay.kR, pay.kOmega
    p[M_REF], p[G] = cfg.reference.payload_mass_kg, model.gravity
    p[H_X0], p[H_R0], p[H_XI] = integ.h_x0, integ.h_R0, integ.h_xi
    p[ETA_J], p[S_M], p[S_J] = ad.eta_J, ad.s_m, ad.s_J
    p[DEAD_ZONE_ON] = float(ad.dead_zone)
    p[SHARED_MASS] = float(ad.mass_estimate == "shared")
    p[FREEZE_SATURATED] = float(ad.freeze_when_saturated)
    p[GATE_ON] = float(adaptive and ad.gate)  # the baseline has no law to gate or hedge
    p[GATE_TENSION] = ad.gate_tension_fraction * cfg.reference.payload_mass_kg * model.gravity / n
    p[GATE_HOLD] = round(ad.gate_hold_s / control_dt)
    p[HEDGE_ON] = float(adaptive and ad.hedging)
    p[GATE_HOLDS_OUTPUT] = float(ad.gate_holds_output)
    p[M_MAX], p[M_MIN], p[SIGMA_M], p[SIGMA_J] = ad.m_max, ad.m_min, ad.sigma_m, ad.sigma_J
    p[ADAPT_ON] = float(adaptive and ad.enabled)
    p[NETS_X_ON] = float(adaptive and net.translational)
    p[NETS_R_ON] = float(adaptive and net.rotational)
    p[INTEGRAL_ON] = float(integ.enabled)
    p[HARD_BOUND] = float(ad.bound == "hard")
    p[GYROSCOPIC] = float(pay.gyroscopic_compensation)


def first_level_vectors(cfg, model) -> np.ndarray:
    """The first level's per-axis parameters p3[row, j] (first_level.KP ...)."""
    pay, ad, net = cfg.payload, cfg.adaptation, cfg.networks
    p3 = np.zeros((N_VECTORS, 3))
    p3[KP], p3[KD] = pay.kp, pay.kd
    p3[J_REF] = cfg.reference.payload_inertia_kgm2
    for j in range(3):
        P = lyapunov_matrix(pay, j)
        p3[PB_E, j], p3[PB_V, j], p3[P11, j] = P[0, 1], P[1, 1], P[0, 0]
    p3[DZ_X], p3[DZ_R] = dead_zone_levels(cfg)
    p3[ETA_M] = mass_rates(cfg, model.gravity)
    p3[GAMMA_X], p3[GAMMA_R] = net.gamma_x, net.gamma_R
    p3[SIGMA_X], p3[SIGMA_R] = net.sigma_x, net.sigma_R
    p3[J_MAX], p3[J_MIN] = ad.J_max, ad.J_min
    return p3


def cable_scalars(cp: np.ndarray, cfg, model, control_dt: float) -> None:
    """The cable level's scalars (cable.KQ ...) into `cp`."""
    cp[cable.KQ], cp[cable.KW], cp[cable.G_CABLE] = cfg.cable.kq, cfg.cable.kw, model.gravity
    cp[cable.MAX_CORRECTION] = cfg.cable.max_correction
    cp[cable.MAX_DIRECTION_RATE] = cfg.cable.max_direction_rate
    cp[cable.OMEGA_FF] = {"none": 0.0, "difference": 1.0}[cfg.cable.omega_feedforward]
    cp[cable.DT_CABLE] = control_dt


def attitude_scalars(ap: np.ndarray, cfg, control_dt: float, rotors: bool) -> None:
    """The attitude level's scalars (attitude.YAW_COS ...) into `ap`; `rotors`: the model knows the
    rotors' moment map, so the indi law reads the rotor speeds (otherwise its last command)."""
    att = cfg.attitude
    yaw = math.radians(att.yaw_deg)
    ap[attitude.YAW_COS], ap[attitude.YAW_SIN] = math.cos(yaw), math.sin(yaw)
    ap[attitude.LAW_TILT] = float(att.law == "tilt_prioritized")
    ap[attitude.SATURATE_ON] = float(att.saturation != "none")
    ap[attitude.SATURATE_VECTOR] = float(att.saturation == "vector")
    ap[attitude.RATE_FF], ap[attitude.DT_ATT] = float(att.rate_feedforward), control_dt
    ap[attitude.BRAKE_FRACTION] = att.brake_fraction
    ap[attitude.MAX_AXIS_RATE] = att.max_axis_rate
    ap[attitude.LAW_INDI] = float(att.law == "indi")
    ap[attitude.INDI_ROTORS] = float(att.law == "indi" and rotors)
    ap[attitude.INDI_FORCE] = float(att.law == "indi" and att.indi.force)
    at = attitude.INDI_FILTER
    ap[at:at + indi.N_COEFFICIENTS] = butterworth_biquad(att.indi.filter_hz, control_dt)
    at = attitude.INDI_FORCE_FILTER
    ap[at:at + indi.N_COEFFICIENTS] = butterworth_biquad(att.indi.force_filter_hz, control_dt)


def quadrotor_table(att, model) -> np.ndarray:
    """Each quadrotor's row of the attitude level (attitude.J_X ...): its model and gains."""
    n = model.rho.shape[0]
    quad = np.zeros((n, attitude.N_QUAD_PARAMS))
    quad[:, attitude.J_X:attitude.J_Z + 1] = model.quad_inertia
    quad[:, attitude.KR_X:attitude.KR_Z + 1] = att.kR
    quad[:, attitude.KOM_X:attitude.KOM_Z + 1] = att.kOmega
    quad[:, attitude.F_MIN], quad[:, attitude.F_MAX] = model.thrust_min, model.thrust_max
    quad[:, attitude.M_MAX_X:attitude.M_MAX_Z + 1] = model.moment_max
    quad[:, attitude.MASS] = model.quad_mass
    quad[:, attitude.ML] = model.quad_mass * model.cable_length
    if model.rotor_map is not None:
        quad[:, attitude.ROTOR_MAP:attitude.ROTOR_MAP + 16] = np.asarray(model.rotor_map, dtype=float).reshape(16)
    return quad


def allocation_matrices(alloc, model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p_pinv, internal_gain, normals) of the allocation (Eq. 3 and the internal force that lets
    the cables hang at allocation.cable_angle_deg; none at 0 deg)."""
    n = model.rho.shape[0]
    p_pinv, internal_gain = allocation.nominal_matrices(model.rho, math.radians(alloc.cable_angle_deg))
    if alloc.cable_angle_deg == 0.0:
        internal_gain = np.zeros((0, n))
    return p_pinv, internal_gain, allocation.polygon_normals()
