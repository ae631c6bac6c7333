"""Rotor layout read from a quadrotor URDF by element and attribute name.

Each rotor is one `<sandbox_rotor name=".." xyz="x y z" spin="cw|ccw"/>` at the top level of the
robot. They are not links, so PyBullet ignores them (massless links halve its throughput). Every
value is looked up by name, and a missing or malformed one is an error naming the rotor.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.core.errors import ConfigError

ROTOR_COUNT = 4  # the mixer inverts a 4 x 4 allocation
_SPIN = {"ccw": 1.0, "cw": -1.0}  # +1: turning counter-clockwise seen from above (about +b3)


@dataclass(frozen=True)
class RotorLayout:
    names: tuple[str, ...]  # in the order of the URDF elements; rotor j of every array below
    positions: np.ndarray  # (4, 3) m, hub positions in the body frame, from the centre of mass
    spin: np.ndarray  # (4,) +1 counter-clockwise, -1 clockwise about +b3


def read_rotor_layout(path: Path) -> RotorLayout:
    root = ET.parse(path).getroot()
    elements = root.findall("sandbox_rotor")
    if len(elements) != ROTOR_COUNT:
        raise ConfigError(str(path), f"needs {ROTOR_COUNT} <sandbox_rotor> elements for actuation.model "
                          f"'rotors'; found {len(elements)}")
    names, positions, spin = [], [], []
    for index, element in enumerate(elements):
        name = element.get("name")
        if not name:
            raise ConfigError(f"{path.name}: sandbox_rotor #{index + 1}", "missing attribute 'name'")
        if name in names:
            raise ConfigError(f"{path.name}: sandbox_rotor '{name}'", "the name appears twice")
        where = f"{path.name}: sandbox_rotor '{name}'"
        xyz = element.get("xyz")
        if xyz is None:
            raise ConfigError(where, "missing attribute 'xyz'")
        try:
            position = np.array([float(v) for v in xyz.split()])
        except ValueError:
            raise ConfigError(where, f"xyz needs 3 numbers, got '{xyz}'") from None
        if position.shape != (3,) or not np.isfinite(position).all():
            raise ConfigError(where, f"xyz needs 3 finite numbers, got '{xyz}'")
        sense = element.get("spin")
        if sense not in _SPIN:
            raise ConfigError(where, f"spin must be one of 'cw', 'ccw'; got {sense!r}")
        names.append(name)
        positions.append(position)
        spin.append(_SPIN[sense])
    return RotorLayout(names=tuple(names), positions=np.array(positions), spin=np.array(spin))
