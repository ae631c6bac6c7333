"""Research sandbox for cooperative transport of a cable-suspended rigid payload by several quadrotors.

Conventions (SI units, ENU world frame with e3 up, rotation matrices body->world) live in
`sandbox.core.conventions`; every other module takes them from there.
"""

__version__ = "0.1.0"
