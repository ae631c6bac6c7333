"""Physical parameters read from a URDF by element and attribute name.

gym-pybullet-drones reads its URDF by XML position (`URDF_TREE[1][0][1]`), so a reordered file
silently gives wrong numbers. Here every value is looked up by name and a missing one is an error.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.core.errors import ConfigError

URDF_DIR = Path(__file__).resolve().parents[2] / "urdf"


@dataclass(frozen=True)
class RigidBodyParams:
    mass: float  # kg
    inertia_diag: np.ndarray  # (3,) kg m^2, principal axes = body axes


@dataclass(frozen=True)
class QuadrotorParams(RigidBodyParams):
    arm_length: float  # m
    thrust_min: float  # N
    thrust_max: float  # N
    moment_max: np.ndarray  # (3,) N m, box limits on the body moment


def resolve_urdf(name: str, field: str = "urdf") -> Path:
    """A name relative to urdf/ or an absolute path; `field` names the scenario field in errors."""
    path = Path(name)
    if not path.is_absolute():
        path = URDF_DIR / path
    if not path.is_file():
        raise ConfigError(field, f"file not found: {path} (relative names are looked up in {URDF_DIR})")
    return path


def _required(element: ET.Element | None, attribute: str, where: str) -> str:
    value = None if element is None else element.get(attribute)
    if value is None:
        raise ConfigError(where, f"missing attribute '{attribute}'")
    return value


def _floats(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.split()])


def read_rigid_body(path: Path, link: str = "base") -> RigidBodyParams:
    root = ET.parse(path).getroot()
    link_el = root.find(f"./link[@name='{link}']")
    if link_el is None:
        raise ConfigError(str(path), f"no link named '{link}'")
    inertial = link_el.find("inertial")
    where = f"{path.name}: link '{link}' inertial"
    mass = float(_required(inertial.find("mass") if inertial is not None else None, "value", where))
    inertia = inertial.find("inertia") if inertial is not None else None  # (no inertial: the mass raised)
    for off_diagonal in ("ixy", "ixz", "iyz"):
        if abs(float(_required(inertia, off_diagonal, where))) > 0.0:
            raise ConfigError(where, "only diagonal inertia (principal body axes) is supported")
    diag = np.array([float(_required(inertia, k, where)) for k in ("ixx", "iyy", "izz")])
    return RigidBodyParams(mass=mass, inertia_diag=diag)


def read_quadrotor(path: Path) -> QuadrotorParams:
    body = read_rigid_body(path)
    actuator = ET.parse(path).getroot().find("sandbox_actuator")
    where = f"{path.name}: sandbox_actuator"
    moment_max = _floats(_required(actuator, "moment_max_Nm", where))
    if moment_max.shape != (3,):
        raise ConfigError(where, "moment_max_Nm needs 3 values")
    return QuadrotorParams(
        mass=body.mass,
        inertia_diag=body.inertia_diag,
        arm_length=float(_required(actuator, "arm_length_m", where)),
        thrust_min=float(_required(actuator, "thrust_min_N", where)),
        thrust_max=float(_required(actuator, "thrust_max_N", where)),
        moment_max=moment_max,
    )
