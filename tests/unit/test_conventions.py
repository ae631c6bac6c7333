"""The quaternion boundary: PyBullet's (x, y, z, w) and Viser's (w, x, y, z) from our rotation matrices."""

import numpy as np

from sandbox.core.conventions import expm_so3, quat_wxyz_from_matrix, quat_xyzw_from_matrix, rpy_from_matrix, \
    rotation_from_rpy
from sandbox.plant.quiet import quiet_native_stdout

with quiet_native_stdout():
    import pybullet as pb


def test_quaternions_match_pybullet_and_viser_orders():
    rng = np.random.default_rng(0)
    for _ in range(200):  # includes rotations near pi, where the largest-diagonal branches are taken
        R = expm_so3(rng.normal(size=3) * 2.0)
        q = quat_xyzw_from_matrix(R)
        np.testing.assert_allclose(np.array(pb.getMatrixFromQuaternion(q)).reshape(3, 3), R, atol=1e-12)
        np.testing.assert_allclose(quat_wxyz_from_matrix(R), [q[3], q[0], q[1], q[2]], atol=0)


def test_rpy_round_trip():
    for rpy in ([0.3, -0.2, 1.0], [-1.0, 0.5, -2.5], [0.0, 0.0, 0.0]):
        np.testing.assert_allclose(rpy_from_matrix(rotation_from_rpy(*rpy)), rpy, atol=1e-12)
