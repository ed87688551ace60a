"""Rigid transforms as 4x4 numpy matrices; quaternions w, x, y, z as in hmcl's messages."""
import math

import numpy as np


def quat_to_matrix(q):
    """Rotation matrix of a unit quaternion (w, x, y, z); normalizes first."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def quats_to_x_axes(quats):
    """The body x axis (first rotation-matrix column) of N quaternions (N x 4, w x y z)."""
    q = np.asarray(quats, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)], axis=1)


def yaw_of(q):
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def pose_matrix(pos, quat):
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(quat)
    m[:3, 3] = pos
    return m


def rpy_matrix(roll, pitch, yaw):
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle_matrix(axis, angle):
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def transform_points(m, points):
    return points @ m[:3, :3].T + m[:3, 3]


def wrap_angle(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def ellipse_95(cov_xy, centre, z, segments=48):
    """Polyline of the 95 % confidence ellipse of a 2D Gaussian (chi-square 5.991, 2 dof)."""
    values, vectors = np.linalg.eigh(np.asarray(cov_xy, dtype=float))
    radii = np.sqrt(np.maximum(values, 0.0) * 5.991)
    t = np.linspace(0.0, 2 * math.pi, segments + 1)
    circle = np.stack([np.cos(t) * radii[0], np.sin(t) * radii[1]], axis=1)
    xy = circle @ vectors.T + np.asarray(centre[:2])
    return np.column_stack([xy, np.full(len(t), z)])
